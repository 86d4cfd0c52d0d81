// Helpers shared by the kernel tests: temporary directories and running the skillab program.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <string>
#include "shell.hpp"

namespace skillab::test {

/// A fresh directory under the system temp dir, removed when the object dies.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() / ("skillab-test-" + std::to_string(rd()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::filesystem::path write(const std::string& rel, const std::string& content) const {
    const auto p = path / rel;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << content;
    return p;
  }
};

using CommandResult = ShellResult;

/// Runs build/bin/skillab with `args` (a shell-quoted string) and optional environment assignments.
inline CommandResult run_skillab(const std::string& args, const std::string& env = "") {
  return run_shell(env + (env.empty() ? "" : " ") + SKILLAB_BINARY + " " + args);
}

}  // namespace skillab::test
