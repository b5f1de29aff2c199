// Farm hardening (issue 9, output side): checkpoints validated beyond their checksum, the folder
// lock, files pbf did not write left alone, no sequence mixing two versions of a scene, finished
// chains recognised, stop requests while catching up, gaps in post-processed sequences, stale
// temporaries, warnings under -q, the device a checkpoint was made on, constant per-frame cost.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <atomic>
#include <chrono>
#include <cstring>
#include <regex>
#include <set>
#include <thread>

#include "pbf/checkpoint.hpp"
#include "pbf/io.hpp"
#include "pbf/run.hpp"
#include "pbf/surface.hpp"
#include "support/spawn_pbf.hpp"
#include "support/files.hpp"
#include "support/run_pbf.hpp"
#include "support/temp_dir.hpp"

extern char** environ;

using namespace pbf;
using namespace pbf::test;

namespace {

const char* kScene = R"(name: chunked
output: { fps: 30, frames: 40, checkpoint_every: 5, checkpoint_keep: 10 }
solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
)";

Scene chunked_scene() { return load_scene_from_string(kScene, "chunked.yaml"); }

struct Run {
  RunSummary summary;
  std::vector<std::string> notes;
};

Run run(const Scene& scene, const fs::path& dir, std::optional<FrameSpan> frames = {}, bool resume = false) {
  Run r;
  RunOptions options;
  options.output_dir = dir;
  options.frames = frames;
  options.resume = resume;
  options.on_note = [&r](const std::string& m) { r.notes.push_back(m); };
  r.summary = run_scene(scene, options);
  return r;
}

bool any_contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const std::string& l : lines)
    if (l.find(text) != std::string::npos) return true;
  return false;
}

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


const char* kLongScene = R"(name: long
output: { fps: 30, frames: 60 }
solver: { particle_spacing: 0.025 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
)";

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

}  // namespace

TEST_CASE("a checkpoint valid by its checksum but not by its content is refused, an older one used", "[farm][hardening]") {
  const Scene scene = chunked_scene();
  const fs::path dir = fresh_dir("forged");
  run(scene, dir, FrameSpan{0, 10});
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
  const Run r = run(scene, dir, FrameSpan{10, 20}, true);
  CHECK(r.summary.resumed_from == 5);
  INFO((r.notes.empty() ? std::string() : r.notes.front()));
  CHECK(any_contains(r.notes, expected_note));
}

TEST_CASE("checkpoints that are not files or lie about their size are CheckpointErrors, and skipped", "[farm][hardening]") {
  const Scene scene = chunked_scene();
  const fs::path dir = fresh_dir("hostile");
  run(scene, dir, FrameSpan{0, 10});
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
  const Run r = run(scene, dir, FrameSpan{11, 12}, true);  // frame 10 itself is not written again
  CHECK(r.summary.resumed_from == 5);
  CHECK(any_contains(r.notes, "not resuming from it"));
}

TEST_CASE("a second run into a busy folder exits 2 naming the holder, and a killed run releases it", "[farm][hardening][signal]") {
  const fs::path dir = fresh_dir("lock");
  std::ofstream(dir / "long.yaml") << kLongScene;
  const std::string scene = (dir / "long.yaml").string();
  const pid_t pid = spawn_pbf({"run", scene, "-o", (dir / "out").string()}, dir / "log.txt");
  wait_for_file(dir / "out/particles/long.0002.vtu", 60);
  const CommandResult second = run_pbf("run " + q(scene) + " -o " + q(dir / "out") + " --frames 0:3");
  kill(pid, SIGKILL);
  wait_status(pid);
  INFO(second.output);
  CHECK(second.status == 2);
  CHECK(second.output.find("another pbf run") != std::string::npos);
  CHECK(second.output.find("pid " + std::to_string(pid)) != std::string::npos);
  // SIGKILL released the lock: the folder resumes.
  const CommandResult resumed = run_pbf("run " + q(scene) + " -o " + q(dir / "out") + " --frames 0:3 --resume -q");
  INFO(resumed.output);
  CHECK(resumed.status == 0);
}

TEST_CASE("temporary names carry a host tag, the pid and a random part", "[farm][hardening]") {
  const fs::path dir = fresh_dir("tempname");
  std::string temp_name;
  write_atomically(dir / "x.txt", [&](const fs::path& temp) {
    temp_name = temp.filename().string();
    std::ofstream(temp) << "x";
  });
  // .x.txt.tmp.<8 hex host tag>.<pid>.<8 hex random>: two containers whose jobs are both PID 1
  // on a shared file system no longer pick the same name.
  INFO(temp_name);
  CHECK(std::regex_match(temp_name, std::regex("\\.x\\.txt\\.tmp\\.[0-9a-f]{8}\\." + std::to_string(getpid()) +
                                               "\\.[0-9a-f]{8}")));
}

TEST_CASE("pbf never overwrites the scene it runs, nor deletes or overwrites files it did not write", "[farm][hardening]") {
  const fs::path dir = fresh_dir("own");
  SECTION("pbf run scene.yaml -o . in the scene's folder") {
    const std::string text = std::string("# my notes\n") + kScene;
    std::ofstream(dir / "scene.yaml") << text;
    const CommandResult r = run_pbf("run " + q(dir / "scene.yaml") + " -o " + q(dir));
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find("is the scene being run") != std::string::npos);
    CHECK(read_file(dir / "scene.yaml") == text);
    CHECK_FALSE(fs::exists(dir / "particles"));
  }
  SECTION("a user's files named like frames survive a fresh shorter run") {
    Scene scene = chunked_scene();
    scene.output.frames = 12;
    run(scene, dir);
    const std::map<std::string, std::string> users = {{"particles/chunked.0030.vtu", "my text\n"},
                                                      {"preview/chunked.0029.png", "not a png\n"},
                                                      {"surface/chunked.0050.vdb", "not a vdb\n"}};
    for (const auto& [path, text] : users) {
      fs::create_directories((dir / path).parent_path());
      std::ofstream(dir / path) << text;
    }
    scene.output.frames = 8;
    run(scene, dir);
    for (const auto& [path, text] : users) {
      INFO(path);
      CHECK(read_file(dir / path) == text);
    }
    CHECK_FALSE(fs::exists(dir / "particles/chunked.0009.vtu"));  // pbf's own stale frames do go
    CHECK(read_file(dir / "particles/chunked.pvd").find("chunked.0030.vtu") == std::string::npos);
  }
  SECTION("a user's file where a frame would go is refused, with exit 2") {
    fs::create_directories(dir / "out/particles");
    std::ofstream(dir / "out/particles/chunked.0003.vtu") << "my text\n";
    std::ofstream(dir / "chunked.yaml") << kScene;
    const CommandResult r = run_pbf("run " + q(dir / "chunked.yaml") + " -o " + q(dir / "out") + " -q");
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find("chunked.0003.vtu: is in the way") != std::string::npos);
    CHECK(read_file(dir / "out/particles/chunked.0003.vtu") == "my text\n");
    CHECK_FALSE(fs::exists(dir / "out/particles/chunked.0000.vtu"));
  }
}

TEST_CASE("a folder never mixes frames of two versions of a scene", "[farm][hardening]") {
  const fs::path dir = fresh_dir("mix");
  const Scene old_scene = chunked_scene();
  Scene new_scene = old_scene;
  new_scene.solver.viscosity = 0.2;

  SECTION("--frames --resume with changed physics is refused, naming the key") {
    run(old_scene, dir, FrameSpan{0, 20});
    std::ofstream(dir / "changed.yaml") << to_yaml(new_scene);
    const std::string vtu10 = read_file(dir / "particles/chunked.0010.vtu");
    const CommandResult r = run_pbf("run " + q(dir / "changed.yaml") + " -o " + q(dir) + " --frames 20:40 --resume -q");
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find("solver.viscosity") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "particles/chunked.0021.vtu"));
    CHECK(read_file(dir / "particles/chunked.0010.vtu") == vtu10);
  }
  SECTION("a fresh run of a changed scene starts clean, so a stopped one leaves only its own frames") {
    run(old_scene, dir);
    std::atomic<bool> stop{false};
    RunOptions options;
    options.output_dir = dir;
    options.stop = &stop;
    std::vector<std::string> warnings;  // on_warning falls back to on_note
    options.on_note = [&](const std::string& m) { warnings.push_back(m); };
    options.on_frame = [&](const FrameReport& r) {
      if (r.frame == 8) stop = true;
    };
    CHECK_THROWS_AS(run_scene(new_scene, options), Interrupted);
    CHECK(any_contains(warnings, "starting clean"));
    const std::vector<int> frames = list_frames(dir / "particles", "chunked", "vtu");
    REQUIRE_FALSE(frames.empty());
    CHECK(frames.back() == 9);
    const std::string pvd = read_file(dir / "particles/chunked.pvd");
    CHECK(pvd.find("chunked.0009.vtu") != std::string::npos);
    CHECK(pvd.find("chunked.0010.vtu") == std::string::npos);
    CHECK(StatsTable::load(dir / "stats.csv").rows().back().frame == 9);
  }
}

TEST_CASE("resubmitting a finished chain of chunks does nothing, however few checkpoints are kept", "[farm][hardening]") {
  Scene scene = chunked_scene();
  scene.output.checkpoint_keep = 1;
  const fs::path dir = fresh_dir("chain");
  for (int a = 0; a < 40; a += 5) run(scene, dir, FrameSpan{a, a + 5}, true);
  const std::string last = read_file(dir / "particles/chunked.0040.vtu");
  for (int a = 0; a < 40; a += 5) {
    INFO("chunk " << a << ":" << a + 5);
    const Run r = run(scene, dir, FrameSpan{a, a + 5}, true);
    CHECK(r.summary.already_done);
    CHECK(r.summary.steps == 0u);
  }
  CHECK(run(scene, dir, {}, true).summary.already_done);  // --resume without a range too
  fs::remove(dir / "checkpoints/chunked.0040.pbfck");      // even without the last checkpoint
  CHECK(run(scene, dir, {}, true).summary.already_done);
  CHECK(run(scene, dir, FrameSpan{35, 40}, true).summary.already_done);
  CHECK(read_file(dir / "particles/chunked.0040.vtu") == last);
}

TEST_CASE("a stop request while catching up to the range checkpoints there and writes no frame", "[farm][hardening]") {
  const Scene scene = chunked_scene();
  const fs::path dir = fresh_dir("catchup");
  std::atomic<bool> stop{true};
  RunOptions options;
  options.output_dir = dir;
  options.frames = FrameSpan{30, 40};
  options.stop = &stop;
  try {
    run_scene(scene, options);
    FAIL("expected Interrupted");
  } catch (const Interrupted& e) {
    CHECK(e.checkpoint_frame() == 30);  // resume with --frames 30:40
  }
  CHECK(list_frames(dir / "particles", "chunked", "vtu").empty());
  CHECK(list_frames(dir / "checkpoints", "chunked", "pbfck") == std::vector<int>{0});
}

TEST_CASE("SIGHUP checkpoints and exits 1 like SIGTERM", "[farm][hardening][signal]") {
  const fs::path dir = fresh_dir("sighup");
  std::ofstream(dir / "long.yaml") << kLongScene;
  const pid_t pid = spawn_pbf({"run", (dir / "long.yaml").string(), "-o", (dir / "out").string()}, dir / "log.txt");
  wait_for_file(dir / "out/particles/long.0003.vtu", 60);
  kill(pid, SIGHUP);
  const int status = wait_status(pid);
  INFO(read_file(dir / "log.txt"));
  CHECK(status == 1);
  CHECK(list_frames(dir / "out/checkpoints", "long", "pbfck").size() == 1);
}

TEST_CASE("surface without --frames reports a missing frame, a folder or a dangling link in the sequence", "[farm][hardening]") {
  if (!surface_available()) return;  // built without OpenVDB: nothing to post-process
  Scene scene = chunked_scene();
  scene.output.frames = 8;
  const fs::path dir = fresh_dir("gaps");
  run(scene, dir);
  fs::remove(dir / "particles/chunked.0003.vtu");
  fs::remove(dir / "particles/chunked.0005.vtu");
  fs::create_directory(dir / "particles/chunked.0005.vtu");
  fs::remove(dir / "particles/chunked.0008.vtu");
  fs::create_symlink("nowhere.vtu", dir / "particles/chunked.0008.vtu");
  const CommandResult r = run_pbf("surface " + q(dir) + " -q");
  INFO(r.output);
  CHECK(r.status == 1);
  CHECK(r.output.find("frame 3 failed") != std::string::npos);
  CHECK(r.output.find("frame 5 failed") != std::string::npos);
  CHECK(r.output.find("frame 8 failed") != std::string::npos);
  CHECK(r.output.find("dangling") != std::string::npos);
  CHECK(fs::exists(dir / "surface/chunked.0007.vdb"));  // the others are still written
}

TEST_CASE("stale temporaries of killed jobs are removed, others' are kept", "[farm][hardening]") {
  const Scene scene = chunked_scene();
  const fs::path dir = fresh_dir("temps");
  run(scene, dir, FrameSpan{0, 5});
  // This host's tag, as pbf's own temporary names carry it.
  std::string tag;
  write_atomically(dir / "probe.txt", [&](const fs::path& temp) {
    const std::string name = temp.filename().string();
    tag = name.substr(name.find(".tmp.") + 5, 8);
    std::ofstream(temp) << "x";
  });
  pid_t gone = -1;  // a process that has exited
  char* argv[] = {const_cast<char*>("/bin/true"), nullptr};
  REQUIRE(posix_spawn(&gone, "/bin/true", nullptr, nullptr, argv, environ) == 0);
  wait_status(gone);
  const std::vector<std::string> stale = {
      "particles/.chunked.0003.vtu.tmp.12345",                                     // old naming
      "checkpoints/.chunked.0004.pbfck.tmp.0badcafe.1.00000000",                   // only lock holders write here
      "surface/.chunked.0002.vdb.tmp." + tag + "." + std::to_string(gone) + ".0123abcd"};  // this host, process gone
  const std::vector<std::string> kept = {
      "surface/.chunked.0002.vdb.tmp.0badcafe.1.00000000",  // another host's job may still be writing
      ".notes.tmp.1"};                                       // not a file pbf writes
  for (const auto& p : stale) {
    fs::create_directories((dir / p).parent_path());
    std::ofstream(dir / p) << "partial";
  }
  for (const auto& p : kept) std::ofstream(dir / p) << "keep";
  run(scene, dir, FrameSpan{5, 6}, true);
  for (const auto& p : stale) {
    INFO(p);
    CHECK_FALSE(fs::exists(dir / p));
  }
  for (const auto& p : kept) {
    INFO(p);
    CHECK(fs::exists(dir / p));
  }
}

TEST_CASE("quiet (-q) drops progress, never warnings", "[farm][hardening]") {
  const fs::path dir = fresh_dir("quiet");
  std::ofstream(dir / "chunked.yaml") << kScene;
  const std::string base = "run " + q(dir / "chunked.yaml") + " -o " + q(dir / "out") + " -q";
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
  std::ofstream(dir / "chunked.yaml") << kScene;
  const std::string base = "run " + q(dir / "chunked.yaml") + " -o " + q(dir / "out") + " -q";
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

TEST_CASE("the PVD and stats.csv cost the same per frame at any frame count, and are valid after every frame", "[farm][hardening]") {
  Scene scene = load_scene_from_string(R"(name: many
output: { fps: 30, frames: 300 }
solver: { particle_spacing: 0.1, substeps: 1 }
domain: { min: [0, 0, 0], max: [0.8, 0.6, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.3, 0.3, 0.3] }
)",
                                       "many.yaml");
  const fs::path dir = fresh_dir("overhead");
  std::set<std::pair<ino_t, long long>> pvd_versions;  // a rewrite is a new file: inode and change time
  std::size_t stats_short = 0, pvd_broken = 0;
  RunOptions options;
  options.output_dir = dir;
  options.on_frame = [&](const FrameReport& r) {
    struct stat s {};
    if (::stat((dir / "particles/many.pvd").c_str(), &s) == 0) pvd_versions.insert({s.st_ino, s.st_ctim.tv_sec * 1000000000ll + s.st_ctim.tv_nsec});
    const std::string pvd = read_file(dir / "particles/many.pvd");
    const std::string tail = "</VTKFile>\n";
    if (pvd.size() < tail.size() || pvd.compare(pvd.size() - tail.size(), tail.size(), tail) != 0) ++pvd_broken;
    // stats.csv holds every frame so far, after every frame (appended, not waiting for a rewrite).
    if (StatsTable::load(dir / "stats.csv").rows().size() != static_cast<std::size_t>(r.frame + 1)) ++stats_short;
  };
  run_scene(scene, options);
  CHECK(pvd_broken == 0);
  CHECK(stats_short == 0);
  // Rewritten whole every frame, the PVD would be 301 files (inodes); geometric rewrites need far fewer.
  CHECK(pvd_versions.size() < 120);
  const std::string pvd = read_file(dir / "particles/many.pvd");
  CHECK(pvd.find("many.0300.vtu") != std::string::npos);  // complete at the end
  CHECK(StatsTable::load(dir / "stats.csv").rows().size() == 301);
}

TEST_CASE("a row or record cut short by a kill is ignored and the folder resumes", "[farm][hardening]") {
  const Scene scene = chunked_scene();
  const fs::path dir = fresh_dir("torn");
  run(scene, dir, FrameSpan{0, 5});
  std::ofstream(dir / "stats.csv", std::ios::app) << "6,0.2,12";        // an append stopped mid-row
  std::ofstream(dir / ".pbf/run.txt", std::ios::app) << "file 0123";    // and mid-record
  CHECK(StatsTable::load(dir / "stats.csv").rows().size() == 6);
  const Run r = run(scene, dir, FrameSpan{5, 8}, true);
  CHECK(r.summary.resumed_from == 5);
  const StatsTable stats = StatsTable::load(dir / "stats.csv");
  REQUIRE(stats.rows().size() == 9);
  CHECK(stats.rows().back().frame == 8);
  CHECK(read_file(dir / "stats.csv").find("6,0.2,12\n") == std::string::npos);
}
