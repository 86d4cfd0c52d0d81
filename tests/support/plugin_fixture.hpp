// A plugin made from a YAML text, the way a run makes it, for the plugins' own tests.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <initializer_list>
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

/// An input row from a list of numbers.
inline Eigen::VectorXf floats(std::initializer_list<float> v) {
  Eigen::VectorXf x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (float f : v) x(i++) = f;
  return x;
}

/// Expects `make(yaml)` to throw a ConfigError whose message holds `where` (file:line:column).
template <class Make>
void expect_config_error(Make make, const std::string& yaml, const std::string& where) {
  try {
    make(yaml);
    ADD_FAILURE() << "no error for " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
  }
}

/// Expects `f()` to throw an E whose message holds `part` (a key, or what the error is about).
template <class E, class F>
void expect_throw_naming(F f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no exception (expected one naming '" << part << "')";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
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
