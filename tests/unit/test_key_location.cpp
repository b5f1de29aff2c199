/// @file test_key_location.cpp
/// @brief locate_key / with_location: a key path found back in the scene file, for refusals made
/// after loading (the device-memory estimate).
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "pbf/key_location.hpp"
#include "support/files.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

const char* kScene =
    "name: located\n"                                       // 1
    "solver:\n"                                             // 2
    "  iterations: 3\n"                                     // 3
    "  particle_spacing:   0.05\n"                          // 4
    "domain: { min: [0, 0, 0], max: [1, 1, 1] }\n"          // 5
    "fluid:\n"                                              // 6
    "  - box: { min: [0, 0, 0], max: [0.5, 0.5, 0.5] }\n"   // 7
    "  - sphere: { center: [0.7, 0.7, 0.7], radius: 0.1 }\n";  // 8

/// kScene as a file in a fresh folder.
fs::path scene_file() { return pbf::test::write_file(pbf::test::fresh_dir("key-location") / "located.yaml", kScene); }

}  // namespace

TEST_CASE("locate_key finds a key's value in the scene file, or its nearest written parent", "[scene]") {
  const fs::path file = scene_file();
  const pbf::Scene scene = pbf::load_scene(file.string());
  auto at = [&](const std::string& key) {
    const pbf::FileLoc loc = pbf::locate_key(scene, key);
    CHECK(loc.file == file.string());
    return std::to_string(loc.line) + ":" + std::to_string(loc.column);
  };
  CHECK(at("solver.particle_spacing") == "4:23");
  CHECK(at("solver.iterations") == "3:15");
  CHECK(at("fluid[1].sphere") == "8:13");
  CHECK(at("fluid[0].box.max") == "7:33");
  CHECK(at("solver.kernel_radius") == "3:3");  // not written: the solver map it would go in
  CHECK(at("output.fps") == "1:1");            // no output section: the file's start
  CHECK(at("fluid[5]") == "7:3");              // past the end: the fluid sequence
}

TEST_CASE("with_location gives a refusal without a position the position of its key", "[scene]") {
  const fs::path file = scene_file();
  const pbf::Scene scene = pbf::load_scene(file.string());
  const pbf::SceneError late(pbf::FileLoc{scene.source}, "solver.particle_spacing", "expected a scene that fits");
  CHECK(std::string(pbf::with_location(scene, late).what()) ==
        file.string() + ":4:23: solver.particle_spacing: expected a scene that fits");
  const pbf::SceneError placed(pbf::FileLoc{scene.source, 2, 1}, "solver", "kept");
  CHECK(pbf::with_location(scene, placed).loc().line == 2);
  // A scene from a string has no file to look in: the error stays as it was.
  const pbf::Scene inline_scene = pbf::load_scene_from_string(kScene, "inline scene");
  CHECK(pbf::locate_key(inline_scene, "solver.particle_spacing").line == 0);
}
