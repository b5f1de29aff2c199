#pragma once
// Helpers for tests that run whole scenes, through the library or through the pbf binary.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace pbf::test {

namespace fs = std::filesystem;

/// A 3-frame scene of a few hundred particles for tests of the binary.
inline const char* const kTinyScene = R"(name: tiny
output: { fps: 30, frames: 3 }
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [0.6, 0.5, 0.4] }
fluid:
  - box: { min: [0, 0, 0], max: [0.2, 0.3, 0.4] }
)";

/// Folders made by fresh_dir, removed with everything in them when the test process ends
/// (each CTest entry is its own process), passed or failed.
class FreshDirs {
 public:
  ~FreshDirs() {
    for (const fs::path& dir : dirs_) {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  }
  void add(const fs::path& dir) { dirs_.push_back(dir); }

 private:
  std::vector<fs::path> dirs_;
};

inline FreshDirs& fresh_dirs() {
  static FreshDirs dirs;
  return dirs;
}

/// A fresh empty folder under the system temp folder, unique per call, removed at exit.
inline fs::path fresh_dir(const std::string& label) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() / ("pbf-test-" + std::to_string(getpid()) + "-" + label + "-" +
                                                    std::to_string(counter++));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fresh_dirs().add(dir);
  return dir;
}

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

struct CommandResult {
  int status = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs the pbf binary with the arguments (already shell-quoted where needed), in the working
/// folder `cwd` when one is given, with `environment` ("NAME=value ...") prepended when given.
inline CommandResult run_pbf(const std::string& arguments, const fs::path& cwd = {},
                             const std::string& environment = {}) {
  const fs::path log = fs::temp_directory_path() / ("pbf-test-output-" + std::to_string(getpid()) + ".txt");
  const std::string command = (cwd.empty() ? std::string() : "cd '" + cwd.string() + "' && ") + environment +
                              (environment.empty() ? "" : " ") + "'" + PBF_BINARY + "' " + arguments + " > '" +
                              log.string() + "' 2>&1";
  const int raw = std::system(command.c_str());
  CommandResult result;
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.output = read_file(log);
  fs::remove(log);
  return result;
}

inline std::string source_path(const std::string& relative) { return std::string(PBF_SOURCE_DIR) + "/" + relative; }

}  // namespace pbf::test
