#pragma once
// Running the pbf binary (or a shell line that calls it) to completion: its exit status and
// everything it printed.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/files.hpp"

namespace pbf::test {

namespace fs = std::filesystem;

struct CommandResult {
  int status = -1;     ///< the exit status; -1 when the process did not exit (a signal ended it)
  std::string output;  ///< stdout and stderr together
};

/// `path` in single quotes: one argument of a shell command line (the tests' paths hold no quote).
inline std::string shell_arg(const fs::path& path) { return "'" + path.string() + "'"; }

/// Runs the shell command line with stdout and stderr captured.
inline CommandResult run_command(const std::string& command) {
  const fs::path log = fs::temp_directory_path() / ("pbf-test-output-" + std::to_string(::getpid()) + ".txt");
  const int raw = std::system((command + " > " + shell_arg(log) + " 2>&1").c_str());
  CommandResult result;
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.output = read_file(log);
  fs::remove(log);
  return result;
}

/// Runs the pbf binary with the arguments (already shell-quoted where needed), in the working
/// folder `cwd` when one is given, with `environment` ("NAME=value ...") prepended when given.
inline CommandResult run_pbf(const std::string& arguments, const fs::path& cwd = {},
                             const std::string& environment = {}) {
  REQUIRE(fs::exists(PBF_BINARY));  // build the `pbf` target first
  return run_command((cwd.empty() ? std::string() : "cd " + shell_arg(cwd) + " && ") + environment +
                     (environment.empty() ? "" : " ") + shell_arg(PBF_BINARY) + " " + arguments);
}

/// A shell command line with the pbf binary as `pbf`, under a time limit, so that a regression
/// to hanging fails the test instead of hanging the suite (status 124 then).
inline CommandResult run_shell(const std::string& command, int seconds = 60) {
  const std::string script = "pbf() { " + shell_arg(PBF_BINARY) + " \"$@\"; }; " + command;
  std::string script_quoted = "'";
  for (char c : script) script_quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  script_quoted += "'";
  return run_command("timeout " + std::to_string(seconds) + " bash -c " + script_quoted);
}

}  // namespace pbf::test
