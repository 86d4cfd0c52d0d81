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

}  // namespace skillab::test
