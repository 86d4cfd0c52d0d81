// `skillab settings SECTION [--reference]`: prints a pipeline section's settings as the code
// declares them (core/src/pipeline/settings.cpp): its configs/SECTION/default.yaml, or the markdown
// reference table of docs/settings.md.
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "skillab/pipeline/settings.hpp"

namespace {
struct SettingsOptions {
  std::string section;
  bool reference = false;
};

skillab::cli::Command reg("settings", 35, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub = app.add_subcommand(
      "settings",
      "Print a pipeline section's declared settings: the file configs/SECTION/default.yaml "
      "holds (their defaults, each with its meaning), or with --reference the markdown table of "
      "docs/settings.md");
  auto opts = std::make_shared<SettingsOptions>();
  sub->add_option("section", opts->section, "curiosity, skills, evaluation or output")
      ->required()
      ->check(CLI::IsMember(skillab::pipeline::declared_sections()));
  sub->add_flag("--reference", opts->reference,
                "Print the reference table (name, type, unit, default, allowed, meaning)");
  return [opts] {
    std::cout << (opts->reference ? skillab::pipeline::settings_reference(opts->section)
                                  : skillab::pipeline::default_yaml(opts->section));
    return 0;
  };
});
}  // namespace
