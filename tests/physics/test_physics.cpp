// The flow is water at the defaults: resting pools rest, dam breaks keep their energy budget and
// no particles stack, the surge front follows Martin & Moyce (1952). Small versions of the cases
// scripts/dev/validate_physics.sh runs at 100K and 1M particles (validation/physics_cases.hpp).
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <utility>

#include "pbf/cl.hpp"
#include "pbf/solver.hpp"
#include "physics_cases.hpp"
#include "support/particles.hpp"

using namespace pbf::validation;

TEST_CASE("resting pools 10, 20 and 40 layers deep rest at the defaults", "[physics][pool]") {
  PoolCase c;
  c.layers = GENERATE(10, 20, 40);
  c.width = 8;
  c.seconds = 3;
  const PoolResult r = run_pool(c);
  INFO(c.layers << " layers: lower density error " << 100 * r.lower_density_error << "%, max speed " << r.max_speed
                << " m/s, surface " << r.surface_offset << " spacings, highest " << r.highest_offset << ", "
                << r.iterations_per_step << " iterations/step");
  CHECK(r.lower_density_error < 0.01);
  CHECK(r.max_speed < 0.05);
  CHECK(std::abs(r.surface_offset) < 1.0);
  CHECK(r.highest_offset < 0.5);  // nothing thrown above the surface
}

TEST_CASE("a pool 80 layers deep starts at the defaults without bouncing: nothing is thrown up", "[physics][pool]") {
  // Its first steps are large (2 per frame): a solve stopped by the mean compression alone left
  // the bottom compressed and the top still falling, and within 0.3 s the pool bounced, throwing
  // particles 20 spacings up (peak kinetic energy 7.6 J, 7.5% of its potential energy).
  PoolCase c;
  c.layers = 80;
  c.width = 8;
  c.seconds = 0.5;
  const PoolResult r = run_pool(c);
  INFO("peak kinetic energy " << r.peak_kinetic_energy << " J of " << r.potential_energy << " J potential, highest "
                              << r.highest_offset << " spacings, surface " << r.surface_offset << ", "
                              << r.iterations_per_step << " iterations/step");
  CHECK(r.highest_offset < 0.5);
  CHECK(r.peak_kinetic_energy < 0.01 * r.potential_energy);
}

TEST_CASE("fixed iteration counts at dt = 1/60 s hold 20- and 40-layer pools compressed but calm", "[physics][pool]") {
  // 4 iterations carry a correction about 4 layers a step: unscaled, both pools erupted (4.1 and
  // 5.0 m/s after 3 s, particles thrown to the ceiling); the solve's mass scaling holds them.
  // 20 iterations on 20 layers are within what the unscaled solve holds (mass_scaling_load 0.31), on the
  // neighbor lists it rebuilds every 4 iterations and the 1 / (1 + C) damping of compressed
  // particles: without either it erupted at 16 iterations (3.9 m/s).
  PoolCase c;
  const auto [layers, iterations] = GENERATE(std::pair{20, 4}, std::pair{40, 4}, std::pair{20, 20});
  c.layers = layers;
  c.width = 8;
  c.seconds = 3;
  c.solver.iterations = iterations;
  c.solver.substeps = 1;
  c.solver.fps = 60;
  const PoolResult r = run_pool(c);
  INFO(c.layers << " layers, " << c.solver.iterations << " iterations: lower density error " << 100 * r.lower_density_error
                << "%, max speed " << r.max_speed << " m/s, surface " << r.surface_offset << " spacings, highest "
                << r.highest_offset);
  CHECK(r.max_speed < 0.5);
  CHECK(r.highest_offset < 0);  // none above the initial surface
  CHECK(r.lower_density_error < 0.1);  // compressed, as a fixed count may leave it
}

TEST_CASE("dam breaks of 10,000 and 100,000 particles gain no energy, stack no particles and stay physical",
          "[physics][dam]") {
  DamCase c;
  c.spacing = 0.0125;
  if (GENERATE(false, true)) {  // a = 0.4 m column, 0.8 m high, 0.6 m deep: 98,304 particles
    c.width = 0.4;
    c.depth = 0.6;
    c.seconds = 0.6;
  } else {  // a = 0.25 m column, 0.5 m high: 9,600 particles
    c.width = 0.25;
    c.depth = 0.16;
    c.seconds = 0.5;
  }
  const DamResult r = run_dam(c);
  // The fastest water of an inviscid dam break is the front tip, at 2 sqrt(g H) (Ritter's
  // shallow-water solution); free fall from H gives only sqrt(2 g H).
  const double front = 2 * std::sqrt(9.81 * 2 * c.width);
  INFO(r.particles << " particles: energy gain " << r.worst_energy_gain << " of the released energy, top speed "
                   << r.peak_speed << " m/s (Ritter front " << front << "), mean compression at most "
                   << 100 * r.peak_compression << "%, coincident " << r.peak_coincident << ", lists grown "
                   << r.lists_grown);
  REQUIRE(r.particles > 9000);
  CHECK(r.worst_energy_gain < 0.02);
  // At the end the front hits the far wall and a thin jet runs up it, faster than the front: a few
  // particles at 1.1 x (10K) and 1.33 x (100K) its speed. A flow gaining energy went 2-3 x.
  CHECK(r.peak_speed < 1.5 * front);
  CHECK(r.peak_coincident == 0);
  CHECK(r.peak_compression < 0.0075);  // the solve's target, 0.7% mean compression
}

TEST_CASE("the dam-break surge front follows Martin & Moyce (1952) within 10% at two resolutions", "[physics][dam]") {
  DamCase c;
  c.width = 0.1;
  c.spacing = GENERATE(0.01, 0.005);
  c.depth = c.spacing < 0.008 ? 0.03 : 0.05;
  const DamResult r = run_dam(c);
  INFO("spacing " << c.spacing << ", " << r.particles << " particles");
  for (const auto& m : kMartinMoyce) {
    INFO("T = " << m[0] << ": Z measured " << m[1] << ", pbf " << front_at(r.front, m[0]));
    CHECK(std::abs(front_at(r.front, m[0]) / m[1] - 1) < 0.10);
  }
}

TEST_CASE("the rest lattice at zero gravity stays still, in a closed box and with a free surface",
          "[physics][walls]") {
  // Every particle sees a full rest neighborhood, the walls standing in for the missing part: no
  // constraint is violated, so nothing may move (before: 0.18 m/s after one frame, and 885 of
  // 4,000 particles ended within s/4 of a wall). With a free surface on top, artificial pressure
  // must leave the rest spacing alone (unshifted, it lifted the surface every iteration).
  const bool open_top = GENERATE(false, true);
  INFO((open_top ? "free surface on top" : "closed box"));
  pbf::Scene s;
  s.name = s.source = "still";
  s.domain.box = {{0, 0, 0}, {0.2, open_top ? 0.3 : 0.2, 0.2}};
  pbf::FluidVolume water;
  water.box = {{0, 0, 0}, {0.2, 0.2, 0.2}};
  s.fluid = {water};
  s.solver.particle_spacing = 0.02;
  s.solver.kernel_radius = 0.04;
  s.solver.gravity = {0, 0, 0};
  s = pbf::resolve_solver_defaults(s);
  pbf::ClContext cl("", false);
  pbf::Solver solver(s, cl);
  pbf::ParticleFrame f = solver.read_frame(0);
  // Frame 0's densities are computed like every frame's: the free surface is below rest density.
  double top_layer = 0, interior = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const float y = f.positions[3 * i + 1];
    if (y > 0.18) top_layer = std::max(top_layer, double(f.densities[i]));
    if (y > 0.08 && y < 0.12) interior = std::max(interior, std::abs(f.densities[i] / s.solver.rest_density - 1));
  }
  if (open_top) CHECK(top_layer < 0.95 * s.solver.rest_density);  // half a neighborhood: 0.914 rho_0
  CHECK(interior < 1e-3);
  for (int frame = 1; frame <= 3; ++frame) {
    solver.advance_frame();
    f = solver.read_frame(frame);
  }
  REQUIRE(f.size() == 1000);
  double top_speed = 0;
  double layer_density[10] = {0};
  int layer_count[10] = {0};
  for (std::size_t i = 0; i < f.size(); ++i) {
    top_speed = std::max(top_speed, pbf::test::speed(f, i));
    const int layer = std::min(9, static_cast<int>(f.positions[3 * i + 1] / 0.02));
    layer_density[layer] += f.densities[i];
    ++layer_count[layer];
  }
  CHECK(top_speed < 1e-3);
  for (int k = 0; k < 10; ++k) {
    INFO("layer " << k << ": " << layer_count[k] << " particles");
    REQUIRE(layer_count[k] == 100);
    // The top layer of the open pool is a free surface, below rest density by construction.
    if (open_top && k >= 9) continue;
    CHECK(layer_density[k] / layer_count[k] / s.solver.rest_density == Approx(1.0).margin(0.01));
  }
}
