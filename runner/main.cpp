// skillab: the command-line program. Subcommands register themselves (command.hpp); this file
// parses the command line and turns exceptions into the documented exit codes:
//   0 success, 2 bad usage or config, 3 plugin load failure, 1 anything else.
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <iostream>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "command.hpp"
#include "skillab/config.hpp"
#include "skillab/loader.hpp"

namespace skillab::cli {

std::vector<Registered>& registry() {
  static std::vector<Registered> r;
  return r;
}

Command::Command(std::string name, int order, Setup setup) {
  registry().push_back({std::move(name), order, std::move(setup)});
}

bool stderr_is_tty() { return ::isatty(STDERR_FILENO) == 1; }

}  // namespace skillab::cli

int main(int argc, char** argv) {
  using namespace skillab;
  // A file size limit (ulimit -f) makes a write fail with EFBIG, reported with the file's name,
  // instead of killing the program without a word.
  std::signal(SIGXFSZ, SIG_IGN);
  auto logger = spdlog::stderr_color_mt("skillab");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S] [%^%l%$] %v");

  CLI::App app{
      "skillab: a humanoid robot learns skills from raw pixels, driven by curiosity.\n"
      "Exit codes: 0 success, 2 bad usage or config, 3 plugin load failure, 1 other errors."};
  app.set_version_flag("--version", std::string("skillab ") + SKILLAB_VERSION);
  app.require_subcommand(1);
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "Log debug messages");
  app.add_flag("-q,--quiet", quiet, "Log only warnings and errors");

  auto& reg = cli::registry();
  std::stable_sort(reg.begin(), reg.end(), [](const cli::Registered& a, const cli::Registered& b) {
    return a.order < b.order;
  });
  std::vector<std::pair<CLI::App*, cli::Handler>> handlers;
  for (auto& r : reg) {
    const std::size_t before = app.get_subcommands({}).size();
    cli::Handler h = r.setup(app);
    const auto subs = app.get_subcommands({});
    if (subs.size() > before) handlers.emplace_back(subs.back(), std::move(h));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  spdlog::set_level(verbose ? spdlog::level::debug
                            : (quiet ? spdlog::level::warn : spdlog::level::info));

  try {
    for (auto& [sub, handler] : handlers)
      if (sub->parsed()) return handler();
    return 0;
  } catch (const cli::UsageError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const ConfigError& e) {
    spdlog::error("invalid config: {}", e.what());
    return 2;
  } catch (const PluginError& e) {
    spdlog::error("plugin load failure ({}): {}", plugin_error_name(e.kind()), e.what());
    return 3;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
