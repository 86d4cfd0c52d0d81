// Subcommand registration: each runner/cmd_*.cpp registers itself, so adding a command touches one
// file.
//
//     static skillab::cli::Command reg("apply", 40, [](CLI::App& app) {
//       auto* sub = app.add_subcommand("apply", "Runs an encoder over the rows of an NPY file");
//       auto opts = std::make_shared<Options>();
//       sub->add_option("config", opts->config, "...")->required();
//       return [opts] { return run_apply(*opts); };   // returns the exit code
//     });
//
// The returned handler runs when that subcommand was given. Exceptions map to exit codes in
// main.cpp: ConfigError / UsageError → 2, PluginError → 3, anything else → 1.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "usage_error.hpp"

namespace skillab::cli {

using Handler = std::function<int()>;
using Setup = std::function<Handler(CLI::App&)>;

struct Command {
  /// `order` sorts the commands in --help.
  Command(std::string name, int order, Setup setup);
};

struct Registered {
  std::string name;
  int order;
  Setup setup;
};
std::vector<Registered>& registry();

/// True when stderr is a terminal (progress lines are drawn only then).
bool stderr_is_tty();

}  // namespace skillab::cli
