// `skillab validate CONFIG [overrides]`: checks a config without running it.
#include <iostream>

#include "command.hpp"
#include "config_args.hpp"
#include "skillab/pipeline/experiment.hpp"

namespace {
skillab::cli::Command reg("validate", 20, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub = app.add_subcommand("validate",
                                 "Check a config without running it: unknown keys, types and "
                                 "ranges of every section, and that "
                                 "every plugin loads and accepts its section. Exit 0 if valid, 2 "
                                 "if not, 3 if a plugin fails to load");
  auto args = std::make_shared<skillab::cli::ConfigArgs>();
  args->add_to(sub);
  return [args] {
    const auto resolved = args->resolve();
    skillab::validate_experiment(resolved, /*complete=*/false);
    const auto missing = skillab::missing_sections(resolved);
    std::cout << args->config << ": valid";
    if (!missing.empty()) {
      std::cout << " (partial: no";
      for (const auto& m : missing) std::cout << " " << m;
      std::cout << " section; usable by apply/solve/render, not by run)";
    }
    std::cout << "\n";
    return 0;
  };
});
}  // namespace
