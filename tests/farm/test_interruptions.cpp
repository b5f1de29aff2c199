// Runs stopped part-way: SIGTERM and SIGHUP checkpoint and exit 1, and the command pbf prints
// resumes; SIGKILL at any moment leaves only whole files; a stop while catching up to a range
// writes no frame; a stats row or run record cut short is ignored. Every resume equals the
// uninterrupted run.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "farm_scenes.hpp"
#include "pbf/checkpoint.hpp"
#include "pbf/io.hpp"
#include "pbf/run.hpp"
#include "pbf/scene.hpp"
#include "support/same_outputs.hpp"
#include "support/files.hpp"
#include "support/run_into.hpp"
#include "support/run_pbf.hpp"
#include "support/spawn_pbf.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

const char* kKillScene = R"(name: killed
output: { fps: 30, frames: 24, checkpoint_every: 4, checkpoint_keep: 10 }
solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
)";

// Every file under a final name reads back whole with its own reader.
void check_every_file_whole(const fs::path& out, const std::string& name) {
  for (int f : list_frames(out / "particles", name, "vtu"))
    CHECK_NOTHROW(read_vtu(out / "particles" / frame_file_name(name, f, "vtu")));
  for (int f : list_frames(out / "checkpoints", name, "pbfck"))
    CHECK_NOTHROW(read_checkpoint(out / "checkpoints" / frame_file_name(name, f, "pbfck")));
  if (fs::exists(out / "stats.csv")) CHECK_NOTHROW(StatsTable::load(out / "stats.csv"));
  if (fs::exists(out / "scene.yaml")) CHECK_NOTHROW(load_scene((out / "scene.yaml").string()));
  if (fs::exists(out / "particles" / (name + ".pvd"))) {
    const std::string pvd = read_file(out / "particles" / (name + ".pvd"));
    const std::string end = "</VTKFile>\n";
    CHECK(pvd.size() > end.size());
    CHECK(pvd.compare(pvd.size() - std::min(pvd.size(), end.size()), end.size(), end) == 0);
  }
}

// Same bytes in every output file of the two folders (stats.csv without its wall-clock column).
void require_same_outputs(const fs::path& a, const fs::path& b, const std::string& name, int last) {
  require_same_frames(a, b, name, 0, last);
  CHECK(read_file(a / "particles" / (name + ".pvd")) == read_file(b / "particles" / (name + ".pvd")));
  CHECK(read_file(a / "scene.yaml") == read_file(b / "scene.yaml"));
  CHECK(stats_without_seconds(a) == stats_without_seconds(b));
  const std::vector<int> checkpoints = list_frames(a / "checkpoints", name, "pbfck");
  CHECK(list_frames(b / "checkpoints", name, "pbfck") == checkpoints);
  for (int f : checkpoints) {
    const std::string file = "checkpoints/" + frame_file_name(name, f, "pbfck");
    INFO(file);
    CHECK(read_file(a / file) == read_file(b / file));
  }
}

}  // namespace

TEST_CASE("SIGTERM checkpoints and exits 1, and the resumed run equals the uninterrupted one", "[farm][signal]") {
  const fs::path dir = fresh_dir("sigterm"), whole = fresh_dir("sigterm-whole");
  std::ofstream(dir / "scene.in.yaml") << R"(name: long
output: { fps: 30, frames: 30 }
solver: { particle_spacing: 0.035 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
)";
  const std::string scene = (dir / "scene.in.yaml").string();
  const pid_t pid = spawn_pbf({"run", scene, "-o", (dir / "out").string()}, dir / "log.txt");
  wait_for_file(dir / "out/particles/long.0004.vtu", 60);
  kill(pid, SIGTERM);
  const int status = wait_status(pid);
  const std::string log = read_file(dir / "log.txt");
  INFO(log);
  REQUIRE(status == 1);
  const std::vector<int> checkpoints = list_frames(dir / "out/checkpoints", "long", "pbfck");
  REQUIRE(checkpoints.size() == 1);
  const int stopped = checkpoints.back();
  CHECK(list_frames(dir / "out/particles", "long", "vtu").back() == stopped);

  // The command pbf printed is the one that resumes: run it as a user would paste it.
  const std::string marker = "resume with: pbf ";
  const auto at = log.find(marker);
  REQUIRE(at != std::string::npos);
  const std::string printed = log.substr(at + marker.size(), log.find('\n', at) - at - marker.size());
  CHECK_THAT(printed, Catch::Contains("--resume") && Catch::Contains("--frames " + std::to_string(stopped) + ":30"));
  const CommandResult resumed = run_pbf(printed);
  INFO(printed << "\n" << resumed.output);
  REQUIRE(resumed.status == 0);
  CHECK(resumed.output.find("resuming from the checkpoint at frame " + std::to_string(stopped)) != std::string::npos);
  REQUIRE(run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(whole) + " -q").status == 0);
  require_same_frames(whole, dir / "out", "long", 0, 30);
  CHECK(stats_without_seconds(whole) == stats_without_seconds(dir / "out"));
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

TEST_CASE("SIGKILL at any moment leaves only whole files, and the resumed run equals the uninterrupted one",
          "[farm][signal]") {
  const fs::path dir = fresh_dir("sigkill");
  std::ofstream(dir / "scene.in.yaml") << kKillScene;
  const std::string scene = (dir / "scene.in.yaml").string();
  REQUIRE(run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(dir / "whole") + " -q").status == 0);

  // Killed as soon as pbf has got this far: a file appearing under its final name.
  for (const char* progress : {"particles/killed.0001.vtu", "checkpoints/killed.0008.pbfck", "particles/killed.0017.vtu"}) {
    const fs::path out = dir / ("out-" + fs::path(progress).stem().string());
    INFO("killed after " << progress << " appeared");
    const pid_t pid = spawn_pbf({"run", scene, "-o", out.string()}, dir / "log.txt");
    wait_for_file(out / progress, 60);
    kill(pid, SIGKILL);
    REQUIRE(fs::exists(out / progress));
    REQUIRE(wait_status(pid) == 128 + SIGKILL);  // killed mid-run, not finished before the signal
    CHECK(list_frames(out / "particles", "killed", "vtu").size() < 25);
    check_every_file_whole(out, "killed");
    // --resume continues from the newest checkpoint at or before the last frame stats.csv has.
    const std::vector<FrameStats> rows = StatsTable::load(out / "stats.csv").rows();
    int resume_at = -1;
    for (int f : list_frames(out / "checkpoints", "killed", "pbfck"))
      if (!rows.empty() && f <= rows.back().frame) resume_at = f;
    if (std::string(progress).find("checkpoints/") == 0) CHECK(resume_at >= 4);  // 8 once its row is written

    const CommandResult resumed = run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(out) + " --resume");
    INFO(resumed.output);
    REQUIRE(resumed.status == 0);
    if (resume_at >= 0)
      CHECK(resumed.output.find("resuming from the checkpoint at frame " + std::to_string(resume_at)) != std::string::npos);
    require_same_outputs(dir / "whole", out, "killed", 24);
  }
}

TEST_CASE("a stop request while catching up to the range checkpoints there and writes no frame", "[farm][hardening]") {
  const Scene scene = chunked_scene(40);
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

TEST_CASE("a row or record cut short by a kill is ignored and the folder resumes", "[farm][hardening]") {
  const Scene scene = chunked_scene(40);
  const fs::path dir = fresh_dir("torn");
  run_into(scene, dir, FrameSpan{0, 5});
  std::ofstream(dir / "stats.csv", std::ios::app) << "6,0.2,12";        // an append stopped mid-row
  std::ofstream(dir / ".pbf/run.txt", std::ios::app) << "file 0123";    // and mid-record
  CHECK(StatsTable::load(dir / "stats.csv").rows().size() == 6);
  const RunSummary r = run_into(scene, dir, FrameSpan{5, 8}, true);
  CHECK(r.resumed_from == 5);
  const StatsTable stats = StatsTable::load(dir / "stats.csv");
  REQUIRE(stats.rows().size() == 9);
  CHECK(stats.rows().back().frame == 8);
  CHECK(read_file(dir / "stats.csv").find("6,0.2,12\n") == std::string::npos);
}
