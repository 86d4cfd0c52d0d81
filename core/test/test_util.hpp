// Running the skillab program from the kernel tests (TempDir and the rest: support.hpp).
#pragma once

#include <string>

#include "support.hpp"

namespace skillab::test {

using CommandResult = ShellResult;

/// Runs build/bin/skillab with `args` (a shell-quoted string) and optional environment assignments.
inline CommandResult run_skillab(const std::string& args, const std::string& env = "") {
  return run_shell(env + (env.empty() ? "" : " ") + SKILLAB_BINARY + " " + args);
}

}  // namespace skillab::test
