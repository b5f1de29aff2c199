// The binary against inputs that used to crash it, hang it, exhaust memory or give messages a
// user cannot act on: no input may do more than exit 2 (bad input) or 1 (anything else) with
// one clear line.
#include <signal.h>
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <fstream>

#if PBF_WITH_OPENVDB
#include <openvdb/openvdb.h>
#include <openvdb/io/File.h>
#endif

#include "pbf/io.hpp"
#include "pbf/scene.hpp"
#include "support/files.hpp"
#include "support/run_pbf.hpp"
#include "support/source_path.hpp"
#include "support/spawn_pbf.hpp"
#include "support/temp_dir.hpp"
#include "tiny_scene.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

std::size_t lines_of(const std::string& text) { return std::count(text.begin(), text.end(), '\n'); }

fs::path tiny_scene(const fs::path& dir, const std::string& text = kTinyScene) {
  std::ofstream(dir / "tiny.yaml") << text;
  return dir / "tiny.yaml";
}

}  // namespace

TEST_CASE("a FIFO, /dev/zero or an oversized file as the scene is refused at once, nothing written", "[cli][limits]") {
  const fs::path dir = fresh_dir("not-regular");
  const fs::path fifo = dir / "scene.yaml";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  const fs::path big = dir / "big.yaml";
  std::ofstream(big) << kTinyScene << "# " << std::string(pbf::scene_limits::kMaxFileBytes, 'x') << "\n";
  const std::pair<fs::path, std::string> cases[] = {
      {fifo, "cannot read scene file (not a regular file)"},
      {"/dev/zero", "cannot read scene file (not a regular file)"},
      {big, "expected a scene file of at most 33554432 bytes (32 MiB), got " + std::to_string(fs::file_size(big)) +
                " bytes"},
  };
  for (const auto& [path, message] : cases) {
    for (const std::string command : {"pbf validate " + shell_arg(path), "pbf run " + shell_arg(path) + " -o " + shell_arg(dir / "out")}) {
      const auto start = std::chrono::steady_clock::now();
      const CommandResult r = run_shell(command, 20);  // a FIFO used to block forever
      INFO(command << ": " << r.output);
      CHECK(r.status == 2);
      CHECK(r.output == path.string() + ": " + message + "\n");
      CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
      CHECK_FALSE(fs::exists(dir / "out"));
    }
  }
}

TEST_CASE("a 1 KB scene whose aliases expand to 9^12 nodes is refused at its alias, at once", "[cli][limits]") {
  const fs::path scene = source_path("tests/data/broken/alias_expansion.yaml");
  const fs::path dir = fresh_dir("alias-expansion");
  for (const std::string command : {"pbf validate " + shell_arg(scene), "pbf run " + shell_arg(scene) + " -o " + shell_arg(dir / "out")}) {
    const auto start = std::chrono::steady_clock::now();
    const CommandResult r = run_shell(command, 20);  // walking the expanded tree takes hours
    INFO(command << ": " << r.output);
    CHECK(r.status == 2);
    CHECK(r.output.rfind(scene.string() + ":10:10: expected aliases to add at most 1000000 nodes to the scene, got more at this alias", 0) == 0);
    CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
    CHECK_FALSE(fs::exists(dir / "out"));
  }
}

TEST_CASE("a voxel size too fine for this machine is refused at its key, in validate, run and surface",
          "[cli][limits]") {
  const fs::path dir = fresh_dir("voxel");
  const fs::path scene = dir / "voxel.yaml";
  std::ofstream(scene) << R"(name: tiny
output:
  fps: 30
  frames: 2
  surface:
    enabled: true
    voxel_size: 0.00004
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [0.6, 0.5, 0.4] }
fluid:
  - box: { min: [0, 0, 0], max: [0.2, 0.3, 0.4] }
)";
  const std::string expected = scene.string() +
                               ":7:17: output.surface.voxel_size: expected a voxel size whose surfacing fits this "
                               "machine's memory";
  for (const std::string command : {"pbf validate " + shell_arg(scene), "pbf run " + shell_arg(scene) + " -o " + shell_arg(dir / "out")}) {
    const CommandResult r = run_shell(command, 60);
    INFO(command << ": " << r.output);
    CHECK(r.status == 2);
    CHECK(r.output.rfind(expected, 0) == 0);
    CHECK(r.output.find("at least 4e+11 voxels for 400 particles") != std::string::npos);
    CHECK(lines_of(r.output) == 1);
    CHECK_FALSE(fs::exists(dir / "out"));
  }
  // pbf surface with an override: the option is named.
  REQUIRE(run_shell("pbf run " + shell_arg(tiny_scene(dir)) + " -o " + shell_arg(dir / "run") + " -q").status == 0);
  const CommandResult s = run_shell("pbf surface " + shell_arg(dir / "run") + " --voxel-size 0.00001", 60);
  INFO(s.output);
  CHECK(s.status == 2);
  CHECK(s.output.rfind("--voxel-size: output.surface.voxel_size: expected a voxel size whose surfacing fits", 0) == 0);
  CHECK(lines_of(s.output) == 1);
  CHECK_FALSE(fs::exists(dir / "run" / "surface"));
}

TEST_CASE("a VTU whose header claims 2e9 points fails that frame at once, in one clean line", "[cli][limits]") {
  const fs::path dir = fresh_dir("vtu-claim");
  REQUIRE(run_shell("pbf run " + shell_arg(tiny_scene(dir)) + " -o " + shell_arg(dir / "out") + " -q").status == 0);
  const fs::path vtu = dir / "out" / "particles" / "tiny.0001.vtu";
  std::string bytes = read_file(vtu);
  const std::string count = "NumberOfPoints=\"400\"";
  REQUIRE(bytes.find(count) != std::string::npos);
  bytes.replace(bytes.find(count), count.size(), "NumberOfPoints=\"2000000000\"");
  std::ofstream(vtu, std::ios::binary) << bytes;
  for (const char* tool : {"surface", "preview"}) {
    // Under a 4 GiB address-space limit, so that a regression to allocating for the claim fails
    // here rather than swapping the machine.
    const CommandResult r = run_shell(std::string("ulimit -v 4194304; pbf ") + tool + " " + shell_arg(dir / "out") +
                                          " --frames 1",
                                      60);
    INFO(tool << ": " << r.output);
    CHECK(r.status == 1);
    CHECK(r.output == "pbf " + std::string(tool) + ": frame 1 failed: " + vtu.string() +
                          ": cannot read VTU (the header claims 2000000000 points and 400 cells, more than a file of " +
                          std::to_string(fs::file_size(vtu)) + " bytes can hold)\npbf " + tool +
                          ": 1 of 1 frames failed\n");
    CHECK(r.output.find('\033') == std::string::npos);  // no colour codes from VTK's logger
  }
}

TEST_CASE("a VTU with a flipped byte in its compressed data fails that frame in pbf's words alone", "[cli][limits]") {
  const fs::path dir = fresh_dir("vtu-flip");
  REQUIRE(run_shell("pbf run " + shell_arg(tiny_scene(dir)) + " -o " + shell_arg(dir / "out") + " -q").status == 0);
  const fs::path vtu = dir / "out" / "particles" / "tiny.0001.vtu";
  std::string bytes = read_file(vtu);
  const std::size_t data = bytes.find('_', bytes.find("<AppendedData"));
  REQUIRE(data != std::string::npos);
  bytes[data + 100] ^= 0x40;  // inside the first compressed block: zlib fails, VTK logs it
  std::ofstream(vtu, std::ios::binary) << bytes;
  for (const char* tool : {"surface", "preview"}) {
    const CommandResult r = run_shell(std::string("pbf ") + tool + " " + shell_arg(dir / "out") + " --frames 1", 60);
    INFO(tool << ": " << r.output);
    CHECK(r.status == 1);
    CHECK(r.output.find('\033') == std::string::npos);  // no colour codes
    CHECK(r.output.find("ERR|") == std::string::npos);   // nor VTK's logger lines
    CHECK(lines_of(r.output) == 2);
    CHECK_THAT(r.output, Catch::StartsWith("pbf " + std::string(tool) + ": frame 1 failed: " + vtu.string() +
                                           ": cannot read VTU ("));
  }
}

TEST_CASE("bench refuses a size the device cannot hold before filling any lattice", "[cli][limits]") {
  const auto start = std::chrono::steady_clock::now();
  // The limit keeps a regression (a 10 GB lattice fill) from swapping the machine.
  const CommandResult r = run_shell("ulimit -v 8388608; pbf bench --sizes 100m", 60);
  INFO(r.output);
  CHECK(r.status == 2);
  CHECK(r.output.rfind("pbf: --sizes: 100000000 particles: expected ", 0) == 0);
  CHECK(lines_of(r.output) == 1);
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(20));
}

TEST_CASE("a scene too large for the device is refused at its particle_spacing line", "[cli][limits]") {
  const fs::path dir = fresh_dir("too-large");
  // About 70 million particles: more memory than the default device of any CI machine, and
  // refused from the estimate before the lattice is filled.
  std::ofstream(dir / "big.yaml") << R"(name: big
solver:
  particle_spacing: 0.0024
domain: { min: [0, 0, 0], max: [1, 1, 1] }
fluid:
  - box: { min: [0, 0, 0], max: [1, 1, 0.99] }
)";
  const CommandResult r = run_shell("pbf validate " + shell_arg(dir / "big.yaml"), 60);
  INFO(r.output);
  CHECK(r.status == 2);
  CHECK(r.output.rfind((dir / "big.yaml").string() + ":3:21: solver.particle_spacing: expected ", 0) == 0);
  CHECK(lines_of(r.output) == 1);
}

TEST_CASE("the longest name the format allows runs to the end, checkpoint included", "[cli][limits]") {
  const fs::path dir = fresh_dir("long-name");
  const std::string name(128, 'n');
  std::string text = kTinyScene;
  text.replace(text.find("tiny"), 4, name);
  const CommandResult r =
      run_shell("pbf run " + shell_arg(tiny_scene(dir, text)) + " -o " + shell_arg(dir / "out") + " -q");
  INFO(r.output);
  CHECK(r.status == 0);
  CHECK(fs::exists(dir / "out" / "checkpoints" / frame_file_name(name, 3, "pbfck")));
  CHECK(fs::exists(dir / "out" / "particles" / (name + ".pvd")));
}

TEST_CASE("a full disk is reported in one line with the final file and No space left on device", "[cli][limits]") {
  const fs::path dir = fresh_dir("full-disk");
  std::string surface_scene = kTinyScene;
  surface_scene.replace(surface_scene.find("frames: 3 }"), 11, "frames: 3, surface: { enabled: true } }");
  std::ofstream(dir / "surface.yaml") << surface_scene;
  tiny_scene(dir);
  for (const char* scene : {"tiny.yaml", "surface.yaml"}) {
    // A 48 KiB tmpfs in a private mount namespace (no privileges needed); what the run left
    // is copied out before the namespace, and its tmpfs, go away.
    const fs::path mount = dir / "mnt", kept = dir / (std::string("kept-") + scene);
    fs::create_directories(mount);
    const CommandResult r = run_shell("unshare -Urm bash -c " +
                                      std::string("\"mount -t tmpfs -o size=48k tmpfs ") + shell_arg(mount) +
                                      " && " + shell_arg(PBF_BINARY) + " run " + shell_arg(dir / scene) + " -o " +
                                      shell_arg(mount / "out") + " -q; status=\\$?; cp -a " + shell_arg(mount / "out") +
                                      " " + shell_arg(kept) + "; exit \\$status\"");
    INFO(scene << ": " << r.output);
    REQUIRE(r.output.find("unshare:") == std::string::npos);  // the namespace itself worked
    CHECK(r.status == 1);
    CHECK(lines_of(r.output) == 1);
    CHECK(r.output.rfind("pbf: I/O error: " + (mount / "out").string() + "/", 0) == 0);
    CHECK(r.output.find(": cannot write (No space left on device)\n") != std::string::npos);
    CHECK(r.output.find(".tmp") == std::string::npos);  // the final name, not the temporary
    CHECK(r.output.find("vtk") == std::string::npos);
    // Nothing truncated under a final name.
    for (int f : list_frames(kept / "particles", "tiny", "vtu"))
      CHECK_NOTHROW(read_vtu(kept / "particles" / frame_file_name("tiny", f, "vtu")));
#if PBF_WITH_OPENVDB
    openvdb::initialize();
    for (int f : list_frames(kept / "surface", "tiny", "vdb")) {
      openvdb::io::File file((kept / "surface" / frame_file_name("tiny", f, "vdb")).string());
      CHECK_NOTHROW(file.open());
      CHECK_NOTHROW(file.readGrid("surface"));
    }
#endif
  }
}

TEST_CASE("no OpenCL platform, or PoCL without a writable kernel cache, is said so in one line", "[cli][limits]") {
  const fs::path dir = fresh_dir("no-platform");
  const fs::path scene = tiny_scene(dir);
  fs::create_directories(dir / "no-vendors");
  const std::string no_platform = "env OCL_ICD_VENDORS=" + shell_arg(dir / "no-vendors") + " ";
  for (const std::string args : {"validate " + shell_arg(scene), "run " + shell_arg(scene) + " -o " + shell_arg(dir / "out"), std::string("devices")}) {
    const CommandResult r = run_shell(no_platform + shell_arg(PBF_BINARY) + " " + args);
    INFO(args << ": " << r.output);
    CHECK(r.status == 1);
    CHECK(r.output.find("no OpenCL device found: no OpenCL platform is installed; install an OpenCL driver") !=
          std::string::npos);
    CHECK(r.output.find("CL_PLATFORM_NOT_FOUND_KHR") == std::string::npos);
    CHECK(lines_of(r.output) == 1);
  }
  CHECK_FALSE(fs::exists(dir / "out"));
  // PoCL offers no device when it cannot create its kernel cache under HOME.
  const std::string read_only_home = "env -u XDG_CACHE_HOME -u POCL_CACHE_DIR HOME=/proc/self/fdinfo ";
  const CommandResult r = run_shell(read_only_home + shell_arg(PBF_BINARY) + " validate " + shell_arg(scene));
  INFO(r.output);
  CHECK(r.status == 1);
  CHECK(r.output.find("PoCL cannot write its kernel cache /proc/self/fdinfo/.cache/pocl") != std::string::npos);
  CHECK(r.output.find("set POCL_CACHE_DIR") != std::string::npos);
  CHECK(r.output.find("install an OpenCL driver") == std::string::npos);
}

TEST_CASE("the printed resume command works when the paths hold spaces and quotes", "[cli][limits][signal]") {
  const fs::path dir = fresh_dir("resume quoting");
  const fs::path scene = dir / "my scene's.yaml", out = dir / "out put";
  std::ofstream(scene) << R"(name: long
output: { fps: 30, frames: 40 }
solver: { particle_spacing: 0.03 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
)";
  const fs::path log = dir / "log.txt";
  const pid_t pid = spawn_pbf({"run", scene.string(), "-o", out.string()}, log);
  wait_for_file(out / "particles" / "long.0003.vtu", 60);
  ::kill(pid, SIGTERM);
  const int status = wait_status(pid);
  const std::string text = read_file(log);
  INFO(text);
  REQUIRE(status == 1);  // exited, with 1
  const std::string marker = "pbf: resume with: ";
  const auto at = text.find(marker);
  REQUIRE(at != std::string::npos);
  const std::string command = text.substr(at + marker.size(), text.find('\n', at) - at - marker.size());
  CHECK(command.rfind("pbf run '", 0) == 0);
  const CommandResult resumed = run_shell(command + " -q");
  INFO(command << ": " << resumed.output);
  CHECK(resumed.status == 0);
  CHECK(list_frames(out / "particles", "long", "vtu").back() == 40);
}

namespace {

/// A scene as a DCC exports one: a box collider keyed on every frame (240 fps) of a long shot,
/// `keys` keys of time, translate and rotate, one flow map a line. Key k moves by k mm along x.
std::string baked_scene(std::size_t keys) {
  std::string text = R"(# Exported with baked animation: one key a frame.
name: baked
output: { fps: 24, frames: 2 }
solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [1, 1, 1] }
fluid:
  - box: { min: [0, 0, 0], max: [0.3, 0.3, 0.3] }
colliders:
  - box: { min: [0.5, 0, 0.4], max: [0.7, 0.2, 0.6] }
    animation:
      interpolation: linear
      keys:
)";
  char line[160];
  for (std::size_t k = 0; k < keys; ++k) {
    std::snprintf(line, sizeof line,
                  "        - { time: %.6f, translate: [%.6f, 0.000000, 0.000000], rotate: [0.000000, %.6f, 0.000000] }\n",
                  k / 240.0, 1e-3 * double(k % 200), 0.01 * double(k % 360));
    text += line;
  }
  return text;
}

/// The process's resident memory now and at its peak since reset_peak_memory(), in bytes.
std::size_t status_bytes(const char* field) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(field, 0) == 0) return std::stoull(line.substr(std::strlen(field))) * 1024;
  return 0;
}
void reset_peak_memory() { std::ofstream("/proc/self/clear_refs") << "5"; }

}  // namespace

TEST_CASE("a 20 MB scene with 180,000 baked collider keys validates in seconds and loads every key in bounded memory",
          "[cli][limits]") {
  const fs::path dir = fresh_dir("baked");
  const fs::path scene = dir / "baked.yaml";
  const std::size_t keys = 180000;
  std::ofstream(scene) << baked_scene(keys);
  const std::size_t bytes = fs::file_size(scene);
  REQUIRE(bytes > 20000000);
  REQUIRE(bytes < scene_limits::kMaxFileBytes);

  const auto start = std::chrono::steady_clock::now();
  const CommandResult r = run_shell("pbf validate " + shell_arg(scene), 120);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  INFO(r.output);
  CHECK(r.status == 0);
  std::printf("pbf validate, %zu bytes, %zu keys: %.2f s\n", bytes, keys, seconds);

  // Every key as written, in memory a few times the file's (a yaml-cpp tree took 50x).
  const std::size_t before = status_bytes("VmRSS:");
  reset_peak_memory();
  const Scene loaded = load_scene(scene.string());
  const std::size_t peak = status_bytes("VmHWM:");
  REQUIRE(loaded.colliders.size() == 1);
  REQUIRE(loaded.colliders[0].animation);
  const auto& anim = loaded.colliders[0].animation->keys;
  REQUIRE(anim.size() == keys);
  for (std::size_t k : {std::size_t(0), std::size_t(1), keys / 2 + 7, keys - 1}) {
    INFO("key " << k);
    CHECK(anim[k].time == Approx(k / 240.0).margin(1e-6));
    CHECK(anim[k].translate[0] == Approx(1e-3 * double(k % 200)).margin(1e-6));
    CHECK(anim[k].rotate[1] == Approx(0.01 * double(k % 360)).margin(1e-6));
    CHECK(anim[k].translate[2] == 0);
  }
  std::printf("load_scene: %.0f MB resident at its peak beyond the %.0f MB before (file %.0f MB)\n",
              (peak - std::min(peak, before)) / 1e6, before / 1e6, bytes / 1e6);
  CHECK(peak - std::min(peak, before) < 8 * bytes);
}

TEST_CASE("pbf bench times water in both modes and says whether the flow held", "[cli]") {
  // Tiny sizes: what is printed, not how fast. The accuracy mode is the default.
  const CommandResult accuracy = run_shell("pbf bench --sizes 2000 --seconds 0.1", 120);
  INFO(accuracy.output);
  CHECK(accuracy.status == 0);
  for (const char* field : {"wall s per simulated s", "particle-steps/s", "steps,", "iterations a step",
                            "peak compression", "bytes a particle", "flow: energy", ": held"})
    CHECK(accuracy.output.find(field) != std::string::npos);
  const CommandResult fixed = run_shell("pbf bench --mode fixed --sizes 10k --frames 4", 120);
  INFO(fixed.output);
  CHECK(fixed.status == 0);
  for (const char* field : {"steps/s", "compute_lambda", "bytes a particle", "flow: energy", ": held"})
    CHECK(fixed.output.find(field) != std::string::npos);
  CHECK(run_shell("pbf bench --mode fast --sizes 2000").status == 2);
}
