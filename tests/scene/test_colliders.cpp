// Colliders in whole runs: no particle ever inside a solid, static or moving, mesh or analytic;
// a mesh floor holds a column as the domain's floor does; friction, no_slip and free_slip, and a
// moving collider's velocity measured on a layer lying on a collider against their closed forms.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "pbf/cl.hpp"
#include "pbf/geometry.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"
#include "support/particles.hpp"
#include "support/source_path.hpp"

using namespace pbf;

namespace {

using test::position;

const std::string kCube = test::source_path("tests/data/meshes/cube.obj");

// Mean density of the particles in horizontal layers of one spacing above `floor`, away from the
// side walls.
std::vector<double> layer_densities(const ParticleFrame& f, double floor, double spacing, const Box& domain) {
  std::vector<double> sum(40, 0), count(40, 0);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3 x = position(f, i);
    if (x[0] < domain.min[0] + 2 * spacing || x[0] > domain.max[0] - 2 * spacing || x[2] < domain.min[2] + 2 * spacing ||
        x[2] > domain.max[2] - 2 * spacing)
      continue;
    const int layer = static_cast<int>((x[1] - floor) / spacing);
    if (layer < 0 || layer >= 40) continue;
    sum[layer] += f.densities[i];
    count[layer] += 1;
  }
  std::vector<double> mean;
  for (int k = 0; k < 40 && count[k] > 0; ++k) mean.push_back(sum[k] / count[k]);
  return mean;
}

}  // namespace

TEST_CASE("no particle is ever inside a collider, static or moving, analytic or mesh", "[colliders]") {
  const Scene scene = load_scene_from_string(R"(name: solids
output: { fps: 30, frames: 30 }
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [1.2, 0.8, 0.6] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.6] }
  - sphere: { center: [0.9, 0.6, 0.3], radius: 0.12 }
    velocity: [0, -1, 0]
colliders:
  - box: { min: [0.3, 0.1, 0.27], max: [0.7, 0.45, 0.33] }   # clear of the floor by more than two margins
    animation: { keys: [{time: 0}, {time: 1, rotate: [0, 270, 0], translate: [0.1, 0, 0]}] }
  - sphere: { center: [0.95, 0.2, 0.3], radius: 0.1 }
    animation: { type: sine, translate: [0, 0.15, 0], period: 0.5 }
  - mesh: { file: )" + kCube + R"(, scale: [0.15, 0.25, 0.6], translate: [0.75, 0, 0] }
    animation: { type: compress, translate: [0.25, 0, 0], period: 1 }
)",
                                             "solids.yaml");
  ClContext cl("", false);
  Solver solver(scene, cl);
  const double margin = 0.5 * scene.solver.particle_spacing;
  std::size_t near = 0;
  for (int frame = 1; frame <= scene.output.frames; ++frame) {
    solver.advance_frame();
    const ParticleFrame f = solver.read_frame(frame);
    for (std::size_t i = 0; i < f.size(); ++i)
      for (std::size_t c = 0; c < scene.colliders.size(); ++c) {
        const double d = collider_signed_distance(scene.colliders[c], f.time, position(f, i));
        INFO("frame " << frame << " particle " << i << " collider " << c << " distance " << d);
        // Collision keeps the contact margin (half a spacing); the mesh's grid may round it by a
        // tenth of a spacing.
        REQUIRE(d >= 0.9 * margin - 1e-5);
        near += d < 2 * margin;
      }
  }
  CHECK(near > 1000);  // the fluid really presses on the solids
}

TEST_CASE("a column resting on a mesh floor has the density profile it has on the domain's floor", "[colliders]") {
  auto column = [](const std::string& floor) {
    return load_scene_from_string(R"(name: column
output: { fps: 30, frames: 30 }
solver: { particle_spacing: 0.03 }
domain: { min: [0, )" + floor + R"(, 0], max: [0.3, 0.6, 0.3] }
fluid:
  - box: { min: [0, 0, 0], max: [0.3, 0.36, 0.3] }
)" + (floor == "0" ? std::string() : R"(colliders:
  - mesh: { file: )" + kCube + R"(, scale: [0.5, 0.2, 0.5], translate: [-0.1, -0.2, -0.1] }
)"),
                                  "column.yaml");
  };
  const Scene on_walls = column("0"), on_mesh = column("-0.09");  // the lattice aligned with the floor in both
  ClContext cl("", false);
  Solver a(on_walls, cl), b(on_mesh, cl);
  REQUIRE(a.num_particles() == b.num_particles());
  // Averaged over the second half second: the solve leaves each layer within its 1% tolerance,
  // and the column still sways a little from its start.
  std::vector<double> walls(12, 0), mesh(12, 0);
  for (int k = 1; k <= 30; ++k) {
    a.advance_frame(), b.advance_frame();
    if (k <= 15) continue;
    const std::vector<double> wa = layer_densities(a.read_frame(k), 0, 0.03, on_walls.domain.box);
    const std::vector<double> me = layer_densities(b.read_frame(k), 0, 0.03, on_walls.domain.box);
    REQUIRE(wa.size() >= 12);
    REQUIRE(me.size() >= 12);
    for (int l = 0; l < 12; ++l) walls[l] += wa[l] / 15, mesh[l] += me[l] / 15;
  }
  double lower_walls = 0, lower_mesh = 0;
  for (int l = 0; l < 11; ++l) {  // the top layer is the ragged surface
    INFO("layer " << l << ": on the domain's floor " << walls[l] << ", on the mesh " << mesh[l]);
    CHECK(mesh[l] == Approx(walls[l]).epsilon(0.01));
    if (l < 6) lower_walls += walls[l] / 6, lower_mesh += mesh[l] / 6;
  }
  CHECK(lower_mesh == Approx(lower_walls).epsilon(0.003));
}

namespace {

// The share of a particle's rest density that a solid adds half a spacing from its surface: the
// rest lattice continued beyond the surface, summed with the spiky kernel (h = 2 spacings) the
// density uses, over the whole lattice sum. Brute force, in lattice units.
double covered_at_contact() {
  const double h = 2;
  double solid = 0, all = 0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k) {
        const double r = std::sqrt(double(i * i + j * j + k * k));
        if (r >= h) continue;
        const double w = (h - r) * (h - r) * (h - r);
        all += w;
        if (j < 0) solid += w;  // the lattice below the surface (the particle sits half a spacing above it)
      }
  return solid / all;
}

// A one-particle-thick layer of 10 x 7 particles lying on the flat top of a box collider, sliding
// at `slide` m/s (or at rest while the collider moves by `motion`), far from the domain's
// walls: a monolayer is under rest density, so the solve never moves it, and its particles all
// move alike, so the fluid's own viscosity does not either. Only the collider's drag and friction
// change its velocity. Returns the mean velocity of the layer per frame (fps 60) and, in
// `spread`, the largest difference of one particle's velocity from that mean; `mean_position`
// gets the layer's mean position per frame.
std::vector<Vec3> layer_velocity(const std::string& collider, const Vec3& slide, double viscosity, int substeps,
                                 double* spread = nullptr, const std::string& gravity = "[0, -9.81, 0]",
                                 std::vector<Vec3>* mean_position = nullptr) {
  const Scene scene = load_scene_from_string(R"(name: slide
output: { fps: 60, frames: 4 }
solver: { particle_spacing: 0.04, substeps: )" + std::to_string(substeps) + ", viscosity: " +
                                                 std::to_string(viscosity) + ", gravity: " + gravity + R"( }
domain: { min: [0, 0, 0], max: [1.2, 0.6, 0.6] }
fluid:
  - box: { min: [0.2, 0.2, 0.16], max: [0.6, 0.24, 0.44] }
    velocity: [)" + std::to_string(slide[0]) + ", " + std::to_string(slide[1]) + ", " +
                                                 std::to_string(slide[2]) + R"(]
colliders:
  - box: { min: [0.08, 0.1, 0.08], max: [1.12, 0.2, 0.52] }
    )" + collider + "\n",
                                             "slide.yaml");
  static ClContext cl("", false);
  Solver solver(scene, cl);
  REQUIRE(solver.num_particles() == 70);
  std::vector<Vec3> mean;
  if (spread) *spread = 0;
  for (int f = 0; f <= scene.output.frames; ++f) {
    if (f > 0) solver.advance_frame();
    const ParticleFrame frame = solver.read_frame(f);
    Vec3 m{0, 0, 0}, x{0, 0, 0};
    for (std::size_t i = 0; i < frame.size(); ++i)
      for (int a = 0; a < 3; ++a) {
        m[a] += frame.velocities[3 * i + a] / double(frame.size());
        x[a] += frame.positions[3 * i + a] / double(frame.size());
      }
    if (mean_position) mean_position->push_back(x);
    for (std::size_t i = 0; i < frame.size() && spread; ++i)
      for (int a = 0; a < 3; ++a) *spread = std::max(*spread, std::abs(frame.velocities[3 * i + a] - m[a]));
    mean.push_back(m);
  }
  return mean;
}

}  // namespace

TEST_CASE("friction takes its share of the tangential velocity per 1/60 s of contact, at any time step; 0 keeps it, 1 sticks",
          "[colliders][friction]") {
  const double v0 = 0.5;
  for (int substeps : {2, 8}) {
    // No viscosity and free slip: friction alone acts on the layer.
    for (double friction : {0.0, 0.5, 1.0}) {
      double spread = 0;
      const std::vector<Vec3> v =
          layer_velocity("friction: " + std::to_string(friction) + "\n    slip: free_slip", {v0, 0, 0}, 0, substeps, &spread);
      for (int f = 1; f < static_cast<int>(v.size()); ++f) {
        // f frames of contact, each 1/60 s: (1 - friction)^f of the sliding speed is left.
        const double want = v0 * std::pow(1 - friction, f);
        INFO(substeps << " substeps, friction " << friction << ", frame " << f << ": sliding at " << v[f][0]
                      << " m/s, want " << want << "; particles differ by up to " << spread << " m/s");
        CHECK(v[f][0] == Approx(want).margin(0.01 * v0));
        CHECK(std::abs(v[f][1]) < 0.01 * v0);  // resting on the collider, not bouncing off it
        CHECK(std::abs(v[f][2]) < 1e-3 * v0);
      }
      CHECK(spread < 0.01 * v0);
    }
  }
  // Without gravity, a layer lifting off slowly (it stays within the contact distance for these
  // 4 frames) loses only its tangential velocity: the normal part is not friction's.
  const std::vector<Vec3> v = layer_velocity("friction: 0.5\n    slip: free_slip", {v0, 0.1, 0}, 0, 4, nullptr, "[0, 0, 0]");
  for (int f = 1; f < static_cast<int>(v.size()); ++f) {
    INFO("lifting off, frame " << f << ": " << v[f][0] << " m/s along, " << v[f][1] << " m/s away");
    CHECK(v[f][0] == Approx(v0 * std::pow(0.5, f)).margin(0.01 * v0));
    CHECK(v[f][1] == Approx(0.1).epsilon(0.01));
  }
}

TEST_CASE("no_slip drags the water beside a collider to the collider's velocity, free_slip does not, "
          "and a moving collider gives the fluid its velocity",
          "[colliders][slip][moving]") {
  // XSPH with c = 0.1 counts the collider as fluid moving with it, covering `covered` of the
  // layer's neighborhood: a no-slip step takes c x covered of the velocity relative to it, a
  // free-slip one only its normal part (zero here).
  const double c = 0.1, covered = covered_at_contact(), u = 0.3;
  const double keep_per_frame = std::pow(1 - c * covered, 4);  // 4 substeps a frame
  INFO("a solid covers " << covered << " of the rest density half a spacing from it");
  REQUIRE(covered == Approx(0.1136).epsilon(0.001));  // 1.88 of the lattice's 16.55 (8 of them its own)
  // The collider sliding along x at u under a layer at rest (its top stays at y = 0.2).
  const std::string moving = "animation: { keys: [{ time: 0 }, { time: 1, translate: [" + std::to_string(u) + ", 0, 0] }] }";
  SECTION("a layer sliding over a still collider") {
    const std::vector<Vec3> no_slip = layer_velocity("slip: no_slip", {0.5, 0, 0}, c, 4);
    const std::vector<Vec3> free_slip = layer_velocity("slip: free_slip", {0.5, 0, 0}, c, 4);
    for (int f = 1; f <= 4; ++f) {
      INFO("frame " << f << ": no_slip " << no_slip[f][0] << " m/s, free_slip " << free_slip[f][0] << " m/s, want "
                    << 0.5 * std::pow(keep_per_frame, f) << " and 0.5");
      CHECK(no_slip[f][0] == Approx(0.5 * std::pow(keep_per_frame, f)).epsilon(0.005));
      CHECK(free_slip[f][0] == Approx(0.5).epsilon(0.005));
    }
  }
  SECTION("a collider sliding under a layer at rest") {
    const std::vector<Vec3> no_slip = layer_velocity(moving + "\n    slip: no_slip", {0, 0, 0}, c, 4);
    const std::vector<Vec3> free_slip = layer_velocity(moving + "\n    slip: free_slip", {0, 0, 0}, c, 4);
    const std::vector<Vec3> sticking = layer_velocity(moving + "\n    slip: free_slip\n    friction: 1", {0, 0, 0}, 0, 4);
    for (int f = 1; f <= 4; ++f) {
      INFO("frame " << f << ": no_slip " << no_slip[f][0] << " m/s, free_slip " << free_slip[f][0]
                    << " m/s, friction 1 " << sticking[f][0] << " m/s; the collider at " << u << " m/s");
      CHECK(no_slip[f][0] == Approx(u * (1 - std::pow(keep_per_frame, f))).epsilon(0.005));
      CHECK(std::abs(free_slip[f][0]) < 1e-3 * u);
      CHECK(sticking[f][0] == Approx(u).epsilon(0.01));
    }
  }
  SECTION("a collider rising under a layer carries it up at its speed") {
    std::vector<Vec3> x;
    const std::vector<Vec3> v =
        layer_velocity("slip: free_slip\n    animation: { keys: [{ time: 0 }, { time: 1, translate: [0, 0.2, 0] }] }",
                       {0, 0, 0}, 0, 4, nullptr, "[0, -9.81, 0]", &x);
    for (int f = 1; f <= 4; ++f) {
      // Half a spacing above the collider's top where it is at the end of the frame's last step.
      const double top = 0.2 + 0.2 * f / 60.0;
      INFO("frame " << f << ": the layer rises at " << v[f][1] << " m/s on a collider rising at 0.2 m/s, at y = " << x[f][1]
                    << ", the collider's top + half a spacing " << top + 0.02);
      CHECK(v[f][1] == Approx(0.2).epsilon(0.01));
      CHECK(x[f][1] == Approx(top + 0.02).margin(1e-4));  // a step behind would be 8e-4 m lower
    }
  }
}
