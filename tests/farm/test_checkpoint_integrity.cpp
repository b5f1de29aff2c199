// Checkpoints a resume must not trust: corrupt, of another scene, forged with a valid checksum,
// not files or lying about their size, made on another device. Each is refused with a warning
// (kept under -q) and an older valid one used, or the run refuses to resume.
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "farm_scenes.hpp"
#include "pbf/checkpoint.hpp"
#include "pbf/io.hpp"
#include "pbf/run.hpp"
#include "support/same_outputs.hpp"
#include "support/files.hpp"
#include "support/run_into.hpp"
#include "support/run_pbf.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

fs::path checkpoint_path(const fs::path& dir, int f) { return dir / "checkpoints" / frame_file_name("chunked", f, "pbfck"); }

std::uint64_t fnv1a(const std::string& bytes, std::size_t size) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < size; ++i) h = (h ^ static_cast<unsigned char>(bytes[i])) * 1099511628211ull;
  return h;
}

/// Writes bytes with the trailing FNV-1a checksum recomputed, as a forger would.
void write_with_checksum(const fs::path& path, std::string bytes) {
  const std::uint64_t h = fnv1a(bytes, bytes.size() - 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &h, 8);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

}  // namespace

TEST_CASE("a corrupt or foreign checkpoint is refused and an older valid one used", "[farm]") {
  const Scene scene = chunked_scene(20);
  const fs::path whole = fresh_dir("whole2"), dir = fresh_dir("corrupt");
  run_into(scene, whole);
  run_into(scene, dir, FrameSpan{0, 10});
  const std::string good_vtu = read_file(dir / "particles/chunked.0010.vtu");

  SECTION("corrupt: one flipped byte") {
    std::string bytes = read_file(dir / "checkpoints/chunked.0010.pbfck");
    bytes[bytes.size() / 2] ^= 0x40;
    std::ofstream(dir / "checkpoints/chunked.0010.pbfck", std::ios::binary) << bytes;
    CHECK_THROWS_WITH(read_checkpoint(dir / "checkpoints/chunked.0010.pbfck"),
                      Catch::Contains("chunked.0010.pbfck") && Catch::Contains("corrupt"));
    CHECK_NOTHROW(read_checkpoint(dir / "checkpoints/chunked.0005.pbfck"));
    std::vector<std::string> notes;
    const RunSummary r = run_into(scene, dir, FrameSpan{10, 20}, true, &notes);
    CHECK(r.resumed_from == 5);
    REQUIRE_FALSE(notes.empty());
    CHECK(notes.front().find("corrupt") != std::string::npos);
  }
  SECTION("foreign: a checkpoint of another scene under the same name") {
    Scene other = scene;
    other.solver.viscosity = 0.2;
    const fs::path elsewhere = fresh_dir("other");
    run_into(other, elsewhere, FrameSpan{0, 10});
    for (int f : {5, 10})
      fs::copy_file(elsewhere / "checkpoints" / frame_file_name("chunked", f, "pbfck"),
                    dir / "checkpoints" / frame_file_name("chunked", f, "pbfck"), fs::copy_options::overwrite_existing);
    std::vector<std::string> notes;
    const RunSummary r = run_into(scene, dir, FrameSpan{10, 20}, true, &notes);
    CHECK(r.resumed_from == -1);  // no valid checkpoint left: simulated from frame 0
    REQUIRE(notes.size() >= 2);
    CHECK(notes[0].find("different scene") != std::string::npos);
  }
  require_same_frames(whole, dir, "chunked", 10, 20);
  CHECK(read_file(dir / "particles/chunked.0010.vtu") == good_vtu);  // no output damaged
}

TEST_CASE("a checkpoint valid by its checksum but not by its content is refused, an older one used", "[farm][hardening]") {
  const Scene scene = chunked_scene(40);
  const fs::path dir = fresh_dir("forged");
  run_into(scene, dir, FrameSpan{0, 10});
  Checkpoint good = read_checkpoint(checkpoint_path(dir, 10));
  const std::size_t n = good.state.ids.size();
  REQUIRE(n > 2);
  std::string expected_note;

  SECTION("a particle id out of range") {
    good.state.ids[1] = static_cast<std::uint32_t>(n + 7);
    expected_note = "out of range";
  }
  SECTION("a duplicated particle id") {
    good.state.ids[1] = good.state.ids[0];
    expected_note = "twice";
  }
  SECTION("a non-finite velocity") {
    good.state.velocities[5] = std::numeric_limits<float>::quiet_NaN();
    expected_note = "not finite";
  }
  write_checkpoint(checkpoint_path(dir, 10), good);  // a checksum that matches the forged content
  CHECK_THROWS_AS(read_checkpoint(checkpoint_path(dir, 10)), CheckpointError);
  std::vector<std::string> notes;
  const RunSummary r = run_into(scene, dir, FrameSpan{10, 20}, true, &notes);
  CHECK(r.resumed_from == 5);
  INFO((notes.empty() ? std::string() : notes.front()));
  CHECK(any_contains(notes, expected_note));
}

TEST_CASE("checkpoints that are not files or lie about their size are CheckpointErrors, and skipped", "[farm][hardening]") {
  const Scene scene = chunked_scene(40);
  const fs::path dir = fresh_dir("hostile");
  run_into(scene, dir, FrameSpan{0, 10});
  const fs::path ten = checkpoint_path(dir, 10);

  SECTION("a header claiming 2^32-1 particles, checksum recomputed") {
    std::string bytes = read_file(ten);
    const std::uint32_t huge = 0xffffffffu;
    std::memcpy(bytes.data() + 12, &huge, 4);
    write_with_checksum(ten, bytes);
    CHECK_THROWS_AS(read_checkpoint(ten), CheckpointError);
  }
  SECTION("a symlink to /dev/zero") {
    fs::remove(ten);
    fs::create_symlink("/dev/zero", ten);
    CHECK_THROWS_AS(read_checkpoint(ten), CheckpointError);
  }
  SECTION("a folder named like a checkpoint") {
    fs::remove(ten);
    fs::create_directory(ten);
    CHECK_THROWS_AS(read_checkpoint(ten), CheckpointError);
  }
  std::vector<std::string> notes;
  // Frame 10 itself is not written again.
  const RunSummary r = run_into(scene, dir, FrameSpan{11, 12}, true, &notes);
  CHECK(r.resumed_from == 5);
  CHECK(any_contains(notes, "not resuming from it"));
}

TEST_CASE("a resume over the whole run passes over a newest checkpoint that became a folder or a link", "[farm]") {
  // The files-in-the-way check covers every frame a run writes; for checkpoints it must leave a
  // bad one to the resume, which warns and takes an older one, as farm.md promises.
  const Scene scene = chunked_scene(12);
  const fs::path whole = fresh_dir("whole_link"), dir = fresh_dir("ck_replaced");
  run_into(scene, whole);
  run_into(scene, dir, FrameSpan{0, 10});
  const fs::path ten = checkpoint_path(dir, 10);
  fs::remove(ten);
  bool folder = false;
  SECTION("a folder") {
    fs::create_directory(ten);
    folder = true;
  }
  SECTION("a link to /dev/zero") { fs::create_symlink("/dev/zero", ten); }
  SECTION("a dangling link") { fs::create_symlink(dir / "nowhere.pbfck", ten); }

  std::vector<std::string> notes;
  RunSummary r;
  REQUIRE_NOTHROW(r = run_into(scene, dir, std::nullopt, true, &notes));
  CHECK(r.resumed_from == 5);
  INFO((notes.empty() ? std::string() : notes.front()));
  CHECK(any_contains(notes, folder ? "chunked.0010.pbfck: not a regular file; not resuming from it"
                                   : "chunked.0010.pbfck: "));
  CHECK(any_contains(notes, "; not resuming from it"));
  CHECK(read_file(dir / "particles/chunked.0012.vtu") == read_file(whole / "particles/chunked.0012.vtu"));
  if (folder) {
    // The writer does not write into the operator's folder: it says so and the run goes on.
    CHECK(any_contains(notes, "is a folder, not a checkpoint: no checkpoint written at frame 10"));
    CHECK(fs::is_directory(ten));
  } else {
    CHECK(fs::is_regular_file(fs::symlink_status(ten)));
    CHECK_NOTHROW(read_checkpoint(ten));
  }
}

TEST_CASE("quiet (-q) drops progress, never warnings", "[farm][hardening]") {
  const fs::path dir = fresh_dir("quiet");
  std::ofstream(dir / "chunked.yaml") << chunked_scene_text(40);
  const std::string base = "run " + shell_arg(dir / "chunked.yaml") + " -o " + shell_arg(dir / "out") + " -q";
  REQUIRE(run_pbf(base + " --frames 0:10").status == 0);
  std::string bytes = read_file(dir / "out/checkpoints/chunked.0010.pbfck");
  bytes[bytes.size() / 2] ^= 0x40;
  std::ofstream(dir / "out/checkpoints/chunked.0010.pbfck", std::ios::binary) << bytes;
  const CommandResult r = run_pbf(base + " --frames 10:12 --resume");
  INFO(r.output);
  CHECK(r.status == 0);
  CHECK(r.output.find("corrupt") != std::string::npos);
  CHECK(r.output.find("frame 11") == std::string::npos);  // no progress lines
}

TEST_CASE("a checkpoint of another device is refused unless --allow-device-change, which warns", "[farm][hardening]") {
  const fs::path dir = fresh_dir("device");
  std::ofstream(dir / "chunked.yaml") << chunked_scene_text(40);
  const std::string base = "run " + shell_arg(dir / "chunked.yaml") + " -o " + shell_arg(dir / "out") + " -q";
  REQUIRE(run_pbf(base + " --frames 0:10").status == 0);
  // The checkpoint names its device and driver; make the driver another one.
  const fs::path ten = dir / "out/checkpoints/chunked.0010.pbfck";
  std::string bytes = read_file(ten);
  const std::size_t driver_at = bytes.find("driver ");
  REQUIRE(driver_at != std::string::npos);
  bytes[driver_at + 7] = bytes[driver_at + 7] == 'X' ? 'Y' : 'X';
  write_with_checksum(ten, bytes);
  const CommandResult refused = run_pbf(base + " --frames 10:15 --resume");
  INFO(refused.output);
  CHECK(refused.status == 2);
  CHECK(refused.output.find("--allow-device-change") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out/particles/chunked.0011.vtu"));
  const CommandResult allowed = run_pbf(base + " --frames 10:15 --resume --allow-device-change");
  INFO(allowed.output);
  CHECK(allowed.status == 0);
  CHECK(allowed.output.find("no longer bitwise reproducible") != std::string::npos);
  CHECK(fs::exists(dir / "out/particles/chunked.0015.vtu"));
}
