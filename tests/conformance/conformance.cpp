// The conformance suites' shared helpers (see conformance.hpp).
#include "conformance.hpp"

#include <filesystem>
#include <stdexcept>

namespace skillab::conformance {

ConfigNode group_section(const std::string& file, const std::string& name) {
  ConfigNode cfg = ConfigNode::load_file(file);
  if (!cfg.is_map()) throw std::runtime_error(file + ": the group file is not a map");
  const ConfigNode* plugin = cfg.find("plugin");
  if (plugin == nullptr) throw std::runtime_error(file + ": the group file has no `plugin:` key");
  if (plugin->as_string() != name)
    throw std::runtime_error(file + ": the group file names plugin `" + plugin->as_string() +
                             "`, not `" + name + "`");
  cfg.erase("plugin");
  return cfg;
}

ConfigNode section_for(const Subject& s) {
  if (!std::filesystem::exists(s.group_file)) return ConfigNode::map();
  return group_section(s.group_file, s.name);
}

std::string group_file_of(const std::string& kind, const std::string& name) {
  return std::string(SKILLAB_CONFORMANCE_CONFIG_DIR) + "/" + kind + "/" + name + ".yaml";
}

std::vector<std::string> keys_of(const ConfigNode& section) {
  std::vector<std::string> keys;
  for (const auto& e : section.entries()) keys.push_back(e.key);
  return keys;
}

ConfigNode with_extra_key(const ConfigNode& section, const std::string& key) {
  ConfigNode out = section;
  if (out.is_null()) out = ConfigNode::map();
  out.set(key, ConfigNode::scalar("1"));
  return out;
}

ConfigNode only_key(const ConfigNode& section, const std::string& key) {
  ConfigNode out = ConfigNode::map();
  out.set(key, *section.find(key));
  return out;
}

}  // namespace skillab::conformance
