#pragma once
/// @file failing_writes.hpp
/// @brief The check every writer must pass: a write that fails part-way leaves the previous file
/// under the final name exactly as it was, and reports IoError.
///
/// The failure is injected with RLIMIT_FSIZE: while a FileSizeLimit lives, a write to any regular
/// file past the limit fails with EFBIG (SIGXFSZ is ignored, so the call returns the error instead
/// of the signal ending the process). Unlike permissions this works as root, and unlike blocking
/// a guessed temporary name it holds whatever the writer names its temporaries: a writer that
/// writes (or truncates) the final file in place is caught because that file changes.
#include <sys/resource.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pbf/errors.hpp"
#include "support/files.hpp"

namespace pbf::test {

/// Every write past `bytes` into a regular file fails while this object lives.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &saved_);
    saved_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limited = saved_;
    limited.rlim_cur = bytes;
    REQUIRE(::setrlimit(RLIMIT_FSIZE, &limited) == 0);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, saved_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit saved_{};
  void (*saved_handler_)(int) = SIG_DFL;
};

/// `final_path` must hold a previous version. Runs write(fail_from_now), which would replace it
/// with different content and calls fail_from_now() where every file write past 16 bytes is to
/// start failing (a run does so once its OpenCL program is built), then checks: IoError naming
/// the file, the previous bytes intact, and no other file left in the folder.
inline void check_write_failing_midway_keeps_previous(
    const std::filesystem::path& final_path, const std::function<void(const std::function<void()>&)>& write) {
  const std::string before = read_file(final_path);
  REQUIRE(before.size() > 16);
  const std::vector<std::string> names_before = names_in(final_path.parent_path());
  std::string error;
  bool io_error = false, other_error = false, failing = false;
  {
    std::optional<FileSizeLimit> limit;
    try {
      write([&] {
        if (!limit) limit.emplace(16);
        failing = true;
      });
    } catch (const IoError& e) {
      io_error = true;
      error = e.what();
    } catch (const std::exception& e) {
      other_error = true;
      error = e.what();
    }
  }
  INFO("error: " << error);
  REQUIRE(failing);
  CHECK(io_error);
  CHECK_FALSE(other_error);
  CHECK_THAT(error, Catch::Contains(final_path.filename().string()));
  CHECK(read_file(final_path) == before);
  CHECK(names_in(final_path.parent_path()) == names_before);  // no temporary left behind
}

/// The same with every write failing from the start.
inline void check_failed_write_keeps_previous(const std::filesystem::path& final_path,
                                              const std::function<void()>& write) {
  check_write_failing_midway_keeps_previous(final_path, [&](const std::function<void()>& fail_from_now) {
    fail_from_now();
    write();
  });
}

}  // namespace pbf::test
