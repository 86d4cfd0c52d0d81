// The plugin ABI: one exported extern "C" descriptor per shared object, and the macro that defines
// it.
//
//     class MyEncoder final : public skillab::Encoder { ... };
//     SKILLAB_PLUGIN(skillab::Encoder, "my_encoder", "1.0.0", MyEncoder)
//
// The macro exports `skillab_plugin_descriptor()`; everything else in the plugin should be hidden
// (skillab_add_plugin() builds with -fvisibility=hidden).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "skillab/config.hpp"
#include "skillab/export.hpp"

namespace skillab {

/// Plugin kinds. Numbers are part of the ABI: never reuse one.
enum class PluginKind : std::uint32_t {
  Simulator = 1,
  Renderer = 2,
  Encoder = 3,
  Clusterer = 4,
  Learner = 5,
  Roadmap = 6,
};
SKILLAB_EXPORT std::string_view kind_name(PluginKind k);  ///< "simulator", "renderer", ...
/// Parses "simulator" etc.; returns false for an unknown word.
SKILLAB_EXPORT bool parse_kind(std::string_view word, PluginKind& out);

inline constexpr std::uint32_t kPluginMagic = 0x534B4C42u;  // "SKLB"
/// Bumped whenever an interface or PluginArgs changes layout or meaning.
inline constexpr std::uint32_t kPluginAbiVersion = 3;

#define SKILLAB_STRINGIFY_(x) #x
#define SKILLAB_STRINGIFY(x) SKILLAB_STRINGIFY_(x)
/// What else fixes the layout of the objects a plugin shares with the core: Eigen's version and
/// alignment (which -march changes: a plugin built for SSE and a core built for AVX disagree on
/// the layout of fixed-size Eigen members and on the allocator) and the C++ library ABI. The loader
/// refuses a plugin whose signature differs from its own.
// clang-format off
inline constexpr const char* kBuildSignature =
    "eigen " SKILLAB_STRINGIFY(EIGEN_WORLD_VERSION) "." SKILLAB_STRINGIFY(EIGEN_MAJOR_VERSION)
    "." SKILLAB_STRINGIFY(EIGEN_MINOR_VERSION)
    ", align " SKILLAB_STRINGIFY(EIGEN_MAX_ALIGN_BYTES) "/" SKILLAB_STRINGIFY(EIGEN_MAX_STATIC_ALIGN_BYTES)
    ", cxx11-abi " SKILLAB_STRINGIFY(_GLIBCXX_USE_CXX11_ABI);
// clang-format on

/// What a plugin's constructor receives. Valid only during construction: copy what you keep.
struct PluginArgs {
  const ConfigNode* config = nullptr;  ///< the plugin's own section (a map; may be empty)
  std::string section;                 ///< the section's path in the run config ("encoder")
  std::uint64_t seed = 0;              ///< seed of this instance's random stream (already derived)
  std::filesystem::path cache_dir;     ///< where the plugin may cache expensive results
};

/// Maps an interface type to its kind; each interface header specialises it.
template <class Interface>
struct PluginKindOf;

}  // namespace skillab

extern "C" {
/// The descriptor every plugin exports (returned by its skillab_plugin_descriptor() function).
/// Layout is fixed by kPluginAbiVersion; `struct_size` guards it.
struct skillab_plugin {
  std::uint32_t magic;        ///< kPluginMagic
  std::uint32_t struct_size;  ///< sizeof(skillab_plugin)
  std::uint32_t abi_version;  ///< kPluginAbiVersion the plugin was built against
  std::uint32_t kind;         ///< a PluginKind
  const char* name;           ///< unique within its kind; [a-z0-9_]+
  const char* version;        ///< the plugin's own version string
  /// Creates an instance, returned as a pointer to the kind's interface. May throw ConfigError when
  /// the configuration is invalid, or any std::exception.
  void* (*create)(const skillab::PluginArgs* args);
  /// Destroys an instance returned by create.
  void (*destroy)(void* instance);
  /// skillab::kBuildSignature as the plugin was compiled (compared with the core's).
  const char* build;
};
}

/// Name of the exported descriptor function.
#define SKILLAB_PLUGIN_SYMBOL "skillab_plugin_descriptor"

#define SKILLAB_PLUGIN(Interface, NAME, VERSION, Impl)                       \
  extern "C" __attribute__((visibility("default"))) const skillab_plugin*    \
  skillab_plugin_descriptor() {                                              \
    static const skillab_plugin d{                                           \
        skillab::kPluginMagic,                                               \
        sizeof(skillab_plugin),                                              \
        skillab::kPluginAbiVersion,                                          \
        static_cast<std::uint32_t>(skillab::PluginKindOf<Interface>::value), \
        NAME,                                                                \
        VERSION,                                                             \
        [](const skillab::PluginArgs* a) -> void* {                          \
          Interface* p = new Impl(*a);                                       \
          return static_cast<void*>(p);                                      \
        },                                                                   \
        [](void* p) { delete static_cast<Interface*>(p); },                  \
        skillab::kBuildSignature};                                           \
    return &d;                                                               \
  }
