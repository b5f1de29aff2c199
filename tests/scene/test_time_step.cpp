// The adaptive time step at production resolution: the substep limit follows the scene by default,
// and a limit that binds is said, counted and logged.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>
#include <string>

#include "pbf/io.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"
#include "support/run_pbf.hpp"
#include "support/same_outputs.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

// 640 particles at spacing 0.005 m dropped from 0.8 m: by frame 10 (t = 0.33 s) they fall at
// 3.3 m/s, and the CFL rule at 30 fps asks for about 60 substeps, more than a fixed 32.
std::string falling_block(const std::string& max_substeps) {
  return "name: fall\n"
         "output: { fps: 30, frames: 10, particles: { format: vtu }, checkpoint_every: 5 }\n"
         "solver: { particle_spacing: 0.005" +
         (max_substeps.empty() ? std::string() : ", max_substeps: " + max_substeps) +
         " }\n"
         "domain: { min: [0, 0, 0], max: [0.1, 1.0, 0.1] }\n"
         "fluid:\n"
         "  - box: { min: [0.03, 0.8, 0.03], max: [0.07, 0.85, 0.07] }\n";
}

fs::path write_scene(const fs::path& dir, const std::string& text) {
  std::ofstream(dir / "fall.yaml") << text;
  return dir / "fall.yaml";
}

// What the CFL rule asks for at frame f of a free fall from rest: the speed at the frame's start
// plus what gravity adds over it, at most 0.4 spacings per step.
double free_fall_substeps(int f) {
  const double g = 9.81, frame_dt = 1.0 / 30, spacing = 0.005;
  return frame_dt * (g * (f - 1) * frame_dt + g * frame_dt) / (0.4 * spacing);
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("the substep limit follows the resolution by default: a fine fall gets the substeps it needs", "[scene]") {
  const fs::path dir = fresh_dir("time-step-auto");
  const fs::path scene = write_scene(dir, falling_block(""));
  const CommandResult run = run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(dir / "one"));
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(run.output.find("substeps, more than the limit") == std::string::npos);
  CHECK(run.output.find("capped") == std::string::npos);

  const std::vector<FrameStats> rows = StatsTable::load(dir / "one" / "stats.csv").rows();
  REQUIRE(rows.size() == 11);
  int most = 0;
  for (const FrameStats& r : rows) most = std::max(most, r.substeps);
  CHECK(most > 32);
  // The block falls freely (still in the air at frame 10): each frame's steps are the CFL rule's
  // for the free-fall speed (the device's top speed rounds to within a substep of it).
  for (int f = 2; f <= 10; ++f) {
    INFO("frame " << f);
    CHECK(std::abs(rows[f].substeps - free_fall_substeps(f)) <= 1.5);
  }
  CHECK(rows[10].substeps > 50);

  // Chunked and resumed as a farm runs it: the same frames, the same steps.
  const std::string chunked = shell_arg(scene) + " -o " + shell_arg(dir / "chunks");
  REQUIRE(run_pbf("run " + chunked + " --frames 0:5 -q").status == 0);
  const CommandResult rest = run_pbf("run " + chunked + " --frames 6:10 --resume -q");
  INFO(rest.output);
  REQUIRE(rest.status == 0);
  require_same_frames(dir / "one", dir / "chunks", "fall", 0, 10);
  const std::vector<FrameStats> chunk_rows = StatsTable::load(dir / "chunks" / "stats.csv").rows();
  REQUIRE(chunk_rows.size() == rows.size());
  for (std::size_t f = 0; f < rows.size(); ++f) CHECK(chunk_rows[f].substeps == rows[f].substeps);

  // pbf validate says what the limit is.
  const CommandResult validate = run_pbf("validate " + shell_arg(scene));
  INFO(validate.output);
  CHECK(validate.output.find("at most " + std::to_string(substep_limit(load_scene(scene.string())))) !=
        std::string::npos);
}

TEST_CASE("the default substep limit is twice the fastest fall's CFL steps, from 32 to 1000", "[scene]") {
  Scene scene;
  scene.domain.box = {{0, 0, 0}, {0.1, 1.0, 0.1}};
  scene.solver.particle_spacing = 0.005;
  scene.output.fps = 30;
  // A fall through the 1 m domain reaches sqrt(2 g) = 4.43 m/s.
  const double fall = std::sqrt(2 * 9.81 * 1.0) + 9.81 / 30;
  CHECK(substep_limit(scene) == 2 * static_cast<int>(std::ceil(fall / 30 / (0.4 * 0.005))));
  scene.fluid.push_back(FluidVolume{});
  scene.fluid.back().velocity = {0, -5, 0};  // launched downward: 5 m/s faster
  CHECK(substep_limit(scene) == 2 * static_cast<int>(std::ceil((fall + 5) / 30 / (0.4 * 0.005))));
  scene.solver.particle_spacing = 0.1;  // coarse: the floor
  CHECK(substep_limit(scene) == 32);
  scene.solver.particle_spacing = 0.0002;  // very fine: the ceiling
  CHECK(substep_limit(scene) == 1000);
  scene.solver.max_substeps = 7;  // given: as given
  CHECK(substep_limit(scene) == 7);
}

TEST_CASE("a substep limit that binds is noted once, counted in the summary and logged per frame", "[scene]") {
  const fs::path dir = fresh_dir("time-step-capped");
  const fs::path scene = write_scene(dir, falling_block("16"));
  const CommandResult run = run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(dir / "out"));
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(count(run.output, "substeps, more than the limit of 16 (solver.max_substeps)") == 1);
  CHECK(run.output.find("raise solver.max_substeps or set it to auto") != std::string::npos);
  const std::vector<FrameStats> rows = StatsTable::load(dir / "out" / "stats.csv").rows();
  REQUIRE(rows.size() == 11);
  int capped = 0;
  for (const FrameStats& r : rows) {
    CHECK(r.substeps <= 16);
    if (r.frame > 0 && std::ceil(free_fall_substeps(r.frame) - 1e-9) > 16) ++capped;
  }
  REQUIRE(capped > 0);
  CHECK(run.output.find(", " + std::to_string(capped) + " frames capped at the substep limit") != std::string::npos);

  const CommandResult json = run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(dir / "json") + " --log-format json");
  INFO(json.output);
  REQUIRE(json.status == 0);
  const std::regex frame10(R"("frame": 10, .*"substeps": 16, "substeps_wanted": ([0-9]+),)");
  std::smatch m;
  REQUIRE(std::regex_search(json.output, m, frame10));
  CHECK(std::stoi(m[1]) > 50);
  CHECK(json.output.find("\"frames_capped\": " + std::to_string(capped)) != std::string::npos);
}
