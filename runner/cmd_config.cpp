// `skillab config CONFIG [overrides]`: prints the resolved YAML that `run` would use.
#include <iostream>

#include "command.hpp"
#include "config_args.hpp"

namespace {
skillab::cli::Command reg("config", 30, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub = app.add_subcommand("config",
                                 "Print the resolved configuration (groups composed, "
                                 "overrides applied) that `run` would use");
  auto args = std::make_shared<skillab::cli::ConfigArgs>();
  args->add_to(sub);
  return [args] {
    std::cout << args->resolve().root.to_yaml();
    return 0;
  };
});
}  // namespace
