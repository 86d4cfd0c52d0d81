// Running a shell command in a test and capturing what it printed: the tests that run
// build/bin/skillab as a subprocess share this.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace skillab::test {

struct ShellResult {
  int exit_code = -1;  ///< the command's exit status; -1 if it did not exit normally
  std::string output;  ///< stdout and stderr together
};

/// Runs `command` with /bin/sh, stderr joined to stdout.
inline ShellResult run_shell(const std::string& command) {
  ShellResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// The skillab program next to the running test binary (both live in build/bin).
inline std::filesystem::path skillab_next_to_test() {
  std::error_code ec;
  return std::filesystem::read_symlink("/proc/self/exe", ec).parent_path() / "skillab";
}

}  // namespace skillab::test
