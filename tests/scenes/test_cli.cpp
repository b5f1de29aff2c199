// The pbf binary as a user meets it: exit codes, one-line errors, nothing written on bad input.
#include <catch2/catch.hpp>
#include <regex>
#include <sstream>

#include "pbf/io.hpp"
#include "scene_util.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

// The broken corpus states its expected position in its first lines: "# expect-line: 14[:16]".
std::string expected_position(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  const std::regex pattern(R"(#\s*expect-line:\s*([0-9]+(:[0-9]+)?))");
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, pattern)) return m[1];
  return {};
}

const char* kTinyScene = R"(name: tiny
output: { fps: 30, frames: 3 }
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [0.6, 0.5, 0.4] }
fluid:
  - box: { min: [0, 0, 0], max: [0.2, 0.3, 0.4] }
)";

}  // namespace

TEST_CASE("every broken scene is refused with exit 2, its line, and nothing written", "[cli]") {
  std::size_t checked = 0;
  for (const auto& entry : fs::directory_iterator(source_path("tests/data/broken"))) {
    if (entry.path().extension() != ".yaml") continue;
    const fs::path out = fresh_dir("broken") / "out";
    const std::string position = expected_position(entry.path());
    REQUIRE_FALSE(position.empty());
    for (const char* command : {"run", "validate"}) {
      const CommandResult r = run_pbf(std::string(command) + " '" + entry.path().string() + "' " +
                                      (std::string(command) == "run" ? "-o '" + out.string() + "'" : ""));
      INFO(command << " " << entry.path().filename() << ":\n" << r.output);
      CHECK(r.status == 2);
      CHECK(r.output.find(entry.path().string() + ":" + position) != std::string::npos);
      CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);  // one line
      CHECK_FALSE(fs::exists(out));
    }
    ++checked;
  }
  REQUIRE(checked >= 25);
}

TEST_CASE("a small run writes the documented folder, readable by VTK", "[cli]") {
  const fs::path dir = fresh_dir("run");
  std::ofstream(dir / "tiny.yaml") << kTinyScene;
  const CommandResult r = run_pbf("run '" + (dir / "tiny.yaml").string() + "' -o '" + (dir / "out").string() + "'");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(r.output.find("frame 3/3") != std::string::npos);  // one progress line per frame off a terminal
  for (const char* f : {"scene.yaml", "stats.csv", "particles/tiny.pvd", "particles/tiny.0000.vtu", "particles/tiny.0003.vtu"})
    CHECK(fs::exists(dir / "out" / f));
  CHECK(list_frames(dir / "out" / "particles", "tiny", "vtu") == std::vector<int>{0, 1, 2, 3});
  const ParticleFrame last = read_vtu(dir / "out" / "particles" / "tiny.0003.vtu");
  CHECK(last.size() == 5 * 8 * 10);  // lattice points on a volume's faces belong to it
  CHECK(last.time == Approx(0.1));
  const StatsTable stats = StatsTable::load(dir / "out" / "stats.csv");
  REQUIRE(stats.rows().size() == 4);
  CHECK(stats.rows().back().particles == last.size());
  // The resolved scene is itself a valid scene.
  CHECK(run_pbf("validate '" + (dir / "out" / "scene.yaml").string() + "'").status == 0);
}

TEST_CASE("command-line errors exit 2, help and version exit 0", "[cli]") {
  CHECK(run_pbf("--help").status == 0);
  CHECK(run_pbf("run --help").status == 0);
  const CommandResult version = run_pbf("--version");
  CHECK(version.status == 0);
  CHECK(version.output.find("pbf ") == 0);
  CHECK(run_pbf("").status == 2);
  CHECK(run_pbf("frobnicate").status == 2);
  CHECK(run_pbf("run /nonexistent/scene.yaml").status == 2);
  const CommandResult device = run_pbf("validate '" + source_path("scenes/dam_break.yaml") + "' --device 9:9");
  CHECK(device.status == 2);
  CHECK(device.output.find("--device") != std::string::npos);
}

TEST_CASE("devices lists the default device and validate reports the particle count", "[cli]") {
  const CommandResult devices = run_pbf("devices");
  CHECK(devices.status == 0);
  CHECK(devices.output.find("0:0") != std::string::npos);
  const CommandResult v = run_pbf("validate '" + source_path("scenes/dam_break.yaml") + "'");
  INFO(v.output);
  CHECK(v.status == 0);
  CHECK(v.output.find("particles:   9600") != std::string::npos);
}

TEST_CASE("JSON progress prints one object per frame, and bad ranges exit 2", "[cli]") {
  const fs::path dir = fresh_dir("json");
  std::ofstream(dir / "tiny.yaml") << kTinyScene;
  const std::string scene = "'" + (dir / "tiny.yaml").string() + "' -o '" + (dir / "out").string() + "'";
  const CommandResult r = run_pbf("run " + scene + " --log-format json");
  INFO(r.output);
  REQUIRE(r.status == 0);
  std::istringstream lines(r.output);
  std::string line;
  int objects = 0;
  const std::regex object(
      R"(^\{"frame": [0-9]+, "last_frame": 3, "time": [0-9.]+, .*"kinetic_energy": [-0-9.e+]+, )"
      R"("substeps": [0-9]+, "iterations_mean": [0-9.]+, "iterations_max": [0-9]+, "solve_error": [0-9.]+\}$)");
  while (std::getline(lines, line))
    if (line.rfind("{\"frame\"", 0) == 0) {
      CHECK(std::regex_match(line, object));
      ++objects;
    }
  CHECK(objects == 4);
  for (const char* bad : {"--frames 5:2", "--frames 2:9", "--frames x", "--log-format xml"}) {
    const CommandResult b = run_pbf("run " + scene + " " + bad);
    INFO(bad << ": " << b.output);
    CHECK(b.status == 2);
  }
}
