// Components: makes plugin instances for the sections of a resolved run config.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "skillab/config.hpp"
#include "skillab/export.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace skillab {

class Encoder;

/// The key of the encoder section that holds a residual module's changes to it.
inline constexpr const char* kResidualKey = "residual";

class SKILLAB_EXPORT Components {
 public:
  /// `root` is a resolved config (see compose.hpp); it must outlive this object. Reads
  /// `plugin_paths`. Throws ConfigError if plugin_paths is malformed.
  Components(const ConfigNode& root, std::uint64_t seed, std::filesystem::path cache_dir);

  /// A fresh instance of the plugin named in the interface's section, validated against the
  /// section. `stream` names the instance's random stream (seed = derive_seed(run seed,
  /// section/stream)), so two modules of one run get different but reproducible streams. Throws
  /// ConfigError (section missing or invalid) or PluginError.
  template <class Interface>
  std::shared_ptr<Interface> make(const std::string& stream = "main") {
    return std::static_pointer_cast<Interface>(make_raw(PluginKindOf<Interface>::value, stream));
  }
  std::shared_ptr<void> make_raw(PluginKind kind, const std::string& stream);
  /// The encoder of a residual module (ResidualEncoder's inner encoder, residual_encoder.hpp): the
  /// encoder section with its `residual:` map merged over it (key by key, maps recursively), or
  /// the section as it is without one. A residual module learns a refinement of what the frozen
  /// modules say, and may need more of the frame than they did (more whitening dimensions).
  /// Throws ConfigError as make() does, naming `encoder.residual`.
  std::shared_ptr<Encoder> make_residual_encoder(const std::string& stream);
  /// Whether the encoder section has a `residual:` map.
  bool has_residual_encoder() const;

  /// Whether the config has a section for `kind`.
  bool has(PluginKind kind) const;
  /// The plugin name of a section; throws ConfigError if the section is missing or has no
  /// `plugin:`.
  std::string plugin_name(PluginKind kind) const;

  PluginLoader& loader() { return *loader_; }
  std::uint64_t seed() const { return seed_; }
  const std::filesystem::path& cache_dir() const { return cache_dir_; }
  const ConfigNode& root() const { return root_; }

 private:
  /// The section of `kind` as a plugin reads it: for the encoder without its `residual:` map, or
  /// (residual) with that map merged over it.
  ConfigNode section_of(PluginKind kind, bool residual) const;
  std::shared_ptr<void> make_from(PluginKind kind, const std::string& stream, bool residual);

  const ConfigNode& root_;
  std::uint64_t seed_;
  std::filesystem::path cache_dir_;
  std::unique_ptr<PluginLoader> loader_;
};

/// Where plugins cache expensive results (roadmaps): $SKILLAB_CACHE_DIR, else
/// $XDG_CACHE_HOME/skillab, else ~/.cache/skillab, else <tmp>/skillab-cache.
SKILLAB_EXPORT std::filesystem::path default_cache_dir();

/// The run seed of a resolved config (`seed:`, a non-negative integer). Throws ConfigError.
SKILLAB_EXPORT std::uint64_t config_seed(const ConfigNode& root);

}  // namespace skillab
