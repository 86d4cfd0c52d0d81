// A plugin made from a YAML text, the way a run makes it, for the plugins' own tests.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "skillab/config.hpp"
#include "skillab/loader.hpp"

namespace skillab::test {

/// One loader for the test program (the plugins' libraries stay loaded while it lives).
inline PluginLoader& plugin_loader() {
  static PluginLoader l;
  return l;
}

/// Plugin `name` of interface I from `yaml` as its section `section` ("test.yaml" in messages;
/// "" is an empty section).
template <class I>
std::shared_ptr<I> make_plugin(const std::string& name, const std::string& yaml,
                               const std::string& section, std::uint64_t seed = 1) {
  const ConfigNode cfg = ConfigNode::parse(yaml.empty() ? std::string("{}") : yaml, "test.yaml");
  PluginArgs args;
  args.config = &cfg;
  args.section = section;
  args.seed = seed;
  return plugin_loader().create<I>(name, args);
}

/// Overwrites the little-endian 64-bit word at byte `at` of a saved state with `value`: a corrupt
/// field, for the tests of a plugin's state reader.
inline void patch_u64(std::string& state, std::size_t at, std::uint64_t value) {
  for (int i = 0; i < 8; ++i) state[at + i] = static_cast<char>((value >> (8 * i)) & 0xff);
}

/// The byte after a state's header (its tag's length, the tag, the version): where the plugin's own
/// fields begin.
inline std::size_t after_header(const std::string& state) {
  std::uint64_t tag = 0;
  for (int i = 0; i < 8; ++i) tag |= std::uint64_t(static_cast<unsigned char>(state[i])) << (8 * i);
  return 8 + tag + 8;
}

}  // namespace skillab::test
