// Every file in an output folder is whole: temporaries carry names no other job picks and stale
// ones are removed; the PVD and stats.csv are valid after every frame at a constant cost per
// frame; a write that fails keeps the previous file; gaps in a frame sequence are reported.
#include <spawn.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <functional>
#include <regex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "farm_scenes.hpp"
#include "pbf/io.hpp"
#include "pbf/run.hpp"
#include "pbf/surface.hpp"
#include "support/failing_writes.hpp"
#include "support/files.hpp"
#include "support/run_into.hpp"
#include "support/run_pbf.hpp"
#include "support/spawn_pbf.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

TEST_CASE("temporary names carry a host tag, the pid and a random part", "[farm][hardening]") {
  const fs::path dir = fresh_dir("tempname");
  std::string temp_name;
  write_atomically(dir / "x.txt", [&](const fs::path& temp) {
    temp_name = temp.filename().string();
    std::ofstream(temp) << "x";
  });
  // .x.txt.tmp.<8 hex host tag>.<pid>.<8 hex random>: two containers whose jobs are both PID 1
  // on a shared file system pick different names.
  INFO(temp_name);
  CHECK(std::regex_match(temp_name, std::regex("\\.x\\.txt\\.tmp\\.[0-9a-f]{8}\\." + std::to_string(getpid()) +
                                               "\\.[0-9a-f]{8}")));
}

TEST_CASE("stale temporaries of killed jobs are removed, others' are kept", "[farm][hardening]") {
  const Scene scene = chunked_scene(40);
  const fs::path dir = fresh_dir("temps");
  run_into(scene, dir, FrameSpan{0, 5});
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
  run_into(scene, dir, FrameSpan{5, 6}, true);
  for (const auto& p : stale) {
    INFO(p);
    CHECK_FALSE(fs::exists(dir / p));
  }
  for (const auto& p : kept) {
    INFO(p);
    CHECK(fs::exists(dir / p));
  }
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

TEST_CASE("a run whose writes fail keeps the previous run's scene.yaml intact and says why", "[farm][atomic]") {
  const Scene scene = chunked_scene(20);
  const fs::path dir = fresh_dir("failing-writes");
  run_into(scene, dir, FrameSpan{0, 2});
  check_write_failing_midway_keeps_previous(dir / "scene.yaml", [&](const std::function<void()>& fail_from_now) {
    RunOptions options;
    options.output_dir = dir;
    options.frames = FrameSpan{2, 4};
    options.resume = true;
    // The resume note comes once the solver is built and before the run writes anything.
    options.on_note = [&](const std::string&) { fail_from_now(); };
    run_scene(scene, options);
  });
  CHECK(list_frames(dir / "particles", "chunked", "vtu") == std::vector<int>{0, 1, 2});
}

TEST_CASE("surface without --frames reports a missing frame, a folder or a dangling link in the sequence", "[farm][hardening]") {
  if (!surface_available()) return;  // built without OpenVDB: nothing to post-process
  Scene scene = chunked_scene(40);
  scene.output.frames = 8;
  const fs::path dir = fresh_dir("gaps");
  run_into(scene, dir);
  fs::remove(dir / "particles/chunked.0003.vtu");
  fs::remove(dir / "particles/chunked.0005.vtu");
  fs::create_directory(dir / "particles/chunked.0005.vtu");
  fs::remove(dir / "particles/chunked.0008.vtu");
  fs::create_symlink("nowhere.vtu", dir / "particles/chunked.0008.vtu");
  const CommandResult r = run_pbf("surface " + shell_arg(dir) + " -q");
  INFO(r.output);
  CHECK(r.status == 1);
  CHECK(r.output.find("frame 3 failed") != std::string::npos);
  CHECK(r.output.find("frame 5 failed") != std::string::npos);
  CHECK(r.output.find("frame 8 failed") != std::string::npos);
  CHECK(r.output.find("dangling") != std::string::npos);
  CHECK(fs::exists(dir / "surface/chunked.0007.vdb"));  // the others are still written
}
