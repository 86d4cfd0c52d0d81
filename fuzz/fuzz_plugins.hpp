// What fuzz_state and fuzz_apply share: the encoder and clusterer sections they may use, each the
// shipped group file configs/<kind>/<name>.yaml (so that a state written by a run with the default
// settings loads), and a Components that makes their plugins through the real loader.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "skillab/components.hpp"
#include "skillab/config.hpp"

namespace skillab::fuzz {

/// The group files the targets may name ("encoder/incsfa"); nothing else is read.
inline constexpr std::array<std::string_view, 8> kGroups = {
    "encoder/incsfa",          "encoder/batch_sfa",        "encoder/histogram",
    "encoder/kurtosis_select", "encoder/histogram_incsfa", "encoder/histogram_incsfa3_kurtosis",
    "clusterer/roc",           "clusterer/online_kmeans"};

inline bool known_group(std::string_view g) {
  for (auto k : kGroups)
    if (k == g) return true;
  return false;
}

/// A run config holding `seed: 1` and, for each of `groups` that is known, its section (an
/// unknown one is left out).
inline ConfigNode config_of(std::initializer_list<std::string_view> groups) {
  ConfigNode root = ConfigNode::map();
  root.set("seed", ConfigNode::scalar("1"));
  for (auto g : groups) {
    if (!known_group(g)) continue;
    const std::string group(g);
    const std::string kind = group.substr(0, group.find('/'));
    root.set(kind, ConfigNode::load_file(std::string(FUZZ_CONFIG_DIR) + "/" + group + ".yaml"));
  }
  return root;
}

/// A config and the Components that makes its plugins, kept for the process's life (a fresh
/// loader per input would list the plugin directories each time).
struct Made {
  ConfigNode root;
  std::unique_ptr<Components> comps;
};

/// The cached Made for the config of `groups` (config_of), keyed by `key`.
inline Components& components_for(const std::string& key,
                                  std::initializer_list<std::string_view> groups) {
  static std::map<std::string, std::unique_ptr<Made>> cache;
  auto& m = cache[key];
  if (!m) {
    m = std::make_unique<Made>();
    m->root = config_of(groups);
    m->comps = std::make_unique<Components>(m->root, 1, scratch_dir() / "cache");
  }
  return *m->comps;
}

}  // namespace skillab::fuzz
