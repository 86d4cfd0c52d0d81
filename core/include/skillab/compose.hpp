// Composing a run's configuration: an experiment file, the group files it names
// (`simulator: bullet` → configs/simulator/bullet.yaml), then command-line overrides in Hydra's
// syntax.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "skillab/config.hpp"
#include "skillab/export.hpp"

namespace skillab {

/// One command-line override.
///   a.b=v    set an existing key          +a.b=v   add a key that must not exist yet
///   ++a.b=v  set or add                   ~a.b     delete an existing key (~a.b=v: only if it is
///   v)
/// Values are YAML flow: 3, 0.5, true, word, "quoted", [1, 2], {k: v}.
struct Override {
  enum class Op { Set, Add, Upsert, Delete };
  Op op = Op::Set;
  std::string path;   ///< dotted key path; a list's items by index (options.1.radius), as OmegaConf
  std::string value;  ///< raw value text (empty for a plain delete)
  bool has_value = false;
  std::string text;  ///< the override as the user wrote it
};

/// Parses one override. Throws ConfigError (located at the override) on bad syntax.
SKILLAB_EXPORT Override parse_override(const std::string& text);

/// The plugin kinds' section names, which are also config groups.
SKILLAB_EXPORT const std::vector<std::string>& plugin_sections();

/// Where group files are looked up for a config file: each ancestor directory of the file, the
/// directories in SKILLAB_CONFIG_PATH, the source tree's configs/, the configs installed beside the
/// core library (<prefix>/share/skillab/configs for the prefix it is installed in) and those of the
/// prefix the build was configured for.
SKILLAB_EXPORT std::vector<std::filesystem::path> config_search_dirs(
    const std::filesystem::path& config_file);

/// The resolved, composed configuration of a run.
struct ResolvedConfig {
  ConfigNode root;               ///< fully composed; each plugin section is a map with `plugin:`
  std::filesystem::path source;  ///< the experiment file
  std::vector<std::string> overrides;  ///< as given, in order
};

/// Loads `file`, composes its groups, applies `overrides`. Throws ConfigError with the file, line
/// and column (or the override) of whatever is wrong. Does not validate plugin sections (plugins
/// do).
SKILLAB_EXPORT ResolvedConfig resolve_config(const std::filesystem::path& file,
                                             const std::vector<std::string>& overrides);

}  // namespace skillab
