// Whole runs through the library: physics checks with analytic expectations, determinism, and
// every scene in scenes/ at reduced resolution against its golden statistics.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pbf/io.hpp"
#include "pbf/run.hpp"
#include "pbf/geometry.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"
#include "golden.hpp"
#include "support/files.hpp"
#include "support/run_into.hpp"
#include "support/source_path.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

// Kinetic plus potential energy of each frame, from stats.csv.
std::vector<double> total_energy(const StatsTable& stats) {
  std::vector<double> e;
  for (const FrameStats& r : stats.rows()) e.push_back(r.kinetic_energy + r.potential_energy);
  return e;
}

// Deeper than `depth` inside a collider, where it is at time t.
bool inside_a_collider(const Scene& s, double t, const float* world, double depth) {
  for (const Collider& c : s.colliders)
    if (collider_signed_distance(c, t, {world[0], world[1], world[2]}) < -depth) return true;
  return false;
}

bool has_moving_solids(const Scene& s) {
  if (s.domain.animation) return true;
  for (const Collider& c : s.colliders)
    if (c.animation) return true;
  return false;
}

// More than `depth` inside a sink: a particle is taken at the first step that predicts it inside,
// so a frame may show one that the frame's last step carried in by a fraction of a spacing.
bool inside_a_sink(const Scene& s, const float* x, double depth) {
  for (const Sink& k : s.sinks) {
    if (k.shape == Sink::Shape::Sphere) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) d2 += (x[a] - k.sphere.center[a]) * (x[a] - k.sphere.center[a]);
      if (std::sqrt(d2) < k.sphere.radius - depth) return true;
    } else {
      bool in = true;
      for (int a = 0; a < 3; ++a) in = in && x[a] > k.box.min[a] + depth && x[a] < k.box.max[a] - depth;
      if (in) return true;
    }
  }
  return false;
}

}  // namespace

TEST_CASE("every scene in scenes/ runs briefly and matches its golden statistics", "[scene][golden]") {
  std::size_t scenes = 0;
  for (const fs::path& file : yaml_files(source_path("scenes"))) {
    ++scenes;
    const Scene scene = coarse(load_scene(file.string()), kGoldenFrames);
    const fs::path dir = fresh_dir(scene.name);
    run_into(scene, dir);
    const StatsTable stats = StatsTable::load(dir / "stats.csv");
    const fs::path golden = source_path("tests/golden/" + scene.name + ".csv");
    INFO(scene.name << " against " << golden << " (scripts/dev/update-goldens.sh regenerates it deliberately)");
    const std::vector<FrameStats> want = read_golden(golden);
    REQUIRE(want.size() == stats.rows().size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      const FrameStats& got = stats.rows()[i];
      INFO("frame " << got.frame);
      CHECK(got.frame == want[i].frame);
      CHECK(got.particles == want[i].particles);
      // Same device and build give the same numbers; the margins absorb other CPUs' float paths.
      CHECK(got.density_error == Approx(want[i].density_error).epsilon(0.05).margin(0.05));
      CHECK(got.max_speed == Approx(want[i].max_speed).epsilon(0.05).margin(0.01));
      CHECK(got.kinetic_energy == Approx(want[i].kinetic_energy).epsilon(0.05).margin(1e-3));
    }

    // Independent of the goldens: what each scene must do whatever the code.
    const std::vector<double> energy = total_energy(stats);
    if (!has_moving_solids(scene) && scene.emitters.empty()) {
      // A closed, passive scene never gains energy: at most 2% of the potential energy released.
      double released = 0;
      for (const FrameStats& r : stats.rows()) released = std::max(released, stats.rows()[0].potential_energy - r.potential_energy);
      for (std::size_t f = 1; f < energy.size(); ++f) {
        INFO("frame " << f << ": energy " << energy[f] << " J, initially " << energy[0] << " J, released " << released);
        CHECK(energy[f] <= energy[0] + 0.02 * released + 1e-9 * std::abs(energy[0]));
      }
    }
    for (int f = 0; f <= kGoldenFrames; ++f) {
      const ParticleFrame frame = read_vtu(dir / "particles" / frame_file_name(scene.name, f, "vtu"));
      const Box walls = domain_box_at(scene, frame.time);
      std::size_t outside = 0, in_solid = 0, in_sink = 0;
      for (std::size_t i = 0; i < frame.size(); ++i) {
        const float* x = &frame.positions[3 * i];
        for (int a = 0; a < 3; ++a) outside += x[a] < walls.min[a] - 1e-6 || x[a] > walls.max[a] + 1e-6;
        in_solid += inside_a_collider(scene, frame.time, x, 0.25 * scene.solver.particle_spacing);
        in_sink += inside_a_sink(scene, x, 0.5 * scene.solver.particle_spacing);
      }
      INFO("frame " << f);
      if (scene.emitters.empty() && scene.sinks.empty())
        CHECK(frame.size() == stats.rows()[0].particles);  // particle count conserved
      CHECK(frame.size() == stats.rows()[static_cast<std::size_t>(f)].particles);
      CHECK(in_sink == 0);                              // sinks take what enters them
      CHECK(outside == 0);                              // inside the (moving) walls
      CHECK(in_solid == 0);                             // and out of every collider
    }
    fs::remove_all(dir);
  }
  REQUIRE(scenes >= 5);
}

TEST_CASE("drop_into_pool: the ball falls freely until it meets the pool, when free fall says", "[scene][physics]") {
  // The ball (bottom at 0.55 m, 1 m/s down) meets the pool surface (0.25 m) at
  // t = (-v + sqrt(v^2 + 2 g d)) / g = 0.166 s. Before that it must follow free fall exactly;
  // after it, the pool must have slowed it.
  const Scene scene = coarse(load_scene(source_path("scenes/drop_into_pool.yaml")), 9);
  const fs::path dir = fresh_dir("drop");
  run_into(scene, dir);
  const ParticleFrame start = read_vtu(dir / "particles" / frame_file_name(scene.name, 0, "vtu"));
  std::vector<std::size_t> ball;
  for (std::size_t i = 0; i < start.size(); ++i)
    if (start.positions[3 * i + 1] > 0.4) ball.push_back(i);
  REQUIRE(ball.size() > 50);
  auto lowest = [&](const ParticleFrame& f) {
    double y = 1e9;
    for (std::size_t i : ball) y = std::min(y, double(f.positions[3 * i + 1]));
    return y;
  };
  const double y0 = lowest(start), g = 9.81, v = 1.0, s = scene.solver.particle_spacing;
  const double impact = (-v + std::sqrt(v * v + 2 * g * (y0 - 0.25))) / g;
  // Free fall as the integrator takes it (velocity first, then position, each substep), over
  // the substeps the run chose: exact for a particle nothing else acts on.
  const StatsTable stats = StatsTable::load(dir / "stats.csv");
  double y = y0, vy = -v;
  for (int f = 1; f <= 9; ++f) {
    const int substeps = stats.rows()[f].substeps;
    const double dt = 1.0 / (scene.output.fps * substeps);
    for (int k = 0; k < substeps; ++k) vy -= g * dt, y += dt * vy;
    const ParticleFrame frame = read_vtu(dir / "particles" / frame_file_name(scene.name, f, "vtu"));
    const double t = frame.time, free_fall = y;
    INFO("frame " << f << " t = " << t << ": lowest ball particle at " << lowest(frame) << ", free fall " << free_fall
                  << ", impact at " << impact);
    if (t < impact - 2 * s / (v + g * impact)) CHECK(lowest(frame) == Approx(free_fall).margin(1e-3 * s));
    if (t > impact + 0.1) CHECK(lowest(frame) > free_fall + s);
  }
}

TEST_CASE("a block of water settles at rest density and stays in its box", "[scene][physics]") {
  Scene s;
  s.name = "settle";
  s.source = "settle";
  s.domain.box = {{0, 0, 0}, {0.4, 0.4, 0.4}};
  FluidVolume water;
  water.box = {{0, 0, 0}, {0.4, 0.2, 0.4}};
  s.fluid = {water};
  s.solver.particle_spacing = 0.02;
  s.solver.kernel_radius = 0.04;
  s.output.frames = 60;  // two seconds
  const fs::path dir = fresh_dir("settle");
  const RunSummary summary = run_into(s, dir);
  REQUIRE(summary.particles == 20 * 10 * 20);
  const ParticleFrame last = read_vtu(dir / "particles" / frame_file_name("settle", 60, "vtu"));
  REQUIRE(last.size() == summary.particles);  // particle count conserved

  double top = 0;
  for (std::size_t i = 0; i < last.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      REQUIRE(last.positions[3 * i + a] >= float(s.domain.box.min[a]));
      REQUIRE(last.positions[3 * i + a] <= float(s.domain.box.max[a]));
    }
    top = std::max(top, double(last.positions[3 * i + 1]));
  }
  // Mean density below the free surface layer (a kernel radius under the top, where the kernel
  // reaches no air): at rest density within 2%.
  double sum = 0, speed2 = 0;
  std::size_t interior = 0;
  for (std::size_t i = 0; i < last.size(); ++i) {
    if (last.positions[3 * i + 1] < top - s.solver.kernel_radius) {
      sum += last.densities[i];
      ++interior;
    }
    for (int a = 0; a < 3; ++a) speed2 += double(last.velocities[3 * i + a]) * last.velocities[3 * i + a];
  }
  REQUIRE(interior > last.size() / 2);
  const double mean_density = sum / interior;
  INFO("interior mean density " << mean_density << ", surface at " << top);
  CHECK(mean_density == Approx(1000).epsilon(0.02));
  CHECK(std::sqrt(speed2 / last.size()) < 0.05);  // at rest: rms speed under 5 cm/s
  // No visible compression: the surface stays within one spacing of the initial fill height.
  CHECK(top > 0.2 - 1.5 * s.solver.particle_spacing);
  fs::remove_all(dir);
}

TEST_CASE("two runs of the same scene write bitwise-identical particle files", "[scene][determinism]") {
  Scene s = coarse(load_scene(source_path("scenes/dam_break.yaml")), 8);
  const fs::path a = fresh_dir("det-a"), b = fresh_dir("det-b");
  run_into(s, a);
  run_into(s, b);
  for (int f = 0; f <= 8; ++f) {
    const std::string name = "particles/" + frame_file_name(s.name, f, "vtu");
    INFO(name);
    REQUIRE(read_file(a / name) == read_file(b / name));
  }
  CHECK(read_file(a / "particles/dam_break.pvd") == read_file(b / "particles/dam_break.pvd"));
  CHECK(read_file(a / "scene.yaml") == read_file(b / "scene.yaml"));
  fs::remove_all(a);
  fs::remove_all(b);
}

namespace {

// A pool `layers` deep of 6 x 6 columns (spacing 0.02) in a box as wide, at rest on the lattice
// at t = 0; `solver` adds settings to the solver section.
Scene pool(int layers, const std::string& solver = "") {
  return load_scene_from_string("name: pool\noutput: { fps: 30, frames: 10 }\nsolver: { particle_spacing: 0.02" + solver +
                                    " }\ndomain: { min: [0, 0, 0], max: [0.12, " + std::to_string(0.02 * layers + 0.2) +
                                    ", 0.12] }\nfluid:\n  - box: { min: [0, 0, 0], max: [0.12, " +
                                    std::to_string(0.02 * layers) + ", 0.12] }\n",
                                "pool.yaml");
}

struct SolveRecord {
  std::vector<FrameSolveStats> frames;      // frames 1..
  double mean_compression = 0, peak_compression = 0;  // the largest of any written frame, from its densities
  double mean_iterations = 0;                // per step, over the run
};

// Runs the scene, measuring each written frame's compression from the densities it holds:
// mean(max(rho / rho0 - 1, 0)) and the largest, as docs/solver.md defines the error.
SolveRecord solve_record(const Scene& scene) {
  static ClContext cl("", false);
  Solver solver(scene, cl);
  SolveRecord r;
  for (int f = 1; f <= scene.output.frames; ++f) {
    solver.advance_frame();
    r.frames.push_back(solver.last_frame_stats());
    const ParticleFrame frame = solver.read_frame(f);
    double sum = 0;
    for (float rho : frame.densities) {
      const double c = std::max(rho / scene.solver.rest_density - 1, 0.0);
      sum += c;
      r.peak_compression = std::max(r.peak_compression, c);
    }
    r.mean_compression = std::max(r.mean_compression, sum / frame.size());
  }
  r.mean_iterations = double(solver.totals().iterations) / solver.totals().steps;
  return r;
}

}  // namespace

TEST_CASE("the auto solve leaves every frame within max_density_error, and Chebyshev cuts its iterations 1.6x or more",
          "[scene][solver][chebyshev]") {
  // 20 layers: the docs measured 15 iterations a step with the acceleration, 48 without.
  const SolveRecord accelerated = solve_record(pool(20));
  const SolveRecord plain = solve_record(pool(20, ", chebyshev: 0"));
  for (const SolveRecord* r : {&accelerated, &plain}) {
    INFO((r == &accelerated ? "chebyshev 0.95" : "chebyshev 0") << ": " << r->mean_iterations
                                                                << " iterations a step, compression up to "
                                                                << 100 * r->mean_compression << "% (mean), "
                                                                << 100 * r->peak_compression << "% (peak)");
    for (const FrameSolveStats& f : r->frames) CHECK(f.max_iterations < 100);  // the target, not the bound, ended each solve
    CHECK(r->mean_compression <= 0.007 + 1e-6);
    CHECK(r->peak_compression <= 5 * 0.007 + 1e-6);
    CHECK(r->mean_compression > 0.001);  // the pool does press on its floor
  }
  INFO("iterations a step: " << accelerated.mean_iterations << " accelerated, " << plain.mean_iterations << " without");
  CHECK(plain.mean_iterations >= 1.6 * accelerated.mean_iterations);
}

TEST_CASE("max_density_error, min_iterations and max_iterations bound the auto solve", "[scene][solver]") {
  SECTION("a tighter target is met in every frame") {
    const SolveRecord r = solve_record(pool(20, ", max_density_error: 0.002"));
    INFO("compression up to " << 100 * r.mean_compression << "% (mean), " << 100 * r.peak_compression << "% (peak), "
                              << r.mean_iterations << " iterations a step");
    for (const FrameSolveStats& f : r.frames) CHECK(f.max_iterations < 100);
    CHECK(r.mean_compression <= 0.002 + 1e-6);
    CHECK(r.peak_compression <= 5 * 0.002 + 1e-6);
  }
  SECTION("min_iterations: a shallow pool that needs 2 still takes 8") {
    const SolveRecord r = solve_record(pool(3, ", min_iterations: 8"));
    for (const FrameSolveStats& f : r.frames) {
      INFO(f.iterations << " iterations in " << f.substeps << " steps");
      CHECK(f.iterations >= 8 * f.substeps);
    }
  }
  SECTION("max_iterations: a deep pool stops at it, short of the target") {
    const SolveRecord r = solve_record(pool(20, ", max_iterations: 4"));
    INFO("compression up to " << 100 * r.mean_compression << "%");
    for (const FrameSolveStats& f : r.frames) CHECK(f.max_iterations <= 4);
    CHECK(r.frames.back().max_iterations == 4);
    CHECK(r.mean_compression > 0.007);  // four iterations cannot hold 20 layers to the default target
  }
}
