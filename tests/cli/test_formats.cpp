// Particle formats through the pbf binary: PLY next to VTU holds the same particles, bit for bit;
// a PLY-only folder is written, resumed and surfaced like a VTU one.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "pbf/io.hpp"
#include "pbf/scene.hpp"
#include "support/bits.hpp"
#include "support/files.hpp"
#include "support/run_pbf.hpp"
#include "support/source_path.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

// tests/data/dcc/small_dam.yaml for 3 frames, with the given particle formats, as a file in dir.
fs::path small_dam(const fs::path& dir, bool vtu, bool ply, bool surface) {
  Scene scene = load_scene(source_path("tests/data/dcc/small_dam.yaml"));
  scene.output.frames = 3;
  scene.output.particle_formats = {vtu, ply};
  scene.output.surface.enabled = surface;
  const fs::path path = dir / "scene.in.yaml";
  std::ofstream(path) << to_yaml(scene);
  return path;
}

}  // namespace

TEST_CASE("pbf run with format [vtu, ply]: the PLY frames hold the VTU's particles, bit for bit", "[cli][formats]") {
  const fs::path dir = fresh_dir("formats-both");
  const fs::path scene = small_dam(dir, true, true, false);
  REQUIRE(run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(dir / "a") + " -q").status == 0);
  REQUIRE(run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(dir / "b") + " -q").status == 0);
  CHECK(list_frames(dir / "a/particles", "small_dam", "ply") == std::vector<int>{0, 1, 2, 3});
  for (int f = 0; f <= 3; ++f) {
    INFO("frame " << f);
    const std::string ply = "particles/" + frame_file_name("small_dam", f, "ply");
    const ParticleFrame from_ply = read_ply(dir / "a" / ply);
    const ParticleFrame from_vtu = read_vtu(dir / "a/particles" / frame_file_name("small_dam", f, "vtu"));
    CHECK(from_ply.size() == 700);
    CHECK(from_ply.time == from_vtu.time);
    CHECK(same_bits(from_ply.positions, from_vtu.positions));
    CHECK(same_bits(from_ply.velocities, from_vtu.velocities));
    CHECK(same_bits(from_ply.densities, from_vtu.densities));
    CHECK(from_ply.ids == from_vtu.ids);
    CHECK(read_file(dir / "a" / ply) == read_file(dir / "b" / ply));  // deterministic bytes
  }
  fs::remove_all(dir);
}

TEST_CASE("a PLY-only folder: no VTU, resumed as finished, stale frames removed, pbf surface reads it",
          "[cli][formats]") {
  const fs::path dir = fresh_dir("formats-ply");
  const fs::path out = dir / "out";
  REQUIRE(run_pbf("run " + shell_arg(small_dam(dir, false, true, true)) + " -o " + shell_arg(out) + " -q").status == 0);
  CHECK(list_frames(out / "particles", "small_dam", "vtu").empty());
  CHECK_FALSE(fs::exists(out / "particles/small_dam.pvd"));
  CHECK(list_frames(out / "particles", "small_dam", "ply") == std::vector<int>{0, 1, 2, 3});

  const CommandResult resumed = run_pbf("run " + shell_arg(dir / "scene.in.yaml") + " -o " + shell_arg(out) + " --resume");
  CHECK(resumed.status == 0);
  CHECK_THAT(resumed.output, Catch::Contains("nothing to do"));

  // `pbf surface` on the PLY frames gives the files inline surfacing gave.
  const std::string inline_vdb = read_file(out / "surface/small_dam.0002.vdb");
  fs::remove_all(out / "surface");
  const CommandResult surfaced = run_pbf("surface " + shell_arg(out) + " -q");
  CHECK(surfaced.status == 0);
  CHECK(read_file(out / "surface/small_dam.0002.vdb") == inline_vdb);

  // A fresh run of fewer frames removes the PLY frames past its last one.
  Scene shorter = load_scene((dir / "scene.in.yaml").string());
  shorter.output.frames = 1;
  std::ofstream(dir / "short.yaml") << to_yaml(shorter);
  REQUIRE(run_pbf("run " + shell_arg(dir / "short.yaml") + " -o " + shell_arg(out) + " -q").status == 0);
  CHECK(list_frames(out / "particles", "small_dam", "ply") == std::vector<int>{0, 1});
  fs::remove_all(dir);
}
