// Colliders in whole runs: no particle ever inside a solid, static or moving, mesh or analytic;
// a mesh floor holds a column as the domain's floor does.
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
