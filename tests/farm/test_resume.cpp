// Farm behaviour: ranges, checkpoints and resume give output bitwise identical to one long run;
// SIGTERM checkpoints and exits 1; SIGKILL never leaves a truncated file under a final name;
// corrupt and foreign checkpoints are refused.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "support/failing_writes.hpp"
#include "pbf/checkpoint.hpp"
#include "pbf/io.hpp"
#include "pbf/preview.hpp"
#include "pbf/run.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"
#include "pbf/surface.hpp"
#include "support/spawn_pbf.hpp"
#include "support/files.hpp"
#include "support/run_pbf.hpp"
#include "support/temp_dir.hpp"

extern char** environ;

using namespace pbf;
using namespace pbf::test;
using pbf::test::check_write_failing_midway_keeps_previous;

namespace {

const char* kScene = R"(name: chunked
output: { fps: 30, frames: 20, checkpoint_every: 5, checkpoint_keep: 10 }
solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
)";

Scene chunked_scene() { return load_scene_from_string(kScene, "chunked.yaml"); }

RunSummary run(const Scene& scene, const fs::path& dir, std::optional<FrameSpan> frames = {}, bool resume = false,
               std::vector<std::string>* notes = nullptr) {
  RunOptions options;
  options.output_dir = dir;
  options.frames = frames;
  options.resume = resume;
  options.on_note = [notes](const std::string& m) {
    if (notes) notes->push_back(m);
  };
  return run_scene(scene, options);
}

void require_same_frames(const fs::path& a, const fs::path& b, const std::string& name, int first, int last) {
  for (int f = first; f <= last; ++f) {
    const std::string file = "particles/" + frame_file_name(name, f, "vtu");
    INFO(file);
    REQUIRE(fs::exists(a / file));
    REQUIRE(fs::exists(b / file));
    REQUIRE(read_file(a / file) == read_file(b / file));
  }
}

// stats.csv rows without the wall-clock column, which no two runs share.
std::vector<std::string> stats_without_seconds(const fs::path& dir) {
  std::vector<std::string> rows;
  for (const FrameStats& r : StatsTable::load(dir / "stats.csv").rows())
    rows.push_back(std::to_string(r.frame) + " " + std::to_string(r.particles) + " " + std::to_string(r.density_error) +
                   " " + std::to_string(r.max_speed) + " " + std::to_string(r.kinetic_energy));
  return rows;
}


}  // namespace

TEST_CASE("a run split into chunks equals the uninterrupted run", "[farm]") {
  const Scene scene = chunked_scene();
  const fs::path whole = fresh_dir("whole"), chunks = fresh_dir("chunks");
  run(scene, whole);
  run(scene, chunks, FrameSpan{0, 10});
  std::vector<std::string> notes;
  const RunSummary second = run(scene, chunks, FrameSpan{10, 20}, true, &notes);
  CHECK(second.resumed_from == 10);
  std::uint64_t steps_after_10 = 0;  // what the whole run took for frames 11..20
  for (const FrameStats& r : StatsTable::load(whole / "stats.csv").rows())
    if (r.frame > 10) steps_after_10 += static_cast<std::uint64_t>(r.substeps);
  CHECK(steps_after_10 > 0);
  CHECK(second.steps == steps_after_10);  // nothing simulated twice
  require_same_frames(whole, chunks, "chunked", 0, 20);
  CHECK(stats_without_seconds(whole) == stats_without_seconds(chunks));  // no duplicated or missing rows
  CHECK(read_file(whole / "particles/chunked.pvd") == read_file(chunks / "particles/chunked.pvd"));
  CHECK(read_file(whole / "checkpoints/chunked.0020.pbfck") == read_file(chunks / "checkpoints/chunked.0020.pbfck"));

  SECTION("re-running a finished range is safe and says so") {
    notes.clear();
    const RunSummary again = run(scene, chunks, FrameSpan{10, 20}, true, &notes);
    CHECK(again.already_done);
    REQUIRE_FALSE(notes.empty());
    CHECK(notes.back().find("already") != std::string::npos);
    require_same_frames(whole, chunks, "chunked", 0, 20);
  }
  SECTION("a range starting between checkpoints resumes from the one before it") {
    const fs::path mid = fresh_dir("mid");
    run(scene, mid, FrameSpan{0, 6});  // checkpoints at 5 and 6
    fs::remove(mid / "checkpoints/chunked.0006.pbfck");
    const RunSummary r = run(scene, mid, FrameSpan{8, 12}, true);
    CHECK(r.resumed_from == 5);
    require_same_frames(whole, mid, "chunked", 8, 12);
    CHECK_FALSE(fs::exists(mid / "particles/chunked.0007.vtu"));  // simulated, not written
  }
}

TEST_CASE("a mass-scaled fixed-count run split into chunks equals the uninterrupted run", "[farm]") {
  // 4 iterations at dt = 1/30 s in this 0.8 m domain at spacing 0.05: load 0.87, fully scaled.
  std::string text = kScene;
  const std::string solver = "solver: { particle_spacing: 0.05 }";
  text.replace(text.find(solver), solver.size(), "solver: { particle_spacing: 0.05, iterations: 4, substeps: 1 }");
  const Scene scene = load_scene_from_string(text, "chunked.yaml");
  REQUIRE(stack_mass_scale(scene, 1.0 / 30) > 0);
  const fs::path whole = fresh_dir("scaled_whole"), chunks = fresh_dir("scaled_chunks");
  run(scene, whole);
  run(scene, chunks, FrameSpan{0, 10});
  CHECK(run(scene, chunks, FrameSpan{10, 20}, true).resumed_from == 10);
  require_same_frames(whole, chunks, "chunked", 0, 20);
  CHECK(stats_without_seconds(whole) == stats_without_seconds(chunks));
}

TEST_CASE("a corrupt or foreign checkpoint is refused and an older valid one used", "[farm]") {
  const Scene scene = chunked_scene();
  const fs::path whole = fresh_dir("whole2"), dir = fresh_dir("corrupt");
  run(scene, whole);
  run(scene, dir, FrameSpan{0, 10});
  const std::string good_vtu = read_file(dir / "particles/chunked.0010.vtu");

  SECTION("corrupt: one flipped byte") {
    std::string bytes = read_file(dir / "checkpoints/chunked.0010.pbfck");
    bytes[bytes.size() / 2] ^= 0x40;
    std::ofstream(dir / "checkpoints/chunked.0010.pbfck", std::ios::binary) << bytes;
    CHECK_THROWS_WITH(read_checkpoint(dir / "checkpoints/chunked.0010.pbfck"),
                      Catch::Contains("chunked.0010.pbfck") && Catch::Contains("corrupt"));
    CHECK_NOTHROW(read_checkpoint(dir / "checkpoints/chunked.0005.pbfck"));
    std::vector<std::string> notes;
    const RunSummary r = run(scene, dir, FrameSpan{10, 20}, true, &notes);
    CHECK(r.resumed_from == 5);
    REQUIRE_FALSE(notes.empty());
    CHECK(notes.front().find("corrupt") != std::string::npos);
  }
  SECTION("foreign: a checkpoint of another scene under the same name") {
    Scene other = scene;
    other.solver.viscosity = 0.2;
    const fs::path elsewhere = fresh_dir("other");
    run(other, elsewhere, FrameSpan{0, 10});
    for (int f : {5, 10})
      fs::copy_file(elsewhere / "checkpoints" / frame_file_name("chunked", f, "pbfck"),
                    dir / "checkpoints" / frame_file_name("chunked", f, "pbfck"), fs::copy_options::overwrite_existing);
    std::vector<std::string> notes;
    const RunSummary r = run(scene, dir, FrameSpan{10, 20}, true, &notes);
    CHECK(r.resumed_from == -1);  // no valid checkpoint left: simulated from frame 0
    REQUIRE(notes.size() >= 2);
    CHECK(notes[0].find("different scene") != std::string::npos);
  }
  require_same_frames(whole, dir, "chunked", 10, 20);
  CHECK(read_file(dir / "particles/chunked.0010.vtu") == good_vtu);  // no output damaged
}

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
  REQUIRE(run_pbf("run '" + scene + "' -o '" + whole.string() + "' -q").status == 0);
  require_same_frames(whole, dir / "out", "long", 0, 30);
  CHECK(stats_without_seconds(whole) == stats_without_seconds(dir / "out"));
}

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

TEST_CASE("SIGKILL at any moment leaves only whole files, and the resumed run equals the uninterrupted one",
          "[farm][signal]") {
  const fs::path dir = fresh_dir("sigkill");
  std::ofstream(dir / "scene.in.yaml") << kKillScene;
  const std::string scene = (dir / "scene.in.yaml").string();
  REQUIRE(run_pbf("run '" + scene + "' -o '" + (dir / "whole").string() + "' -q").status == 0);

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

    const CommandResult resumed = run_pbf("run '" + scene + "' -o '" + out.string() + "' --resume");
    INFO(resumed.output);
    REQUIRE(resumed.status == 0);
    if (resume_at >= 0)
      CHECK(resumed.output.find("resuming from the checkpoint at frame " + std::to_string(resume_at)) != std::string::npos);
    require_same_outputs(dir / "whole", out, "killed", 24);
  }
}

TEST_CASE("a fresh shorter run removes the frames a longer earlier run left", "[farm]") {
  Scene scene = chunked_scene();
  const fs::path dir = fresh_dir("stale");
  run(scene, dir);
  scene.output.frames = 8;
  std::vector<std::string> notes;
  run(scene, dir, {}, false, &notes);
  CHECK(list_frames(dir / "particles", "chunked", "vtu").back() == 8);
  CHECK(list_frames(dir / "checkpoints", "chunked", "pbfck").back() == 8);
  CHECK(read_file(dir / "particles/chunked.pvd").find("chunked.0009.vtu") == std::string::npos);
  CHECK(StatsTable::load(dir / "stats.csv").rows().size() == 9);
  REQUIRE_FALSE(notes.empty());
  CHECK(notes.back().find("removed") != std::string::npos);
}

TEST_CASE("an edit of output settings only between chunks still resumes from the checkpoint", "[farm]") {
  const Scene scene = chunked_scene();
  const fs::path whole = fresh_dir("output-edit-whole"), dir = fresh_dir("output-edit");
  run(scene, whole);
  run(scene, dir, FrameSpan{0, 10});
  // docs/farm.md: changing output.frames or enabling surfaces between chunks is fine.
  Scene edited = scene;
  edited.output.frames = 40;
  edited.output.checkpoint_every = 2;
  edited.output.checkpoint_keep = 4;
  edited.output.surface.enabled = surface_available();
  edited.output.preview.enabled = preview_available();
  edited.output.preview.width = 64;
  edited.output.preview.height = 36;
  std::vector<std::string> notes;
  const RunSummary r = run(edited, dir, FrameSpan{10, 20}, true, &notes);
  INFO((notes.empty() ? std::string("no notes") : notes.front()));
  CHECK(r.resumed_from == 10);
  std::uint64_t steps_after_10 = 0;  // what the whole run took for frames 11..20
  for (const FrameStats& row : StatsTable::load(whole / "stats.csv").rows())
    if (row.frame > 10 && row.frame <= 20) steps_after_10 += static_cast<std::uint64_t>(row.substeps);
  CHECK(r.steps == steps_after_10);
  require_same_frames(whole, dir, "chunked", 0, 20);
  if (surface_available()) CHECK(list_frames(dir / "surface", "chunked", "vdb").size() == 11);
}

TEST_CASE("only the newest checkpoint_keep checkpoints are kept", "[farm]") {
  Scene scene = chunked_scene();
  scene.output.frames = 10;
  scene.output.checkpoint_every = 2;
  const fs::path dir = fresh_dir("prune");
  SECTION("checkpoint_keep: 2") {
    scene.output.checkpoint_keep = 2;
    run(scene, dir);
    CHECK(list_frames(dir / "checkpoints", "chunked", "pbfck") == std::vector<int>{8, 10});
  }
  SECTION("the default, 3") {
    scene.output.checkpoint_keep = OutputSettings{}.checkpoint_keep;
    REQUIRE(scene.output.checkpoint_keep == 3);
    run(scene, dir);
    CHECK(list_frames(dir / "checkpoints", "chunked", "pbfck") == std::vector<int>{6, 8, 10});
  }
}

TEST_CASE("resume equals the uninterrupted run with an animated wall, colliders and vorticity", "[farm]") {
  const Scene scene = load_scene_from_string(R"(name: features
output: { fps: 30, frames: 12, checkpoint_every: 3, checkpoint_keep: 10 }
solver: { particle_spacing: 0.05, vorticity: 0.05 }
domain:
  min: [0, 0, 0]
  max: [1.2, 0.6, 0.5]
  animation: { type: sine, wall: max_x, amplitude: 0.3, period: 0.8 }
fluid:
  - box: { min: [0, 0, 0], max: [0.4, 0.5, 0.5] }
  - sphere: { center: [0.95, 0.45, 0.25], radius: 0.1 }
    velocity: [0, -1, 0]
colliders:
  - box: { min: [0.5, 0, 0.15], max: [0.65, 0.15, 0.35] }
  - sphere: { center: [0.8, 0.1, 0.25], radius: 0.08 }
)",
                                             "features.yaml");
  const fs::path whole = fresh_dir("features-whole"), chunks = fresh_dir("features-chunks");
  run(scene, whole);
  run(scene, chunks, FrameSpan{0, 5});
  const RunSummary second = run(scene, chunks, FrameSpan{5, 12}, true);
  CHECK(second.resumed_from == 5);
  require_same_frames(whole, chunks, "features", 0, 12);
  CHECK(stats_without_seconds(whole) == stats_without_seconds(chunks));
  CHECK(read_file(whole / "checkpoints/features.0012.pbfck") == read_file(chunks / "checkpoints/features.0012.pbfck"));
}

TEST_CASE("resume equals the uninterrupted run with moving and mesh colliders, and reruns are bitwise equal",
          "[farm][colliders]") {
  const std::string cube = std::string(PBF_SOURCE_DIR) + "/tests/data/meshes/cube.obj";
  const Scene scene = load_scene_from_string(R"(name: movers
output: { fps: 30, frames: 12, checkpoint_every: 3, checkpoint_keep: 10 }
solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [1.2, 0.6, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.4, 0.5] }
colliders:
  - box: { min: [0.25, 0.05, 0.22], max: [0.55, 0.4, 0.28] }
    friction: 0.3
    animation: { keys: [{time: 0}, {time: 0.4, rotate: [0, 120, 0]}], interpolation: smooth }
  - mesh: { file: )" + cube + R"(, scale: [0.2, 0.1, 0.2], translate: [0.8, 0, 0.15] }
    slip: free_slip
    animation: { type: compress, translate: [-0.2, 0, 0], period: 0.6 }
)",
                                             "movers.yaml");
  const fs::path whole = fresh_dir("movers-whole"), again = fresh_dir("movers-again"), chunks = fresh_dir("movers-chunks");
  run(scene, whole);
  run(scene, again);
  require_same_frames(whole, again, "movers", 0, 12);
  run(scene, chunks, FrameSpan{0, 5});
  const RunSummary second = run(scene, chunks, FrameSpan{5, 12}, true);
  CHECK(second.resumed_from == 5);
  require_same_frames(whole, chunks, "movers", 0, 12);
  CHECK(stats_without_seconds(whole) == stats_without_seconds(chunks));
  CHECK(read_file(whole / "checkpoints/movers.0012.pbfck") == read_file(chunks / "checkpoints/movers.0012.pbfck"));
}

TEST_CASE("a run whose writes fail keeps the previous run's scene.yaml intact and says why", "[farm][atomic]") {
  const Scene scene = chunked_scene();
  const fs::path dir = fresh_dir("failing-writes");
  run(scene, dir, FrameSpan{0, 2});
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
