/// @file test_scene.cpp
/// @brief Scene loading: values and defaults, the round trip through to_yaml, and the broken
///        corpus (tests/data/broken: each file states the position and message it must give).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "pbf/memory.hpp"
#include "pbf/scene.hpp"
#include "support/files.hpp"
#include "support/source_path.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using pbf::SceneError;

namespace {

const fs::path kData = pbf::test::source_path("tests/data");

const std::string kMinimal =
    "domain:\n"
    "  min: [0, 0, 0]\n"
    "  max: [1, 1, 1]\n"
    "fluid:\n"
    "  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.5] }\n";

/// The SceneError that loading `text` throws (the test fails if it loads).
SceneError error_of(const std::string& text, const std::string& name = "test.yaml") {
  try {
    pbf::load_scene_from_string(text, name);
  } catch (const SceneError& e) {
    return e;
  }
  FAIL("loaded without error:\n" << text);
  return SceneError({}, "", "");
}

pbf::Scene load(const std::string& text) { return pbf::load_scene_from_string(text, "t.yaml"); }

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

void check_vec(const pbf::Vec3& a, const pbf::Vec3& b) {
  for (int i = 0; i < 3; ++i) CHECK(a[i] == b[i]);
}

void check_box(const pbf::Box& a, const pbf::Box& b) {
  check_vec(a.min, b.min);
  check_vec(a.max, b.max);
}

void check_sphere(const pbf::Sphere& a, const pbf::Sphere& b) {
  check_vec(a.center, b.center);
  CHECK(a.radius == b.radius);
}

/// Field-by-field equality (exact: the writer must round-trip doubles), all but `source`.
void check_same(const pbf::Scene& a, const pbf::Scene& b) {
  CHECK(a.name == b.name);

  const auto &oa = a.output, &ob = b.output;
  CHECK(oa.fps == ob.fps);
  CHECK(oa.frames == ob.frames);
  CHECK(oa.particles == ob.particles);
  CHECK(oa.particle_formats.vtu == ob.particle_formats.vtu);
  CHECK(oa.particle_formats.ply == ob.particle_formats.ply);
  CHECK(oa.surface.enabled == ob.surface.enabled);
  CHECK(oa.surface.voxel_size == ob.surface.voxel_size);
  CHECK(oa.surface.iso == ob.surface.iso);
  CHECK(oa.surface.smoothing == ob.surface.smoothing);
  CHECK(oa.surface.density_grid == ob.surface.density_grid);
  CHECK(oa.surface.velocity_grid == ob.surface.velocity_grid);
  CHECK(oa.surface.half_float == ob.surface.half_float);
  CHECK(oa.surface.method == ob.surface.method);
  CHECK(oa.surface.kernel_scale == ob.surface.kernel_scale);
  CHECK(oa.mesh.enabled == ob.mesh.enabled);
  CHECK(oa.mesh.formats == ob.mesh.formats);
  CHECK(oa.mesh.adaptivity == ob.mesh.adaptivity);
  CHECK(oa.preview.enabled == ob.preview.enabled);
  CHECK(oa.preview.width == ob.preview.width);
  CHECK(oa.preview.height == ob.preview.height);
  REQUIRE(oa.preview.camera.has_value() == ob.preview.camera.has_value());
  if (oa.preview.camera) {
    check_vec(oa.preview.camera->position, ob.preview.camera->position);
    check_vec(oa.preview.camera->look_at, ob.preview.camera->look_at);
    CHECK(oa.preview.camera->fov == ob.preview.camera->fov);
  }
  CHECK(oa.checkpoint_every == ob.checkpoint_every);
  CHECK(oa.checkpoint_keep == ob.checkpoint_keep);

  const auto &sa = a.solver, &sb = b.solver;
  CHECK(sa.substeps == sb.substeps);
  CHECK(sa.cfl == sb.cfl);
  CHECK(sa.max_substeps == sb.max_substeps);
  CHECK(sa.iterations == sb.iterations);
  CHECK(sa.max_density_error == sb.max_density_error);
  CHECK(sa.min_iterations == sb.min_iterations);
  CHECK(sa.max_iterations == sb.max_iterations);
  CHECK(sa.chebyshev == sb.chebyshev);
  check_vec(sa.gravity, sb.gravity);
  CHECK(sa.particle_spacing == sb.particle_spacing);
  CHECK(sa.kernel_radius == sb.kernel_radius);
  CHECK(sa.rest_density == sb.rest_density);
  CHECK(sa.relaxation == sb.relaxation);
  CHECK(sa.artificial_pressure.k == sb.artificial_pressure.k);
  CHECK(sa.artificial_pressure.n == sb.artificial_pressure.n);
  CHECK(sa.artificial_pressure.dq == sb.artificial_pressure.dq);
  CHECK(sa.vorticity == sb.vorticity);
  CHECK(sa.viscosity == sb.viscosity);
  CHECK(sa.surface_tension == sb.surface_tension);
  CHECK(sa.max_particles == sb.max_particles);
  const auto &wa = a.whitewater, &wb = b.whitewater;
  CHECK(wa.enabled == wb.enabled);
  for (const auto& [pa, pb] : {std::pair{wa.trapped_air, wb.trapped_air}, std::pair{wa.wave_crest, wb.wave_crest}}) {
    CHECK(pa.min == pb.min);
    CHECK(pa.max == pb.max);
    CHECK(pa.rate == pb.rate);
  }
  CHECK(wa.min_speed == wb.min_speed);
  CHECK(wa.max_speed == wb.max_speed);
  CHECK(wa.lifetime == wb.lifetime);
  CHECK(wa.drag == wb.drag);
  CHECK(wa.buoyancy == wb.buoyancy);
  CHECK(wa.bubble_drag == wb.bubble_drag);
  CHECK(wa.max_particles == wb.max_particles);

  check_box(a.domain.box, b.domain.box);
  CHECK(a.domain.adhesion == b.domain.adhesion);
  REQUIRE(a.domain.animation.has_value() == b.domain.animation.has_value());
  if (a.domain.animation) {
    CHECK(a.domain.animation->type == b.domain.animation->type);
    CHECK(a.domain.animation->wall == b.domain.animation->wall);
    CHECK(a.domain.animation->amplitude == b.domain.animation->amplitude);
    CHECK(a.domain.animation->period == b.domain.animation->period);
  }

  REQUIRE(a.fluid.size() == b.fluid.size());
  for (std::size_t i = 0; i < a.fluid.size(); ++i) {
    CHECK(a.fluid[i].shape == b.fluid[i].shape);
    check_box(a.fluid[i].box, b.fluid[i].box);
    check_sphere(a.fluid[i].sphere, b.fluid[i].sphere);
    check_vec(a.fluid[i].velocity, b.fluid[i].velocity);
  }
  REQUIRE(a.colliders.size() == b.colliders.size());
  for (std::size_t i = 0; i < a.colliders.size(); ++i) {
    CHECK(a.colliders[i].shape == b.colliders[i].shape);
    check_box(a.colliders[i].box, b.colliders[i].box);
    check_sphere(a.colliders[i].sphere, b.colliders[i].sphere);
    CHECK(a.colliders[i].adhesion == b.colliders[i].adhesion);
  }
  REQUIRE(a.emitters.size() == b.emitters.size());
  for (std::size_t i = 0; i < a.emitters.size(); ++i) {
    CHECK(a.emitters[i].shape == b.emitters[i].shape);
    check_box(a.emitters[i].box, b.emitters[i].box);
    check_sphere(a.emitters[i].sphere, b.emitters[i].sphere);
    check_vec(a.emitters[i].normal, b.emitters[i].normal);
    check_vec(a.emitters[i].velocity, b.emitters[i].velocity);
    CHECK(a.emitters[i].start == b.emitters[i].start);
    CHECK(a.emitters[i].end == b.emitters[i].end);
  }
  REQUIRE(a.sinks.size() == b.sinks.size());
  for (std::size_t i = 0; i < a.sinks.size(); ++i) {
    CHECK(a.sinks[i].shape == b.sinks[i].shape);
    check_box(a.sinks[i].box, b.sinks[i].box);
    check_sphere(a.sinks[i].sphere, b.sinks[i].sphere);
  }
}

/// load(to_yaml(s)) equals s, and writing that again gives the same text.
void check_round_trip(const pbf::Scene& scene) {
  const std::string text = pbf::to_yaml(scene);
  INFO(text);
  const pbf::Scene again = pbf::load_scene_from_string(text, "written.yaml");
  check_same(scene, again);
  CHECK(pbf::to_yaml(again) == text);
}

/// The two header lines of a broken scene: `# expect-line: L[:C]` and `# expect-message: text`.
struct Expectation {
  int line = 0;
  int column = 0;  ///< 0: not stated
  std::string message;
};

Expectation read_expectation(const fs::path& file) {
  std::ifstream in(file);
  std::string position, message;
  std::getline(in, position);
  std::getline(in, message);
  const std::string line_tag = "# expect-line: ";
  const std::string message_tag = "# expect-message: ";
  REQUIRE(starts_with(position, line_tag));
  REQUIRE(starts_with(message, message_tag));
  Expectation e;
  position = position.substr(line_tag.size());
  const std::size_t colon = position.find(':');
  e.line = std::stoi(position.substr(0, colon));
  if (colon != std::string::npos) e.column = std::stoi(position.substr(colon + 1));
  e.message = message.substr(message_tag.size());
  const std::size_t end = e.message.find_last_not_of(" \t\r");  // tolerate CRLF checkouts
  e.message.erase(end == std::string::npos ? 0 : end + 1);
  REQUIRE(!e.message.empty());
  return e;
}

}  // namespace

TEST_CASE("a scene with every key set loads those values", "[scene]") {
  const std::string path = (kData / "valid" / "full.yaml").string();
  const pbf::Scene s = pbf::load_scene(path);
  CHECK(s.source == path);
  CHECK(s.name == "full-scene_2");

  CHECK(s.output.fps == 24);
  CHECK(s.output.frames == 48);
  CHECK_FALSE(s.output.particles);
  CHECK(s.output.surface.enabled);
  CHECK(s.output.surface.voxel_size == 0.015);
  CHECK(s.output.surface.iso == 0.4);
  CHECK(s.output.surface.smoothing == 2);
  CHECK(s.output.surface.density_grid);
  CHECK(s.output.surface.velocity_grid);
  CHECK(s.output.surface.half_float);
  CHECK(s.output.surface.method == pbf::SurfaceOutput::Method::Anisotropic);
  CHECK(s.output.surface.kernel_scale == 3);
  CHECK(s.output.mesh.enabled);
  CHECK(s.output.mesh.formats == std::vector<pbf::MeshOutput::Format>{pbf::MeshOutput::Format::Obj, pbf::MeshOutput::Format::Ply});
  CHECK(s.output.mesh.adaptivity == 0.25);
  CHECK(s.output.preview.enabled);
  CHECK(s.output.preview.width == 320);
  CHECK(s.output.preview.height == 240);
  REQUIRE(s.output.preview.camera);
  check_vec(s.output.preview.camera->position, {3, 2, 4});
  check_vec(s.output.preview.camera->look_at, {0.8, 0.4, 0.3});
  CHECK(s.output.preview.camera->fov == 50);
  CHECK(s.output.checkpoint_every == 10);
  CHECK(s.output.checkpoint_keep == 5);

  CHECK(s.solver.substeps == 3);
  CHECK(s.solver.cfl == 0.3);
  CHECK(s.solver.max_substeps == 12);
  CHECK(s.solver.iterations == 6);
  CHECK(s.solver.max_density_error == 0.005);
  CHECK(s.solver.min_iterations == 1);
  CHECK(s.solver.max_iterations == 40);
  CHECK(s.solver.chebyshev == 0.7);
  check_vec(s.solver.gravity, {0, 0, -9.81});
  CHECK(s.solver.particle_spacing == 0.025);
  CHECK(s.solver.kernel_radius == 0.0625);
  CHECK(s.solver.rest_density == 998.2);
  CHECK(s.solver.relaxation == 50);
  CHECK(s.solver.artificial_pressure.k == 0.05);
  CHECK(s.solver.artificial_pressure.n == 3);
  CHECK(s.solver.artificial_pressure.dq == 0.25);
  CHECK(s.solver.vorticity == 0.001);
  CHECK(s.solver.viscosity == 0.02);
  CHECK(s.solver.surface_tension == 0.05);

  check_box(s.domain.box, {{-0.1, 0, 0}, {1.5, 0.8, 0.6}});
  CHECK(s.domain.adhesion == 0.3);
  REQUIRE(s.domain.animation);
  CHECK(s.domain.animation->type == pbf::WallAnimation::Type::Compress);
  CHECK(s.domain.animation->wall == pbf::WallAnimation::Wall::BothZ);
  CHECK(s.domain.animation->amplitude == 0.1);
  CHECK(s.domain.animation->period == 3.5);

  REQUIRE(s.fluid.size() == 2);
  CHECK(s.fluid[0].shape == pbf::FluidVolume::Shape::Box);
  check_box(s.fluid[0].box, {{-0.1, 0, 0}, {0.3, 0.6, 0.6}});
  check_vec(s.fluid[0].velocity, {0.5, 0, 0});
  CHECK(s.fluid[1].shape == pbf::FluidVolume::Shape::Sphere);
  check_sphere(s.fluid[1].sphere, {{1.2, 0.5, 0.3}, 0.1});
  check_vec(s.fluid[1].velocity, {0, 0, 0});

  REQUIRE(s.colliders.size() == 2);
  CHECK(s.colliders[0].shape == pbf::Collider::Shape::Box);
  check_box(s.colliders[0].box, {{0.8, -0.1, 0.2}, {0.9, 0.2, 0.4}});  // reaches through the floor
  CHECK(s.colliders[1].shape == pbf::Collider::Shape::Sphere);
  check_sphere(s.colliders[1].sphere, {{1.0, 0.2, 0.3}, 0.08});
  CHECK(s.colliders[0].adhesion == 0);  // the default
  CHECK(s.colliders[1].adhesion == 0.8);

  CHECK(s.solver.max_particles == 90000);
  REQUIRE(s.emitters.size() == 3);
  CHECK(s.emitters[0].shape == pbf::Emitter::Shape::Disc);
  check_sphere(s.emitters[0].sphere, {{0.5, 0.3, 0.3}, 0.05});
  check_vec(s.emitters[0].normal, {0.6, 0.8, 0});            // normalised
  check_vec(s.emitters[0].velocity, {1.2, 1.6, 0});          // speed 2 along the normal
  CHECK(s.emitters[0].start == 0);                            // default
  CHECK(std::isinf(s.emitters[0].end));                      // default: the run's end
  CHECK(s.emitters[1].shape == pbf::Emitter::Shape::Box);
  check_box(s.emitters[1].box, {{0.6, 0.5, 0.2}, {0.7, 0.6, 0.3}});
  check_vec(s.emitters[1].velocity, {0, -1, 0});
  CHECK(s.emitters[1].start == 0.5);
  CHECK(s.emitters[1].end == 1.5);
  CHECK(s.emitters[2].shape == pbf::Emitter::Shape::Sphere);
  check_sphere(s.emitters[2].sphere, {{1.2, 0.6, 0.3}, 0.05});
  check_vec(s.emitters[2].normal, {0, 1, 0});                // unused, the default
  REQUIRE(s.sinks.size() == 2);
  CHECK(s.sinks[0].shape == pbf::Sink::Shape::Box);
  check_box(s.sinks[0].box, {{1.4, -0.1, 0}, {1.6, 0.05, 0.6}});  // reaches through the walls
  CHECK(s.sinks[1].shape == pbf::Sink::Shape::Sphere);
  check_sphere(s.sinks[1].sphere, {{0.1, 0.1, 0.1}, 0.05});

  const pbf::WhitewaterSettings& w = s.whitewater;
  CHECK(w.enabled);
  CHECK(w.trapped_air.min == 4);
  CHECK(w.trapped_air.max == 16);
  CHECK(w.trapped_air.rate == 500);
  CHECK(w.wave_crest.min == 0.5);
  CHECK(w.wave_crest.max == 3);
  CHECK(w.wave_crest.rate == 700);
  CHECK(w.min_speed == 0.5);
  CHECK(w.max_speed == 3);
  CHECK(w.lifetime == 1.5);
  CHECK(w.drag == 0.4);
  CHECK(w.buoyancy == 1.5);
  CHECK(w.bubble_drag == 0.3);
  CHECK(w.max_particles == 50000);
}

TEST_CASE("a minimal scene gets every default, resolved from particle_spacing", "[scene]") {
  const pbf::Scene s = pbf::load_scene_from_string(kMinimal, "minimal");
  CHECK(s.source == "minimal");
  CHECK(s.name == "scene");
  CHECK(s.output.fps == 30);
  CHECK(s.output.frames == 90);
  CHECK(s.output.particles);
  CHECK_FALSE(s.output.surface.enabled);
  CHECK(s.output.surface.voxel_size == 0.01);  // particle_spacing / 2
  CHECK(s.output.surface.iso == 0.5);  // the spray method's default
  CHECK(s.output.surface.method == pbf::SurfaceOutput::Method::Spray);
  CHECK(s.output.surface.kernel_scale == 2);  // the solver's kernel_radius / particle_spacing
  CHECK_FALSE(s.output.mesh.enabled);
  CHECK(s.output.mesh.formats == std::vector<pbf::MeshOutput::Format>{pbf::MeshOutput::Format::Ply, pbf::MeshOutput::Format::Vtp});
  CHECK(s.output.mesh.adaptivity == 0);
  CHECK(s.output.surface.smoothing == 0);
  CHECK_FALSE(s.output.preview.enabled);
  CHECK(s.output.preview.width == 640);
  CHECK(s.output.preview.height == 360);
  CHECK_FALSE(s.output.preview.camera);
  CHECK(s.output.checkpoint_every == 0);
  CHECK(s.output.checkpoint_keep == 3);
  CHECK(s.solver.substeps == 0);  // auto: from solver.cfl
  CHECK(s.solver.cfl == 0.4);
  CHECK(s.solver.max_substeps == 0);  // auto: substep_limit follows the scene
  CHECK(s.solver.iterations == 0);  // auto: until solver.max_density_error
  CHECK(s.solver.max_density_error == 0.007);
  CHECK(s.solver.min_iterations == 1);
  CHECK(s.solver.max_iterations == 100);
  CHECK(s.solver.chebyshev == 0.95);
  check_vec(s.solver.gravity, {0, -9.81, 0});
  CHECK(s.solver.particle_spacing == 0.02);
  CHECK(s.solver.kernel_radius == 0.04);  // 2 x particle_spacing
  CHECK(s.solver.rest_density == 1000);
  CHECK(s.solver.relaxation == 0);  // left to the solver
  CHECK(s.solver.artificial_pressure.k == 0.1);
  CHECK(s.solver.artificial_pressure.n == 4);
  CHECK(s.solver.artificial_pressure.dq == 0.2);
  CHECK(s.solver.vorticity == 0);
  CHECK(s.solver.viscosity == 0.01);
  CHECK(s.solver.surface_tension == 0);
  CHECK(s.domain.adhesion == 0);
  CHECK_FALSE(s.whitewater.enabled);
  CHECK(s.whitewater.trapped_air.min == 5);
  CHECK(s.whitewater.wave_crest.rate == 1000);
  CHECK(s.whitewater.max_particles == 0);  // auto
  CHECK_FALSE(s.domain.animation);
  REQUIRE(s.fluid.size() == 1);
  check_vec(s.fluid[0].velocity, {0, 0, 0});
  CHECK(s.colliders.empty());
}

TEST_CASE("resolved defaults follow a given particle_spacing", "[scene]") {
  const pbf::Scene s = pbf::load_scene_from_string(kMinimal + "solver: { particle_spacing: 0.05 }\n", "t");
  CHECK(s.solver.kernel_radius == 0.1);
  CHECK(s.output.surface.voxel_size == 0.025);
}

TEST_CASE("the full example of the scene format loads", "[scene]") {
  const pbf::Scene s = pbf::load_scene((kData / "valid" / "dam_break.yaml").string());
  CHECK(s.name == "dam_break");
  CHECK(s.solver.relaxation == 100);
  CHECK(s.solver.kernel_radius == 0.04);
  REQUIRE(s.domain.animation);
  CHECK(s.domain.animation->type == pbf::WallAnimation::Type::Sine);
  CHECK(s.domain.animation->wall == pbf::WallAnimation::Wall::MaxX);
  CHECK(s.fluid.size() == 2);
  CHECK(s.colliders.size() == 2);
}

TEST_CASE("to_yaml round-trips every valid scene", "[scene]") {
  for (const auto& file : pbf::test::yaml_files(kData / "valid")) {
    DYNAMIC_SECTION(file.filename().string()) {
      const pbf::Scene s = pbf::load_scene(file.string());
      check_round_trip(s);
      const std::string text = pbf::to_yaml(s);
      CHECK(starts_with(text, "version: 1\n"));
      CHECK(text.find("kernel_radius:") != std::string::npos);  // resolved defaults are written
      CHECK(text.find("voxel_size:") != std::string::npos);
      CHECK(text.find("colliders:") != std::string::npos);
    }
  }
}

TEST_CASE("to_yaml writes doubles that read back exactly", "[scene]") {
  pbf::Scene s = pbf::load_scene_from_string(kMinimal, "t");
  s.solver.particle_spacing = 1.0 / 30;
  s.solver.kernel_radius = (0.1 + 0.2) / 4;  // 0.07500000000000001
  s.solver.gravity = {1e-300, -9.81, 5e-324};
  s.output.fps = 1000.0 / 7;
  s.solver.relaxation = 123456789.125;
  s.fluid[0].box.max = {std::nextafter(0.5, 0.0), 0.5, 0.5};
  check_round_trip(s);
}

TEST_CASE("to_yaml writes the optional camera and animation only when set", "[scene]") {
  pbf::Scene s = pbf::load_scene_from_string(kMinimal, "t");
  std::string text = pbf::to_yaml(s);
  CHECK(text.find("camera") == std::string::npos);
  CHECK(text.find("animation") == std::string::npos);
  CHECK(text.find("relaxation") == std::string::npos);  // 0: the solver's choice, not a value
  CHECK(text.find("colliders: []") != std::string::npos);

  s.output.preview.camera = pbf::Camera{{1, 2, 3}, {0, 0, 0}, 60};
  using Anim = pbf::WallAnimation;
  s.domain.animation = Anim{Anim::Type::Ramp, Anim::Wall::MinZ, 0.3, 4};
  s.solver.relaxation = 7;
  text = pbf::to_yaml(s);
  CHECK(text.find("camera:") != std::string::npos);
  CHECK(text.find("type: ramp") != std::string::npos);
  CHECK(text.find("wall: min_z") != std::string::npos);
  CHECK(text.find("relaxation: 7") != std::string::npos);
  check_round_trip(s);
}

TEST_CASE("to_yaml of a scene built in code leaves unresolved sizes to the loader", "[scene]") {
  pbf::Scene s;  // kernel_radius and voxel_size 0: not yet resolved
  s.domain.box = {{0, 0, 0}, {1, 1, 1}};
  s.fluid.push_back(pbf::FluidVolume{});
  s.fluid[0].box = {{0, 0, 0}, {0.5, 0.5, 0.5}};
  const pbf::Scene loaded = pbf::load_scene_from_string(pbf::to_yaml(s), "t");
  CHECK(loaded.solver.kernel_radius == 0.04);
  CHECK(loaded.output.surface.voxel_size == 0.01);
}

TEST_CASE("messages carry the exact file:line:col, key path, expected and found", "[scene]") {
  SECTION("the design's example") {
    const SceneError e = error_of("solver:\n  iterations: four\n" + kMinimal, "scenes/broken.yaml");
    CHECK(std::string(e.what()) ==
          R"(scenes/broken.yaml:2:15: solver.iterations: expected auto or an integer in [1, 100], got "four")");
    CHECK(e.loc().file == "scenes/broken.yaml");
    CHECK(e.loc().line == 2);
    CHECK(e.loc().column == 15);
    CHECK(e.key_path() == "solver.iterations");
    CHECK(e.problem() == R"(expected auto or an integer in [1, 100], got "four")");
  }
  SECTION("an unknown key points at the key and suggests the nearest") {
    const SceneError e = error_of("solver:\n    substep: 4\n" + kMinimal);
    CHECK(std::string(e.what()) == R"(test.yaml:2:5: solver.substep: unknown key; did you mean "substeps"?)");
  }
  SECTION("a sequence index and a nested flow map") {
    const SceneError e = error_of(kMinimal + "  - sphere: {center: [0.5, 0.5, 0.5], radius: -1}\n");
    CHECK(std::string(e.what()) == "test.yaml:6:47: fluid[1].sphere.radius: expected a number in (0, 1000000], got -1");
  }
  SECTION("a vector element") {
    const SceneError e = error_of("solver:\n  gravity: [0, -9.81, zero]\n" + kMinimal);
    CHECK(std::string(e.what()) == R"(test.yaml:2:23: solver.gravity[2]: expected a number in [-10000, 10000], got "zero")");
  }
  SECTION("a missing required key points at the map that lacks it") {
    const SceneError e = error_of("name: x\n\ndomain:\n  max: [1, 1, 1]\nfluid: []\n");
    CHECK(std::string(e.what()) == R"(test.yaml:4:3: domain: missing required key "min")");
  }
  SECTION("a fluid volume outside the domain") {
    const SceneError e = error_of(kMinimal + "  - box: {min: [0.5, 0.5, 0.5], max: [1, 1, 1.25]}\n");
    CHECK(std::string(e.what()) ==
          "test.yaml:6:10: fluid[1].box: expected a volume inside the domain [0, 0, 0]..[1, 1, 1], "
          "got [0.5, 0.5, 0.5]..[1, 1, 1.25]");
  }
}

TEST_CASE("invalid YAML reports the parser's position and message once", "[scene]") {
  const SceneError e = error_of("domain:\n  min: [0, 0, 0\n  max: [1, 1, 1]\n", "bad.yaml");
  const std::string what = e.what();
  CHECK(starts_with(what, "bad.yaml:" + std::to_string(e.loc().line) + ":"));
  CHECK(e.loc().line >= 2);
  CHECK(what.find(": invalid YAML: ") != std::string::npos);
  CHECK(what.find("yaml-cpp: error at line") == std::string::npos);
}

TEST_CASE("a file that cannot be read names the file and the reason", "[scene]") {
  const std::string path = (kData / "no_such_scene.yaml").string();
  try {
    pbf::load_scene(path);
    FAIL("loaded a missing file");
  } catch (const SceneError& e) {
    CHECK(std::string(e.what()) == path + ": cannot read scene file (No such file or directory)");
    CHECK(e.loc().line == 0);
  }
  const std::string dir = kData.string();
  try {
    pbf::load_scene(dir);
    FAIL("loaded a directory");
  } catch (const SceneError& e) {
    CHECK(std::string(e.what()) == dir + ": cannot read scene file (Is a directory)");
  }
}

TEST_CASE("volumes may touch the domain walls within 1e-9", "[scene]") {
  const std::string head = "domain: {min: [0, 0, 0], max: [1, 1, 1]}\nfluid:\n";
  CHECK_NOTHROW(load(head + "  - box: {min: [0, 0, 0], max: [1.0000000005, 1, 1]}\n"));
  CHECK_NOTHROW(load(head + "  - sphere: {center: [0.5, 0.5, 0.5], radius: 0.5}\n"));
  CHECK_THROWS_AS(load(head + "  - box: {min: [0, 0, 0], max: [1.00000001, 1, 1]}\n"), SceneError);
  CHECK_THROWS_AS(load(head + "  - box: {min: [-0.00000001, 0, 0], max: [1, 1, 1]}\n"), SceneError);
}

TEST_CASE("colliders must overlap the domain but may reach through its walls", "[scene]") {
  const std::string head = kMinimal + "colliders:\n";
  CHECK_NOTHROW(load(head + "  - box: {min: [0.8, -1, 0.2], max: [0.9, 0.2, 0.4]}\n"));
  CHECK_NOTHROW(load(head + "  - sphere: {center: [1.1, 0.5, 0.5], radius: 0.2}\n"));
  CHECK_THROWS_AS(load(head + "  - box: {min: [1, 0, 0], max: [2, 1, 1]}\n"), SceneError);
  // Near the corner of the domain but outside it: its bounding box overlaps, the sphere does not.
  CHECK_THROWS_AS(load(head + "  - sphere: {center: [1.2, 1.2, 1.2], radius: 0.3}\n"), SceneError);
}

TEST_CASE("numbers, integers and booleans are read strictly", "[scene]") {
  CHECK(load(kMinimal + "solver: {rest_density: 1e3}\n").solver.rest_density == 1000);
  CHECK(load(kMinimal + "solver: {rest_density: +998.5}\n").solver.rest_density == 998.5);
  CHECK(load(kMinimal + "solver: {viscosity: .5}\n").solver.viscosity == 0.5);
  CHECK(load(kMinimal + "solver: {iterations: 7}\n").solver.iterations == 7);
  CHECK(load(kMinimal + "solver: {iterations: auto, substeps: auto}\n").solver.iterations == 0);
  CHECK(load(kMinimal + "solver: {substeps: 3}\n").solver.substeps == 3);
  CHECK(load(kMinimal + "output: {particles: false}\n").output.particles == false);
  CHECK(load("version: 1\n" + kMinimal).fluid.size() == 1);

  auto problem = [](const std::string& section) { return error_of(kMinimal + section).problem(); };
  CHECK(problem("solver: {iterations: 4.0}\n") == "expected auto or an integer in [1, 100], got 4.0");
  CHECK(problem("solver: {iterations: 0x10}\n") == R"(expected auto or an integer in [1, 100], got "0x10")");
  CHECK(problem("solver: {viscosity: .nan}\n") == "expected a finite number in [0, 1], got .nan");
  CHECK(problem("solver: {viscosity: 1e999}\n") == "expected a finite number in [0, 1], got 1e999");
  CHECK(problem("output: {particles: 'true'}\n") == R"(expected true or false, got "true")");
  CHECK(problem("output: {particles: [true]}\n") ==
        "expected true, false or a map {enabled, format}, got a sequence of 1 item");
  CHECK(problem("output: {checkpoint_every: 3000000000}\n") ==
        "expected an integer >= 0 that fits in 32 bits, got 3000000000");
}

TEST_CASE("the broken corpus holds a refused file for every rule of bad input the format states", "[scene]") {
  // The rules of the scene format's "Rules for bad input", each with the corpus files that show it
  // and what their message must say: removing a rule's files, or a rule's check, fails here.
  struct Rule {
    const char* rule;
    std::vector<const char*> files;
    const char* message;
  };
  const std::vector<Rule> rules = {
      {"a file that is not valid YAML",
       {"invalid_yaml_bad_indent.yaml", "invalid_yaml_unclosed_flow.yaml", "alias_unknown.yaml", "nested_too_deep.yaml"},
       "invalid YAML"},
      {"not a single scene map", {"top_level_scalar.yaml", "top_level_sequence.yaml", "two_documents.yaml", "empty_file.yaml"}, ""},
      {"a missing required key",
       {"missing_domain.yaml", "missing_fluid.yaml", "missing_domain_max.yaml", "missing_sphere_radius.yaml",
        "camera_missing_look_at.yaml", "emitter_no_velocity.yaml"},
       "missing required key"},
      {"a value of the wrong type",
       {"iterations_word.yaml", "iterations_bool.yaml", "fps_quoted.yaml", "gravity_map.yaml", "gravity_word.yaml",
        "particles_yes.yaml", "velocity_scalar.yaml", "domain_not_a_map.yaml", "solver_not_a_map.yaml",
        "fluid_not_sequence.yaml", "colliders_not_sequence.yaml", "particles_format_unknown.yaml",
        "emitters_not_sequence.yaml", "sinks_not_sequence.yaml", "max_particles_word.yaml"},
       ": expected "},
      {"a value out of range",
       {"substeps_zero.yaml", "fps_zero.yaml", "fps_infinite.yaml", "frames_too_many.yaml", "viscosity_above_one.yaml",
        "vorticity_negative.yaml", "spacing_negative.yaml", "relaxation_zero.yaml", "rest_density_too_large.yaml",
        "animation_period_zero.yaml", "preview_width_small.yaml", "checkpoint_keep_zero.yaml",
        "emitter_end_before_start.yaml", "emitter_disc_velocity_backwards.yaml", "emitter_box_zero_velocity.yaml",
        "surface_tension_negative.yaml", "adhesion_above_one.yaml", "whitewater_max_below_min.yaml"},
       ": expected "},
      {"an unknown key, the nearest known one suggested",
       {"unknown_key_top.yaml", "unknown_key_solver.yaml", "unknown_key_surface.yaml", "unknown_key_fluid_entry.yaml",
        "emitter_key_typo.yaml"},
       "unknown key; did you mean"},
      {"a duplicate key", {"duplicate_key.yaml", "duplicate_key_top.yaml"}, "duplicate key; first given at"},
      {"a fluid volume outside the domain", {"fluid_box_outside_domain.yaml", "fluid_sphere_outside_domain.yaml"},
       "expected a volume inside the domain"},
      {"an emitter outside the domain", {"emitter_outside_domain.yaml"}, "expected an emitter inside the domain"},
      {"an emitter with more or less than one shape", {"emitter_box_and_disc.yaml", "emitter_no_shape.yaml"},
       "expected exactly one of box, sphere, disc, got "},
      {"a kernel radius not larger than the particle spacing",
       {"kernel_radius_below_spacing.yaml", "kernel_radius_equal_spacing.yaml"},
       "solver.kernel_radius: expected a number in (0.02, 0.08] (1 to 4 x particle_spacing)"},
  };
  for (const Rule& rule : rules) {
    for (const char* name : rule.files) {
      const fs::path file = kData / "broken" / name;
      INFO(rule.rule << ": " << file);
      REQUIRE(fs::exists(file));
      const Expectation expect = read_expectation(file);
      CHECK_THAT(expect.message, Catch::Contains(rule.message));
      CHECK_THROWS_WITH(pbf::load_scene(file.string()),
                        Catch::StartsWith(file.string() + ":" + std::to_string(expect.line) + ":") &&
                            Catch::Contains(rule.message) && Catch::Contains(expect.message));
    }
  }
}

TEST_CASE("output.particles: true, false, or a map of enabled and format (vtu, ply or both)", "[scene]") {
  auto formats = [](const std::string& section) {
    const pbf::OutputSettings o = load(kMinimal + section).output;
    return std::string(o.particles ? "on" : "off") + (o.particle_formats.vtu ? " vtu" : "") +
           (o.particle_formats.ply ? " ply" : "");
  };
  CHECK(formats("") == "on vtu");
  CHECK(formats("output: {particles: true}\n") == "on vtu");
  CHECK(formats("output: {particles: false}\n") == "off vtu");
  CHECK(formats("output: {particles: {format: ply}}\n") == "on ply");
  CHECK(formats("output: {particles: {format: [vtu, ply]}}\n") == "on vtu ply");
  CHECK(formats("output: {particles: {format: [ply, vtu]}}\n") == "on vtu ply");
  CHECK(formats("output: {particles: {enabled: false, format: ply}}\n") == "off ply");
  CHECK(formats("output: {particles: {enabled: true}}\n") == "on vtu");

  // The resolved scene says it in the map form, and reads back the same.
  for (const char* section : {"output: {particles: {format: [vtu, ply]}}\n", "output: {particles: false}\n",
                              "output: {particles: {format: ply}}\n"}) {
    const pbf::Scene scene = load(kMinimal + section);
    check_same(scene, pbf::load_scene_from_string(pbf::to_yaml(scene), "resolved.yaml"));
  }
  CHECK_THAT(pbf::to_yaml(load(kMinimal + "output: {particles: {format: [ply, vtu]}}\n")),
             Catch::Contains("particles:\n    enabled: true\n    format: [vtu, ply]\n"));

  auto problem = [](const std::string& section) { return error_of(kMinimal + section).problem(); };
  CHECK(problem("output: {particles: {format: obj}}\n") == R"(expected one of vtu, ply, got "obj")");
  CHECK(problem("output: {particles: {format: plys}}\n") ==
        R"(expected one of vtu, ply, got "plys"; did you mean "ply"?)");
  CHECK(problem("output: {particles: {format: []}}\n") == "expected vtu, ply or a list of them, got an empty sequence");
  CHECK(problem("output: {particles: {format: [ply, ply]}}\n") == R"(expected each format once, got "ply" twice)");
  CHECK(error_of(kMinimal + "output: {particles: {format: [vtu, {x: 1}]}}\n").key_path() ==
        "output.particles.format[1]");
  CHECK(error_of(kMinimal + "output: {particles: {formats: ply}}\n").problem() ==
        R"(unknown key; did you mean "format"?)");
}

TEST_CASE("every broken scene is refused at the stated position with the stated message", "[scene]") {
  for (const auto& file : pbf::test::yaml_files(kData / "broken")) {
    DYNAMIC_SECTION(file.filename().string()) {
      const Expectation expect = read_expectation(file);
      const std::string path = file.string();
      bool refused = false;
      try {
        pbf::load_scene(path);
      } catch (const SceneError& e) {
        refused = true;
        const std::string what = e.what();
        INFO(what);
        REQUIRE(e.loc().file == path);
        REQUIRE(starts_with(what, path + ":"));
        REQUIRE(e.loc().line == expect.line);
        if (expect.column > 0) REQUIRE(e.loc().column == expect.column);
        REQUIRE_THAT(what, Catch::Contains(expect.message));
      }
      REQUIRE(refused);
    }
  }
}

TEST_CASE("a scene file that is not a regular file or is too large is refused without reading it", "[scene]") {
  const fs::path dir = pbf::test::fresh_dir("scene-limits");
  const fs::path fifo = dir / "fifo.yaml";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  // Opening a FIFO without a writer used to block forever; /dev/zero used to be read until memory ran out.
  for (const std::string path : {fifo.string(), std::string("/dev/zero")}) {
    try {
      pbf::load_scene(path);
      FAIL("loaded " << path);
    } catch (const SceneError& e) {
      CHECK(std::string(e.what()) == path + ": cannot read scene file (not a regular file)");
    }
  }
  const fs::path big = dir / "big.yaml";
  std::ofstream(big) << kMinimal << "# " << std::string(pbf::scene_limits::kMaxFileBytes, 'x') << "\n";
  try {
    pbf::load_scene(big.string());
    FAIL("loaded a file over the limit");
  } catch (const SceneError& e) {
    CHECK(std::string(e.what()) == big.string() + ": expected a scene file of at most 33554432 bytes (32 MiB), got " +
                                       std::to_string(fs::file_size(big)) + " bytes");
  }
}

TEST_CASE("long values are refused by length, never matched (a recursive regex overflowed the stack)", "[scene]") {
  for (const std::size_t length : {257u, 30000u, 500000u}) {
    const std::string number(length, '3');
    const SceneError e = error_of("output: {fps: " + number + "}\n" + kMinimal);
    CHECK(std::string(e.what()) == "test.yaml:1:15: output.fps: expected a value of at most 256 characters, got " +
                                       std::to_string(length) + " characters");
  }
  // 256 characters are read as usual: a number of 256 digits is a number, just out of range.
  const SceneError e = error_of("output: {fps: " + std::string(256, '3') + "}\n" + kMinimal);
  CHECK_THAT(e.what(), Catch::Contains("output.fps: expected a number in [0.01, 1000], got 333"));
}

TEST_CASE("keys keep their positions for checks made after loading", "[scene]") {
  const pbf::Scene s = load("solver:\n  particle_spacing: 0.05\noutput:\n  surface: {enabled: true}\n" + kMinimal);
  const pbf::FileLoc spacing = s.where("solver.particle_spacing");
  CHECK(spacing.str() == "t.yaml:2:21");
  CHECK(s.where("fluid[0].box").str() == "t.yaml:9:10");
  // An absent key: the nearest enclosing section the file gives.
  CHECK(s.where("output.surface.voxel_size").str() == "t.yaml:4:12");
  CHECK(s.where("solver.kernel_radius").str() == "t.yaml:2:3");
  CHECK(s.where("colliders").str() == "t.yaml:1:1");
  pbf::Scene built;
  built.source = "code";
  CHECK(built.where("solver.particle_spacing").str() == "code");
}

TEST_CASE("surfacing and previews too large for the memory are refused at their key", "[scene]") {
  const pbf::Scene s = load("output:\n  surface:\n    enabled: true\n    voxel_size: 0.001\n  preview: {width: 4096, height: 4096}\n" +
                            kMinimal);
  // 1000 particles of 0.02 m in voxels of 1 mm: 8e6 voxels, at least 8 bytes each.
  CHECK(pbf::estimate_surface_voxels(s, 1000) == Approx(8e6));
  const std::uint64_t surface = pbf::estimate_surface_memory(s, 1000);
  CHECK(surface >= 64000000u);
  CHECK(surface < 80000000u);
  CHECK_NOTHROW(pbf::check_outputs_fit_memory(s, 1000, surface, true, false));
  try {
    pbf::check_outputs_fit_memory(s, 1000, surface - 1, true, false);
    FAIL("surfacing fits one byte less");
  } catch (const SceneError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("t.yaml:4:17: output.surface.voxel_size: expected a voxel size whose "
                                           "surfacing fits this machine's memory"));
    CHECK_THAT(e.what(), Catch::Contains("at least 8e+06 voxels for 1000 particles"));
  }
  const std::uint64_t preview = pbf::estimate_preview_memory(s, 1000);
  CHECK(preview >= 4096u * 4096u * 11u);
  try {
    pbf::check_outputs_fit_memory(s, 1000, preview - 1, false, true);
    FAIL("the preview fits one byte less");
  } catch (const SceneError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("t.yaml:5:20: output.preview.width: expected a preview size that fits"));
    CHECK_THAT(e.what(), Catch::Contains("got 4096x4096"));
  }
  CHECK(pbf::host_memory_bytes() > (64u << 20));
}

TEST_CASE("the particle-count guard prints sane numbers for absurd spacings", "[scene]") {
  pbf::Scene s = load(kMinimal);
  s.solver.particle_spacing = 1e-30;  // a scene built in code: the loader refuses such a spacing
  try {
    pbf::count_particles(s);
    FAIL("filled a lattice of 1e89 points");
  } catch (const SceneError& e) {
    CHECK(std::string(e.what()) == "t.yaml:1:1: solver.particle_spacing: expected a spacing giving fewer than 2^31 "
                                   "particles, got 1e-30 (about 1.25e+89 particles)");
  }
}

TEST_CASE("surface sizes in particle spacings: resolution and kernel_scale resolve against the spacing", "[scene]") {
  const pbf::Scene s = pbf::load_scene_from_string(
      "solver: { particle_spacing: 0.04, kernel_radius: 0.1 }\n"
      "output: { surface: { resolution: 4, method: density } }\n" + kMinimal, "t");
  CHECK(s.output.surface.voxel_size == Approx(0.01));     // 0.04 / 4
  CHECK(s.output.surface.kernel_scale == Approx(2.5));    // the solver's 0.1 / 0.04
  CHECK(s.output.surface.iso == 0.5);                     // the density method's default
  CHECK(s.output.surface.method == pbf::SurfaceOutput::Method::Density);
  const pbf::Scene again = pbf::load_scene_from_string(pbf::to_yaml(s), "again");
  CHECK(again.output.surface.voxel_size == s.output.surface.voxel_size);
  CHECK(again.output.surface.kernel_scale == s.output.surface.kernel_scale);
}

TEST_CASE("differing_keys names the keys in which two scenes differ, down to one animation key", "[scene]") {
  const std::string base = R"(name: diff
output: { fps: 30, frames: 2 }
solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [1, 1, 1] }
fluid:
  - box: { min: [0, 0, 0], max: [0.3, 0.3, 0.3] }
colliders:
  - box: { min: [0.5, 0, 0.4], max: [0.7, 0.2, 0.6] }
    animation: { keys: [{ time: 0 }, { time: 1, translate: [0.1, 0, 0] }] }
)";
  auto changed = [&](const std::string& from, const std::string& to) {
    std::string text = base;
    text.replace(text.find(from), from.size(), to);
    return pbf::load_scene_from_string(text, "changed.yaml");
  };
  const pbf::Scene scene = pbf::load_scene_from_string(base, "base.yaml");
  using Keys = std::vector<std::string>;
  CHECK(pbf::differing_keys(scene, scene).empty());
  CHECK(pbf::differing_keys(scene, changed("0.05 }", "0.05, viscosity: 0.05 }")) == Keys{"solver.viscosity"});
  CHECK(pbf::differing_keys(scene, changed("translate: [0.1, 0, 0]", "translate: [0.2, 0, 0]")) ==
        Keys{"colliders[0].animation.keys[1].translate[0]"});
  CHECK(pbf::differing_keys(scene, changed("0.3, 0.3] }\n", "0.3, 0.3] }\n  - sphere: { center: [0.3, 0.6, 0.3], radius: 0.1 }\n")) ==
        Keys{"fluid"});
  CHECK(pbf::differing_keys(scene, changed("fps: 30, frames: 2", "fps: 24, frames: 2")) == Keys{"output.fps"});
}
