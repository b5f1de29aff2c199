// The pbf binary as a user meets it: exit codes, one-line errors, nothing written on bad input.
#include <catch2/catch.hpp>
#include <fstream>
#include <numeric>
#include <regex>
#include <sstream>

#include "pbf/io.hpp"
#include "support/files.hpp"
#include "support/run_pbf.hpp"
#include "support/source_path.hpp"
#include "support/temp_dir.hpp"
#include "tiny_scene.hpp"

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

}  // namespace

TEST_CASE("every broken scene is refused with exit 2, its line, and nothing written", "[cli]") {
  std::size_t checked = 0;
  for (const fs::path& file : yaml_files(source_path("tests/data/broken"))) {
    const std::string position = expected_position(file);
    REQUIRE_FALSE(position.empty());
    const std::string scene = shell_arg(file);
    // Run from an empty folder, so that "nothing written" covers the default out/<name> too.
    for (const std::string& command : {"run " + scene, "validate " + scene}) {  // run: the default out/<name>
      const fs::path cwd = fresh_dir("broken");
      const CommandResult r = run_pbf(command, cwd);
      INFO(command << ":\n" << r.output);
      CHECK(r.status == 2);
      CHECK(r.output.find(file.string() + ":" + position) != std::string::npos);
      CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);  // one line
      CHECK(fs::is_empty(cwd));
    }
    ++checked;
  }
  REQUIRE(checked > 0);  // the corpus was found; test_scene checks that it covers every rule
}

TEST_CASE("pbf run exits 1 with one I/O error line when it cannot write its outputs", "[cli]") {
  const fs::path dir = fresh_dir("io-error");
  std::ofstream(dir / "tiny.yaml") << kTinyScene;
  const std::string scene = shell_arg(dir / "tiny.yaml");
  std::ofstream(dir / "a_file") << "not a folder";
  SECTION("the output folder would be inside a regular file") {
    const CommandResult r = run_pbf("run " + scene + " -o " + shell_arg(dir / "a_file" / "out") + " -q");
    INFO(r.output);
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Catch::StartsWith("pbf: I/O error: ") && Catch::Contains("a_file"));
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  }
  SECTION("a regular file stands where the particles folder goes") {
    fs::create_directories(dir / "out");
    fs::copy_file(dir / "a_file", dir / "out" / "particles");
    const CommandResult r = run_pbf("run " + scene + " -o " + shell_arg(dir / "out") + " -q");
    INFO(r.output);
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Catch::StartsWith("pbf: I/O error: ") && Catch::Contains("particles"));
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK(read_file(dir / "out" / "particles") == "not a folder");
  }
}

TEST_CASE("pbf run exits 1 with a device error when no OpenCL platform is installed", "[cli]") {
  const fs::path dir = fresh_dir("device-error");
  std::ofstream(dir / "tiny.yaml") << kTinyScene;
  fs::create_directories(dir / "no-icds");
  // The ICD loader reads its vendor list from this folder: empty, so no platform at all.
  const CommandResult r = run_pbf("run " + shell_arg(dir / "tiny.yaml") + " -o " + shell_arg(dir / "out") + " -q",
                                  {}, "OCL_ICD_VENDORS=" + shell_arg(dir / "no-icds"));
  INFO(r.output);
  CHECK(r.status == 1);
  CHECK_THAT(r.output, Catch::StartsWith("pbf: device error: "));
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
}

TEST_CASE("a scene too large for the device is refused at its file:line:col with exit 2, nothing written", "[cli]") {
  const fs::path dir = fresh_dir("too-large");
  // About 1e9 particles: fewer than 2^31, far more memory than any device has.
  std::ofstream(dir / "huge.yaml") << "name: huge\n"
                                       "domain: { min: [0, 0, 0], max: [1, 1, 1] }\n"
                                       "solver: { particle_spacing: 0.001 }\n"
                                       "fluid:\n"
                                       "  - box: { min: [0, 0, 0], max: [1, 1, 1] }\n";
  const std::string scene = (dir / "huge.yaml").string();
  for (const std::string& command : {"run " + shell_arg(scene) + " -o out -q", "validate " + shell_arg(scene)}) {
    const fs::path cwd = fresh_dir("too-large-cwd");
    const CommandResult r = run_pbf(command, cwd);
    INFO(command << ":\n" << r.output);
    CHECK(r.status == 2);
    // The value of particle_spacing is at line 3, column 29.
    CHECK_THAT(r.output, Catch::StartsWith(scene + ":3:29: solver.particle_spacing: expected ") && Catch::Contains("fits"));
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK(fs::is_empty(cwd));
  }
}

TEST_CASE("a small run writes the documented folder, readable by VTK", "[cli]") {
  const fs::path dir = fresh_dir("run");
  std::ofstream(dir / "tiny.yaml") << kTinyScene;
  const CommandResult r = run_pbf("run " + shell_arg(dir / "tiny.yaml") + " -o " + shell_arg(dir / "out"));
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
  CHECK(run_pbf("validate " + shell_arg(dir / "out" / "scene.yaml")).status == 0);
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
  const CommandResult device = run_pbf("validate " + shell_arg(source_path("scenes/dam_break.yaml")) + " --device 9:9");
  CHECK(device.status == 2);
  CHECK(device.output.find("--device") != std::string::npos);
}

TEST_CASE("devices lists the default device and validate reports the particle count", "[cli]") {
  const CommandResult devices = run_pbf("devices");
  CHECK(devices.status == 0);
  CHECK(devices.output.find("0:0") != std::string::npos);
  const CommandResult v = run_pbf("validate " + shell_arg(source_path("scenes/dam_break.yaml")));
  INFO(v.output);
  CHECK(v.status == 0);
  CHECK(v.output.find("particles:   9600") != std::string::npos);
}

TEST_CASE("JSON progress prints one object per frame, and bad ranges exit 2", "[cli]") {
  const fs::path dir = fresh_dir("json");
  std::ofstream(dir / "tiny.yaml") << kTinyScene;
  const std::string scene = shell_arg(dir / "tiny.yaml") + " -o " + shell_arg(dir / "out");
  const CommandResult r = run_pbf("run " + scene + " --log-format json");
  INFO(r.output);
  REQUIRE(r.status == 0);
  std::istringstream lines(r.output);
  std::string line;
  int objects = 0;
  const std::regex object(
      R"(^\{"frame": [0-9]+, "last_frame": 3, "time": [0-9.]+, .*"kinetic_energy": [-0-9.e+]+, )"
      R"("substeps": [0-9]+, "substeps_wanted": [0-9]+, "iterations_mean": [0-9.]+, "iterations_max": [0-9]+, "solve_error": [0-9.]+\}$)");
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

TEST_CASE("a fixed count too small for its step says it scales masses, and warns where the fluid is deeper than that holds", "[cli]") {
  const fs::path dir = fresh_dir("mass_scaling");
  // The tiny scene's domain is 0.5 m high at spacing 0.04: 4 iterations at dt = 1/30 s carry a
  // load of 0.85, at 1/120 s 0.05 (mass_scaling_load).
  const std::string tiny = kTinyScene;
  const std::string spacing = "solver: { particle_spacing: 0.04 }";
  const auto with_solver = [&](const std::string& solver) {
    std::string text = tiny;
    text.replace(text.find(spacing), spacing.size(), "solver: { particle_spacing: 0.04" + solver + " }");
    return text;
  };
  const auto run_with = [&](const std::string& name, const std::string& solver) {
    std::ofstream(dir / (name + ".yaml")) << with_solver(solver);
    return run_pbf("run " + shell_arg(dir / (name + ".yaml")) + " -o " + shell_arg(dir / name));
  };
  const CommandResult large = run_with("large", ", iterations: 4, substeps: 1");
  INFO(large.output);
  REQUIRE(large.status == 0);
  CHECK(large.output.find("solver.iterations: 4 iterations at dt = 1/30 s cannot carry this domain's depth (load 0.85") !=
        std::string::npos);
  CHECK(large.output.find("scales masses with height") != std::string::npos);
  CHECK(large.output.find("warning") == std::string::npos);
  // 1 iteration holds about 8 layers of fluid even mass-scaled; a 12-layer column is warned about.
  const std::string box = "max: [0.2, 0.3, 0.4]";
  std::string deep_text = with_solver(", iterations: 1, substeps: 1");
  deep_text.replace(deep_text.find(box), box.size(), "max: [0.2, 0.48, 0.4]");
  std::ofstream(dir / "deep.yaml") << deep_text;
  const CommandResult deep = run_pbf("run " + shell_arg(dir / "deep.yaml") + " -o " + shell_arg(dir / "deep"));
  INFO(deep.output);
  REQUIRE(deep.status == 0);
  CHECK(deep.output.find("warning: solver.iterations: 1 iterations at dt = 1/30 s") != std::string::npos);
  CHECK(deep.output.find("the fluid is 12 layers deep, more than the about 8 they hold") != std::string::npos);
  for (const char* quiet : {", iterations: 4, substeps: 4", ""}) {
    const CommandResult r = run_with(std::string("quiet") + (*quiet ? "_fixed" : "_auto"), quiet);
    INFO(quiet << ": " << r.output);
    REQUIRE(r.status == 0);
    CHECK(r.output.find("scales masses") == std::string::npos);
  }
}

TEST_CASE("a diverging run exits 1 naming the frame, and keeps every frame written before it", "[cli]") {
  // Vorticity confinement far too strong for the resolution: speeds grow without bound within
  // a few frames (about 21 m/s at frame 1, 160 m/s at frame 2 in a 0.6 m box).
  const fs::path dir = fresh_dir("diverge");
  std::ofstream(dir / "wild.yaml") << R"(name: wild
output: { fps: 30, frames: 12 }
solver: { particle_spacing: 0.05, vorticity: 30, substeps: 2, iterations: 4 }
domain: { min: [0, 0, 0], max: [0.6, 0.5, 0.4] }
fluid:
  - box: { min: [0, 0, 0], max: [0.3, 0.3, 0.4] }
    velocity: [3, 0, 1]
)";
  const fs::path out = dir / "out";
  const CommandResult r = run_pbf("run " + shell_arg(dir / "wild.yaml") + " -o " + shell_arg(out) + " -q");
  INFO(r.output);
  CHECK(r.status == 1);
  std::smatch m;
  REQUIRE(std::regex_search(r.output, m, std::regex(R"(pbf: frame ([0-9]+): the simulation diverged)")));
  const int diverged = std::stoi(m[1]);
  CHECK(diverged >= 1);
  CHECK(diverged < 12);
  // Frames 0 .. diverged - 1 are there, whole, and listed; nothing of the diverged frame.
  std::vector<int> want(diverged);
  std::iota(want.begin(), want.end(), 0);
  CHECK(list_frames(out / "particles", "wild", "vtu") == want);
  for (int f : want) CHECK_NOTHROW(read_vtu(out / "particles" / frame_file_name("wild", f, "vtu")));
  CHECK(StatsTable::load(out / "stats.csv").rows().size() == static_cast<std::size_t>(diverged));
  const std::string pvd = read_file(out / "particles/wild.pvd");
  CHECK(pvd.find(frame_file_name("wild", diverged - 1, "vtu")) != std::string::npos);
  CHECK(pvd.find(frame_file_name("wild", diverged, "vtu")) == std::string::npos);
}
