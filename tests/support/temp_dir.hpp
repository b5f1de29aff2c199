#pragma once
// Fresh temporary folders for tests, removed with everything in them when the test process ends.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace pbf::test {

namespace fs = std::filesystem;

/// The folders fresh_dir made; its destructor removes them when the process ends (each CTest
/// entry is its own process), whether the test passed or failed.
class FreshDirs {
 public:
  FreshDirs() = default;
  FreshDirs(const FreshDirs&) = delete;
  FreshDirs& operator=(const FreshDirs&) = delete;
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

/// A fresh empty folder under the system temp folder, unique per call (the pid tells processes
/// apart, a counter the calls of one process), removed when the process ends.
inline fs::path fresh_dir(const std::string& label) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() / ("pbf-test-" + std::to_string(::getpid()) + "-" + label + "-" +
                                                    std::to_string(counter++));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fresh_dirs().add(dir);
  return dir;
}

}  // namespace pbf::test
