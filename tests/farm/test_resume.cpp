// Ranges, chunks and resume give output bitwise identical to one long run, with every feature a
// scene may use; a finished chain resubmitted does nothing; only the newest checkpoints are kept.
#include <catch2/catch.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "farm_scenes.hpp"
#include "pbf/io.hpp"
#include "pbf/preview.hpp"
#include "pbf/run.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"
#include "pbf/surface.hpp"
#include "support/same_outputs.hpp"
#include "support/files.hpp"
#include "support/run_into.hpp"
#include "support/source_path.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

TEST_CASE("a run split into chunks equals the uninterrupted run", "[farm]") {
  const Scene scene = chunked_scene(20);
  const fs::path whole = fresh_dir("whole"), chunks = fresh_dir("chunks");
  run_into(scene, whole);
  run_into(scene, chunks, FrameSpan{0, 10});
  std::vector<std::string> notes;
  const RunSummary second = run_into(scene, chunks, FrameSpan{10, 20}, true, &notes);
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
    const RunSummary again = run_into(scene, chunks, FrameSpan{10, 20}, true, &notes);
    CHECK(again.already_done);
    REQUIRE_FALSE(notes.empty());
    CHECK(notes.back().find("already") != std::string::npos);
    require_same_frames(whole, chunks, "chunked", 0, 20);
  }
  SECTION("a range starting between checkpoints resumes from the one before it") {
    const fs::path mid = fresh_dir("mid");
    run_into(scene, mid, FrameSpan{0, 6});  // checkpoints at 5 and 6
    fs::remove(mid / "checkpoints/chunked.0006.pbfck");
    const RunSummary r = run_into(scene, mid, FrameSpan{8, 12}, true);
    CHECK(r.resumed_from == 5);
    require_same_frames(whole, mid, "chunked", 8, 12);
    CHECK_FALSE(fs::exists(mid / "particles/chunked.0007.vtu"));  // simulated, not written
  }
}

TEST_CASE("a mass-scaled fixed-count run split into chunks equals the uninterrupted run", "[farm]") {
  // 4 iterations at dt = 1/30 s in this 0.8 m domain at spacing 0.05: load 0.87, fully scaled.
  std::string text = chunked_scene_text(20);
  const std::string solver = "solver: { particle_spacing: 0.05 }";
  text.replace(text.find(solver), solver.size(), "solver: { particle_spacing: 0.05, iterations: 4, substeps: 1 }");
  const Scene scene = load_scene_from_string(text, "chunked.yaml");
  REQUIRE(mass_scaling_rate(scene, 1.0 / 30) > 0);
  const fs::path whole = fresh_dir("scaled_whole"), chunks = fresh_dir("scaled_chunks");
  run_into(scene, whole);
  run_into(scene, chunks, FrameSpan{0, 10});
  CHECK(run_into(scene, chunks, FrameSpan{10, 20}, true).resumed_from == 10);
  require_same_frames(whole, chunks, "chunked", 0, 20);
  CHECK(stats_without_seconds(whole) == stats_without_seconds(chunks));
}

TEST_CASE("an edit of output settings only between chunks still resumes from the checkpoint", "[farm]") {
  const Scene scene = chunked_scene(20);
  const fs::path whole = fresh_dir("output-edit-whole"), dir = fresh_dir("output-edit");
  run_into(scene, whole);
  run_into(scene, dir, FrameSpan{0, 10});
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
  const RunSummary r = run_into(edited, dir, FrameSpan{10, 20}, true, &notes);
  INFO((notes.empty() ? std::string("no notes") : notes.front()));
  CHECK(r.resumed_from == 10);
  std::uint64_t steps_after_10 = 0;  // what the whole run took for frames 11..20
  for (const FrameStats& row : StatsTable::load(whole / "stats.csv").rows())
    if (row.frame > 10 && row.frame <= 20) steps_after_10 += static_cast<std::uint64_t>(row.substeps);
  CHECK(r.steps == steps_after_10);
  require_same_frames(whole, dir, "chunked", 0, 20);
  if (surface_available()) CHECK(list_frames(dir / "surface", "chunked", "vdb").size() == 11);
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
  run_into(scene, whole);
  run_into(scene, chunks, FrameSpan{0, 5});
  const RunSummary second = run_into(scene, chunks, FrameSpan{5, 12}, true);
  CHECK(second.resumed_from == 5);
  require_same_frames(whole, chunks, "features", 0, 12);
  CHECK(stats_without_seconds(whole) == stats_without_seconds(chunks));
  CHECK(read_file(whole / "checkpoints/features.0012.pbfck") == read_file(chunks / "checkpoints/features.0012.pbfck"));
}

TEST_CASE("resume equals the uninterrupted run with moving and mesh colliders, and reruns are bitwise equal",
          "[farm][colliders]") {
  const std::string cube = source_path("tests/data/meshes/cube.obj");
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
  run_into(scene, whole);
  run_into(scene, again);
  require_same_frames(whole, again, "movers", 0, 12);
  run_into(scene, chunks, FrameSpan{0, 5});
  const RunSummary second = run_into(scene, chunks, FrameSpan{5, 12}, true);
  CHECK(second.resumed_from == 5);
  require_same_frames(whole, chunks, "movers", 0, 12);
  CHECK(stats_without_seconds(whole) == stats_without_seconds(chunks));
  CHECK(read_file(whole / "checkpoints/movers.0012.pbfck") == read_file(chunks / "checkpoints/movers.0012.pbfck"));
}

TEST_CASE("resubmitting a finished chain of chunks does nothing, however few checkpoints are kept", "[farm][hardening]") {
  Scene scene = chunked_scene(40);
  scene.output.checkpoint_keep = 1;
  const fs::path dir = fresh_dir("chain");
  for (int a = 0; a < 40; a += 5) run_into(scene, dir, FrameSpan{a, a + 5}, true);
  const std::string last = read_file(dir / "particles/chunked.0040.vtu");
  for (int a = 0; a < 40; a += 5) {
    INFO("chunk " << a << ":" << a + 5);
    const RunSummary r = run_into(scene, dir, FrameSpan{a, a + 5}, true);
    CHECK(r.already_done);
    CHECK(r.steps == 0u);
  }
  CHECK(run_into(scene, dir, {}, true).already_done);  // --resume without a range too
  fs::remove(dir / "checkpoints/chunked.0040.pbfck");      // even without the last checkpoint
  CHECK(run_into(scene, dir, {}, true).already_done);
  CHECK(run_into(scene, dir, FrameSpan{35, 40}, true).already_done);
  CHECK(read_file(dir / "particles/chunked.0040.vtu") == last);
}

TEST_CASE("only the newest checkpoint_keep checkpoints are kept", "[farm]") {
  Scene scene = chunked_scene(20);
  scene.output.frames = 10;
  scene.output.checkpoint_every = 2;
  const fs::path dir = fresh_dir("prune");
  SECTION("checkpoint_keep: 2") {
    scene.output.checkpoint_keep = 2;
    run_into(scene, dir);
    CHECK(list_frames(dir / "checkpoints", "chunked", "pbfck") == std::vector<int>{8, 10});
  }
  SECTION("the default, 3") {
    scene.output.checkpoint_keep = OutputSettings{}.checkpoint_keep;
    REQUIRE(scene.output.checkpoint_keep == 3);
    run_into(scene, dir);
    CHECK(list_frames(dir / "checkpoints", "chunked", "pbfck") == std::vector<int>{6, 8, 10});
  }
}
