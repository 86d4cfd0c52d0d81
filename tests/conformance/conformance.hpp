// The conformance suites' shared part: which plugin a suite runs on (from the compile definitions
// skillab_add_conformance_test() sets), its group file, and creating plugins through the real
// loader.
//
// One test executable per plugin: <kind>_conformance.cpp is compiled with
//   SKILLAB_CONFORMANCE_ID          the plugin's name as a token (names the instantiation)
//   SKILLAB_CONFORMANCE_NAME        the plugin's name, "incsfa"
//   SKILLAB_CONFORMANCE_GROUP_FILE  configs/<kind>/<name>.yaml
//   SKILLAB_CONFORMANCE_SEEDED      1 when the plugin draws from its seed (a different seed must
//                                   change its output), 0 when it is deterministic
//   SKILLAB_CONFORMANCE_SIMULATOR / _RENDERER / _ROADMAP   the partner plugins some kinds need ("")
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/plugin.hpp"

#ifndef SKILLAB_CONFORMANCE_SIMULATOR
#define SKILLAB_CONFORMANCE_SIMULATOR ""
#endif
#ifndef SKILLAB_CONFORMANCE_RENDERER
#define SKILLAB_CONFORMANCE_RENDERER ""
#endif
#ifndef SKILLAB_CONFORMANCE_ROADMAP
#define SKILLAB_CONFORMANCE_ROADMAP ""
#endif
#ifndef SKILLAB_CONFORMANCE_SEEDED
#define SKILLAB_CONFORMANCE_SEEDED 0
#endif

namespace skillab::conformance {

/// The plugin under test and the partners its kind needs.
struct Subject {
  std::string name;        ///< the plugin's name
  std::string group_file;  ///< configs/<kind>/<name>.yaml
  bool seeded = false;     ///< a different seed must change the output
  std::string simulator;   ///< roadmap: the simulator whose chain it is for
  std::string renderer;    ///< simulator: the renderer that draws its scenes
  std::string roadmap;     ///< simulator: the roadmap plugin for its chain
  friend void PrintTo(const Subject& s, std::ostream* os) { *os << s.name; }
};

#ifdef SKILLAB_CONFORMANCE_NAME
/// The subject this executable was compiled for (only in a kind's suite: the shared helpers in
/// conformance.cpp are compiled once, for every plugin).
inline Subject subject() {
  return {SKILLAB_CONFORMANCE_NAME,        SKILLAB_CONFORMANCE_GROUP_FILE,
          SKILLAB_CONFORMANCE_SEEDED != 0, SKILLAB_CONFORMANCE_SIMULATOR,
          SKILLAB_CONFORMANCE_RENDERER,    SKILLAB_CONFORMANCE_ROADMAP};
}
#endif

/// One loader for the whole test program (plugins stay loaded).
inline PluginLoader& loader() {
  static PluginLoader l;
  return l;
}

/// The group file's section: the file without its `plugin:` key. Fails the test (throws) when the
/// file does not name `name` as its plugin.
ConfigNode group_section(const std::string& file, const std::string& name);

/// The section the behaviour tests create the plugin from: the group file's, or an empty section
/// (all defaults) when the plugin has no group file (GroupFileCreatesThePlugin fails for that).
ConfigNode section_for(const Subject& s);

/// The group file of `kind`/`name` in the source tree's configs/ (for partner plugins).
std::string group_file_of(const std::string& kind, const std::string& name);

/// Creates plugin `name` of `Interface` from `section` with `seed`.
template <class Interface>
std::shared_ptr<Interface> make(const std::string& name, const ConfigNode& section,
                                std::uint64_t seed, const std::string& section_path) {
  PluginArgs args;
  args.config = &section;
  args.section = section_path;
  args.seed = seed;
  return loader().create<Interface>(name, args);
}

/// The top-level keys of a map section.
std::vector<std::string> keys_of(const ConfigNode& section);

/// `section` with one more key, `key: 1`.
ConfigNode with_extra_key(const ConfigNode& section, const std::string& key);

/// `section` reduced to the single key `key` (with its value).
ConfigNode only_key(const ConfigNode& section, const std::string& key);

/// The key name the unknown-key tests add; no plugin has it.
inline constexpr const char* kUnknownKey = "no_such_parameter_xyz";

/// The group file creates the plugin, and every key in it is accepted on its own too (a key that
/// only passes beside others, or that the plugin does not read, fails).
template <class Interface>
void expect_group_file_valid(const Subject& s, const std::string& section_path) {
  ASSERT_TRUE(std::filesystem::exists(s.group_file))
      << s.name << " has no group file " << s.group_file;
  const ConfigNode section = group_section(s.group_file, s.name);
  EXPECT_NE(make<Interface>(s.name, section, 1, section_path), nullptr);
  for (const std::string& key : keys_of(section)) {
    SCOPED_TRACE("group file key `" + key + "` alone");
    EXPECT_NO_THROW(make<Interface>(s.name, only_key(section, key), 1, section_path));
  }
}

/// An unknown key, beside the group file's keys or alone, and a misspelt real key, are each a
/// ConfigError whose message names the key.
template <class Interface>
void expect_unknown_keys_rejected(const Subject& s, const std::string& section_path) {
  const ConfigNode section = section_for(s);
  std::vector<std::pair<std::string, ConfigNode>> bad = {
      {kUnknownKey, with_extra_key(section, kUnknownKey)},
      {kUnknownKey, with_extra_key(ConfigNode::map(), kUnknownKey)}};
  const std::vector<std::string> keys = keys_of(section);
  if (!keys.empty())
    bad.emplace_back(keys.front() + "x", with_extra_key(section, keys.front() + "x"));
  for (const auto& [key, cfg] : bad) {
    SCOPED_TRACE("key `" + key + "`");
    try {
      make<Interface>(s.name, cfg, 1, section_path);
      ADD_FAILURE() << "the unknown key `" << key << "` was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

}  // namespace skillab::conformance
