// Finds plugin shared objects, checks their descriptors, and creates instances that keep their
// library loaded for as long as they live.
#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "skillab/export.hpp"
#include "skillab/plugin.hpp"

namespace skillab {

/// Why a plugin could not be loaded or created. Each has its own message.
enum class PluginErrorKind {
  NotFound,            ///< no file for (kind, name) in any search path
  MissingPath,         ///< an explicit path that does not exist
  NotSharedObject,     ///< dlopen refused the file
  NoDescriptor,        ///< the file exports no skillab_plugin_descriptor
  BadMagic,            ///< descriptor magic is wrong
  BadStructSize,       ///< descriptor struct_size differs from ours
  AbiMismatch,         ///< built against another kPluginAbiVersion
  BuildMismatch,       ///< built with another kBuildSignature (Eigen, -march, C++ ABI)
  WrongKind,           ///< descriptor kind differs from the requested kind
  BadDescriptor,       ///< empty name or version, null create/destroy
  Conflict,            ///< two different plugins claim the same (kind, name)
  CreateReturnedNull,  ///< create() returned nullptr
  CreateFailed,        ///< create() threw something other than ConfigError
};
SKILLAB_EXPORT std::string_view plugin_error_name(PluginErrorKind k);

class SKILLAB_EXPORT PluginError : public std::runtime_error {
 public:
  PluginError(PluginErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  PluginErrorKind kind() const { return kind_; }

 private:
  PluginErrorKind kind_;
};

/// A plugin found on disk.
struct PluginInfo {
  PluginKind kind{};
  std::string name;
  std::string version;
  std::filesystem::path path;
};

/// A candidate file that was not accepted, and why.
struct RejectedPlugin {
  std::filesystem::path path;
  std::string reason;
};

class SKILLAB_EXPORT PluginLoader {
 public:
  /// `config_paths`: the config's plugin_paths, searched after SKILLAB_PLUGIN_PATH and before the
  /// build tree (<exe>/../lib/skillab/plugins) and the install prefix.
  explicit PluginLoader(std::vector<std::filesystem::path> config_paths = {});
  ~PluginLoader();
  PluginLoader(const PluginLoader&) = delete;
  PluginLoader& operator=(const PluginLoader&) = delete;

  /// The directories searched, in order (existing or not).
  const std::vector<std::filesystem::path>& search_paths() const { return paths_; }

  /// Looks at every skillab_*.so in the search paths. Identical duplicates (same kind, name,
  /// version) keep the first; a conflicting one is recorded as rejected. Never throws for a bad
  /// file.
  void scan();
  const std::vector<PluginInfo>& found() const { return found_; }
  const std::vector<RejectedPlugin>& rejected() const { return rejected_; }

  /// Creates an instance of plugin `name` (or a path to a .so) of the interface's kind.
  /// Throws PluginError, or ConfigError when the plugin rejects its configuration.
  template <class Interface>
  std::shared_ptr<Interface> create(const std::string& name, const PluginArgs& args) {
    return std::static_pointer_cast<Interface>(
        create_raw(PluginKindOf<Interface>::value, name, args));
  }

  /// Checks that plugin `name` of `kind` can be loaded and returns where it lives (no instance
  /// made).
  PluginInfo resolve(PluginKind kind, const std::string& name);

  /// Untyped creation; the pointer is the kind's interface type.
  std::shared_ptr<void> create_raw(PluginKind kind, const std::string& name,
                                   const PluginArgs& args);

 private:
  struct Library;
  std::shared_ptr<Library> open(PluginKind kind, const std::string& name);
  std::string context(PluginKind kind, const std::string& name,
                      const std::filesystem::path& resolved) const;

  std::vector<std::filesystem::path> paths_;
  std::vector<PluginInfo> found_;
  std::vector<RejectedPlugin> rejected_;
  std::vector<std::shared_ptr<Library>> cache_;
};

}  // namespace skillab
