// `skillab plugins`: every plugin found (kind, name, version, path) and why any candidate was
// rejected.
#include <iostream>

#include <fmt/format.h>

#include "command.hpp"
#include "skillab/compose.hpp"
#include "skillab/loader.hpp"

namespace {
skillab::cli::Command reg("plugins", 40, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub = app.add_subcommand(
      "plugins",
      "List the plugins found in the search paths (SKILLAB_PLUGIN_PATH, --path, the build "
      "tree, the install prefix) and why any candidate file was rejected");
  auto paths = std::make_shared<std::vector<std::string>>();
  sub->add_option("--path", *paths, "Extra plugin directory (as a config's plugin_paths)");
  return [paths] {
    std::vector<std::filesystem::path> extra(paths->begin(), paths->end());
    skillab::PluginLoader loader(extra);
    loader.scan();
    std::cout << "search paths:\n";
    for (const auto& p : loader.search_paths())
      std::cout << "  " << p.string() << (std::filesystem::is_directory(p) ? "" : "  (missing)")
                << "\n";
    std::cout << fmt::format("\n{:<10} {:<16} {:<9} {}\n", "KIND", "NAME", "VERSION", "PATH");
    for (const auto& f : loader.found())
      std::cout << fmt::format("{:<10} {:<16} {:<9} {}\n", skillab::kind_name(f.kind), f.name,
                               f.version, f.path.string());
    if (loader.found().empty()) std::cout << "(no plugins found)\n";
    if (!loader.rejected().empty()) {
      std::cout << "\nrejected:\n";
      for (const auto& r : loader.rejected())
        std::cout << "  " << r.path.string() << ": " << r.reason << "\n";
    }
    return 0;
  };
});
}  // namespace
