// Config composition: groups, defaults, and Hydra-style overrides.
#include "skillab/compose.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <optional>

#include "skillab/process.hpp"

#ifndef SKILLAB_INSTALL_CONFIG_DIR
#define SKILLAB_INSTALL_CONFIG_DIR "/usr/local/share/skillab/configs"
#endif
#ifndef SKILLAB_SOURCE_CONFIG_DIR
#define SKILLAB_SOURCE_CONFIG_DIR ""
#endif

namespace fs = std::filesystem;

namespace skillab {

namespace {

// The group of world files (configs/world/): rules for the plugins, shared by experiments.
constexpr const char* kWorldGroup = "world";

SourceLoc override_loc(const std::string& text) {
  SourceLoc l;
  l.override = text;
  return l;
}

bool valid_key_path(const std::string& p) {
  if (p.empty() || p.front() == '.' || p.back() == '.' || p.find("..") != std::string::npos)
    return false;
  return std::all_of(p.begin(), p.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
}

std::vector<std::string> split_path(const std::string& p) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = p.find('.', start);
    parts.push_back(p.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

// Group and choice names (configs/README.md): a letter, then letters, digits, '_' and '-'. So a
// name is one file name in one group folder, never a path that leaves it.
bool valid_group_name(const std::string& s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s.front()))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

void check_group_name(const std::string& what, const std::string& name, const SourceLoc& where) {
  if (!valid_group_name(name))
    throw ConfigError(where, "'" + name + "' is not a valid " + what +
                                 " name: names have letters, digits, '_' and '-', and start "
                                 "with a letter (see configs/README.md)");
}

std::vector<std::string> keys_of(const ConfigNode& n) {
  std::vector<std::string> k;
  if (n.is_map())
    for (const auto& e : n.entries()) k.push_back(e.key);
  return k;
}

}  // namespace

Override parse_override(const std::string& text) {
  Override o;
  o.text = text;
  std::string rest = text;
  if (rest.rfind("++", 0) == 0) {
    o.op = Override::Op::Upsert;
    rest = rest.substr(2);
  } else if (rest.rfind("+", 0) == 0) {
    o.op = Override::Op::Add;
    rest = rest.substr(1);
  } else if (rest.rfind("~", 0) == 0) {
    o.op = Override::Op::Delete;
    rest = rest.substr(1);
  }
  const std::size_t eq = rest.find('=');
  if (eq == std::string::npos) {
    if (o.op != Override::Op::Delete)
      throw ConfigError(override_loc(text),
                        "expected key=value (or +key=value to add, ~key to delete)");
    o.path = rest;
  } else {
    o.path = rest.substr(0, eq);
    o.value = rest.substr(eq + 1);
    o.has_value = true;
    if (o.op != Override::Op::Delete && o.value.empty())
      throw ConfigError(override_loc(text), "no value after '=' (write key=null for a null value)");
  }
  if (!valid_key_path(o.path))
    throw ConfigError(override_loc(text), "'" + o.path + "' is not a key path (a.b.c)");
  return o;
}

// The groups of the pipeline's own settings (configs/curiosity/, skills/, evaluation/, output/):
// picked like a plugin's group, but with no `plugin:` key.
static const std::vector<std::string>& setting_groups() {
  static const std::vector<std::string> s = {"curiosity", "skills", "evaluation", "output"};
  return s;
}

const std::vector<std::string>& plugin_sections() {
  static const std::vector<std::string> s = {"simulator", "renderer",  "roadmap",
                                             "encoder",   "clusterer", "learner"};
  return s;
}

std::vector<fs::path> config_search_dirs(const fs::path& config_file) {
  std::vector<fs::path> dirs;
  std::error_code ec;
  fs::path dir = fs::absolute(config_file, ec).parent_path();
  while (!dir.empty()) {
    dirs.push_back(dir);
    if (dir == dir.root_path()) break;
    dir = dir.parent_path();
  }
  if (const char* env = std::getenv("SKILLAB_CONFIG_PATH")) {
    std::string s = env;
    std::size_t start = 0;
    for (;;) {
      const std::size_t c = s.find(':', start);
      const std::string part =
          s.substr(start, c == std::string::npos ? std::string::npos : c - start);
      if (!part.empty()) dirs.emplace_back(part);
      if (c == std::string::npos) break;
      start = c + 1;
    }
  }
  if (*SKILLAB_SOURCE_CONFIG_DIR) dirs.emplace_back(SKILLAB_SOURCE_CONFIG_DIR);
  // The configs installed beside the core library (whatever prefix it was installed into), then
  // those of the prefix this build was configured for.
  if (const fs::path lib = core_library_dir(); !lib.empty())
    dirs.push_back(lib.parent_path() / "share" / "skillab" / "configs");
  dirs.emplace_back(SKILLAB_INSTALL_CONFIG_DIR);
  return dirs;
}

namespace {

// Finds <dir>/<group>/<choice>.yaml in the search dirs; lists the available choices on failure.
fs::path find_group_file(const std::vector<fs::path>& dirs, const std::string& group,
                         const std::string& choice, const SourceLoc& where) {
  std::vector<std::string> available;
  for (const auto& d : dirs) {
    const fs::path f = d / group / (choice + ".yaml");
    if (fs::is_regular_file(f)) return f;
    std::error_code ec;
    if (fs::is_directory(d / group, ec))
      for (const auto& e : fs::directory_iterator(d / group, ec))
        if (e.path().extension() == ".yaml") available.push_back(e.path().stem().string());
  }
  std::sort(available.begin(), available.end());
  available.erase(std::unique(available.begin(), available.end()), available.end());
  std::string msg = "no " + group + " config named '" + choice + "'";
  const std::string near = nearest_word(choice, available);
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  if (!available.empty()) {
    msg += "; available:";
    for (const auto& a : available) msg += " " + a;
  }
  throw ConfigError(where, msg);
}

// A world file (configs/world/<name>.yaml) holds plugin sections (the simulator's rules, the
// renderer's eyes) that several experiments share: each is merged under the experiment's own
// section of that name, so an experiment's values win, and over the plugin's group file.
void apply_world(ConfigNode& root, const fs::path& file) {
  ConfigNode world = ConfigNode::load_file(file.string());
  if (world.is_null()) return;
  if (!world.is_map())
    throw ConfigError(world.loc(),
                      "a world config must be a map of plugin sections, got " + world.type_name());
  const auto& kinds = plugin_sections();
  for (const auto& e : world.entries()) {
    if (std::find(kinds.begin(), kinds.end(), e.key) == kinds.end()) {
      std::string msg = "a world config holds plugin sections only, not '" + e.key + "'";
      const std::string near = nearest_word(e.key, kinds);
      if (!near.empty()) msg += " (did you mean '" + near + "'?)";
      throw ConfigError(world.key_loc(e.key), msg);
    }
    if (!e.value.is_map())
      throw ConfigError(e.value.loc(),
                        "world section '" + e.key + "' must be a map, got " + e.value.type_name());
    if (e.value.find("plugin"))
      throw ConfigError(e.value.find("plugin")->loc(),
                        "a world config does not choose plugins ('" + e.key +
                            ".plugin'): it sets rules for whichever is chosen (use 'when:')");
    // A scalar there is the group's choice, already taken: the world's section replaces it.
    const ConfigNode* local = root.find(e.key);
    if (local && local->is_sequence()) continue;  // reported where the section is read
    ConfigNode section = e.value;
    if (local && local->is_map()) section.merge(*local);
    const SourceLoc kl = root.find(e.key) ? root.key_loc(e.key) : world.key_loc(e.key);
    root.set(e.key, std::move(section), kl);
  }
}

// "'options' is a list of 3 items (indices 0 to 2)": a list at `path`, for messages.
std::string list_text(const std::string& path, std::size_t n) {
  if (n == 0) return "'" + path + "' is an empty list";
  return "'" + path + "' is a list of " + std::to_string(n) + (n == 1 ? " item" : " items") +
         " (indices 0 to " + std::to_string(n - 1) + ")";
}

// The index `part` names in `list` (at `path`), as OmegaConf reads `options.1.radius`: a decimal
// number from 0 to the list's length - 1. Anything else is a ConfigError at the override.
std::size_t list_index(const ConfigNode& list, const std::string& part, const std::string& path,
                       const SourceLoc& loc) {
  const std::size_t n = list.items().size();
  const bool digits = !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
  if (!digits) {
    const bool negative = part.size() > 1 && part.front() == '-' &&
                          std::all_of(part.begin() + 1, part.end(), [](char c) {
                            return std::isdigit(static_cast<unsigned char>(c));
                          });
    throw ConfigError(loc, list_text(path, n) + ": '" + part + "' is not an index" +
                               (negative ? " (negative indices are not supported)"
                                         : " (items are named by their index: " + path + ".0, " +
                                               path + ".1, ...)"));
  }
  // Compared as text (without leading zeros), so that a huge number is out of range, not an
  // overflow.
  const std::size_t z = part.find_first_not_of('0');
  const std::string index = z == std::string::npos ? "0" : part.substr(z);
  const std::string length = std::to_string(n);
  if (index.size() > length.size() || (index.size() == length.size() && index >= length))
    throw ConfigError(loc, list_text(path, n) + ": there is no item " + part);
  return static_cast<std::size_t>(std::stoull(index));
}

std::string joined(const std::string& walked, const std::string& part) {
  return walked.empty() ? part : walked + "." + part;
}

}  // namespace

// Applies overrides to an already composed tree.
static void apply_overrides(ConfigNode& root, const std::vector<Override>& overrides) {
  for (const auto& o : overrides) {
    const SourceLoc loc = override_loc(o.text);
    const std::vector<std::string> parts = split_path(o.path);
    const bool adds = o.op == Override::Op::Add || o.op == Override::Op::Upsert;
    ConfigNode* parent = &root;
    std::string walked;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      ConfigNode* next = nullptr;
      if (parent->is_sequence()) {
        next = &parent->items()[list_index(*parent, parts[i], walked, loc)];
      } else {
        next = parent->find(parts[i]);
        if (!next) {
          if (!adds) {
            const std::string near = nearest_word(parts[i], keys_of(*parent));
            throw ConfigError(loc, "no key '" + parts[i] + "'" +
                                       (walked.empty() ? "" : " in '" + walked + "'") +
                                       (near.empty() ? "" : " (did you mean '" + near + "'?)"));
          }
          next = &parent->set(parts[i], ConfigNode::map(loc), loc);
        }
      }
      if (next->is_scalar())
        throw ConfigError(loc, "'" + joined(walked, parts[i]) + "' is " + next->type_name() +
                                   ", not a map or a list");
      walked = joined(walked, parts[i]);
      parent = next;
    }
    const std::string& leaf = parts.back();
    if (parent->is_sequence()) {
      // An item of a list: it can be replaced (=, ++) or deleted (~), not added (+): the list's
      // length is the config's.
      auto& items = parent->items();
      const std::size_t k = list_index(*parent, leaf, walked, loc);
      switch (o.op) {
        case Override::Op::Add:
          throw ConfigError(loc, "item '" + o.path + "' already exists; write " + o.path +
                                     "=... to change it (or ++" + o.path + "=...)");
        case Override::Op::Set:
        case Override::Op::Upsert:
          items[k] = ConfigNode::parse_value(o.value, loc);
          break;
        case Override::Op::Delete:
          if (o.has_value && ConfigNode::parse_value(o.value, loc).to_yaml() != items[k].to_yaml())
            throw ConfigError(loc, "item '" + o.path + "' is not " + o.value + "; not deleted");
          items.erase(items.begin() + static_cast<std::ptrdiff_t>(k));
          break;
      }
      continue;
    }
    ConfigNode* existing = parent->find(leaf);
    switch (o.op) {
      case Override::Op::Set:
        if (!existing) {
          const std::string near = nearest_word(leaf, keys_of(*parent));
          throw ConfigError(
              loc, "no key '" + o.path + "' to override" +
                       (near.empty() ? ""
                                     : " (did you mean '" + (walked.empty() ? "" : walked + ".") +
                                           near + "'?)") +
                       "; write +" + o.path + "=... to add it");
        }
        *existing = ConfigNode::parse_value(o.value, loc);
        break;
      case Override::Op::Add:
        if (existing)
          throw ConfigError(loc, "key '" + o.path + "' already exists; write " + o.path +
                                     "=... to change it (or ++" + o.path + "=...)");
        parent->set(leaf, ConfigNode::parse_value(o.value, loc), loc);
        break;
      case Override::Op::Upsert:
        parent->set(leaf, ConfigNode::parse_value(o.value, loc), loc);
        break;
      case Override::Op::Delete:
        if (!existing) throw ConfigError(loc, "no key '" + o.path + "' to delete");
        if (o.has_value) {
          const ConfigNode want = ConfigNode::parse_value(o.value, loc);
          if (want.to_yaml() != existing->to_yaml())
            throw ConfigError(loc, "key '" + o.path + "' is not " + o.value + "; not deleted");
        }
        parent->erase(leaf);
        break;
    }
  }
}

// A plugin section's `when:` map holds values for particular plugins: `when.<plugin>` is merged
// into the section when that plugin is the one chosen, the others are dropped. So one experiment
// file can tune, say, the bullet simulator and still run with `simulator=grid`.
static void apply_when(ConfigNode& root, const std::string& group) {
  ConfigNode* section = root.find(group);
  if (!section || !section->is_map()) return;
  const ConfigNode* when = section->find("when");
  if (!when) return;
  if (!when->is_map())
    throw ConfigError(when->loc(), group + ".when must be a map of plugin name: values, got " +
                                       when->type_name());
  const ConfigNode* plugin = section->find("plugin");
  std::optional<ConfigNode> chosen;
  for (const auto& e : when->entries()) {
    if (!e.value.is_map())
      throw ConfigError(e.value.loc(), group + ".when." + e.key + " must be a map of " + group +
                                           " keys, got " + e.value.type_name());
    if (plugin && plugin->is_scalar() && e.key == plugin->text()) chosen = e.value;
  }
  section->erase("when");
  if (chosen) section->merge(*chosen);
}

ResolvedConfig resolve_config(const fs::path& file, const std::vector<std::string>& overrides) {
  ResolvedConfig out;
  out.source = file;
  out.overrides = overrides;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw ConfigError(SourceLoc{file.string(), 0, 0, ""}, "config file does not exist");
  ConfigNode root = ConfigNode::load_file(file.string());
  if (root.is_null()) root = ConfigNode::map(SourceLoc{file.string(), 1, 1, ""});
  if (!root.is_map())
    throw ConfigError(root.loc(),
                      "a config file must be a map of sections, got " + root.type_name());

  std::vector<Override> parsed;
  for (const auto& t : overrides) parsed.push_back(parse_override(t));

  // Group choices: `defaults: {simulator: bullet}`, a scalar `simulator: bullet`, or an override
  // `simulator=grid`.
  struct Choice {
    std::string group, name;
    SourceLoc where;
  };
  std::vector<Choice> choices;
  auto set_choice = [&](const std::string& g, const std::string& n, const SourceLoc& w) {
    check_group_name("config group", g, w);
    check_group_name(g + " config", n, w);
    for (auto& c : choices)
      if (c.group == g) {
        c.name = n;
        c.where = w;
        return;
      }
    choices.push_back({g, n, w});
  };
  if (const ConfigNode* defaults = root.find("defaults")) {
    if (!defaults->is_map())
      throw ConfigError(defaults->loc(), "'defaults' must be a map of group: choice");
    for (const auto& e : defaults->entries()) {
      if (!e.value.is_scalar())
        throw ConfigError(e.value.loc(), "defaults." + e.key + " must name a " + e.key + " config");
      set_choice(e.key, e.value.text(), e.value.loc());
    }
  }
  // The groups a scalar or a command-line `group=name` picks: the plugin kinds and the pipeline's
  // own settings sections.
  std::vector<std::string> groups = plugin_sections();
  groups.insert(groups.end(), setting_groups().begin(), setting_groups().end());
  groups.push_back(kWorldGroup);
  for (const auto& e : root.entries())
    if (std::find(groups.begin(), groups.end(), e.key) != groups.end() && e.value.is_scalar())
      set_choice(e.key, e.value.text(), e.value.loc());
  std::vector<Override> rest;
  for (const auto& o : parsed) {
    const bool is_group = o.path.find('.') == std::string::npos &&
                          std::find(groups.begin(), groups.end(), o.path) != groups.end();
    if (is_group && o.op != Override::Op::Delete) {
      const ConfigNode v = ConfigNode::parse_value(o.value, override_loc(o.text));
      if (v.is_scalar()) {
        set_choice(o.path, v.text(), override_loc(o.text));
        continue;
      }
    }
    rest.push_back(o);
  }

  const std::vector<fs::path> dirs = config_search_dirs(file);
  // The world group first: its sections lie under the experiment's own, above the plugin groups.
  for (const auto& c : choices)
    if (c.group == kWorldGroup) apply_world(root, find_group_file(dirs, c.group, c.name, c.where));
  if (root.find(kWorldGroup)) root.erase(kWorldGroup);
  for (const auto& c : choices) {
    if (c.group == kWorldGroup) continue;
    const fs::path gf = find_group_file(dirs, c.group, c.name, c.where);
    ConfigNode section = ConfigNode::load_file(gf.string());
    if (section.is_null()) section = ConfigNode::map(SourceLoc{gf.string(), 1, 1, ""});
    if (!section.is_map())
      throw ConfigError(section.loc(), "a " + c.group + " config must be a map");
    // A plugin group names its plugin; a group of the pipeline's own settings (curiosity, skills,
    // ...) has no plugin.
    const auto& kinds = plugin_sections();
    if (!section.find("plugin") && std::count(kinds.begin(), kinds.end(), c.group) > 0)
      section.set("plugin", ConfigNode::scalar(c.name, SourceLoc{gf.string(), 1, 1, ""}));
    const ConfigNode* local = root.find(c.group);
    if (local && local->is_map()) section.merge(*local);
    const SourceLoc kl = root.key_loc(c.group);
    root.set(c.group, std::move(section), kl);
  }
  root.erase("defaults");
  for (const auto& g : plugin_sections()) apply_when(root, g);
  // Relative plugin_paths are relative to the file that wrote them, so the resolved config (written
  // into a run directory) still finds them.
  if (ConfigNode* pp = root.find("plugin_paths"); pp && pp->is_sequence())
    for (auto& item : pp->items())
      if (item.is_scalar() && !item.loc().file.empty() && fs::path(item.text()).is_relative())
        item = ConfigNode::scalar(
            (fs::absolute(item.loc().file).parent_path() / item.text()).lexically_normal().string(),
            item.loc());
  if (!root.find("seed")) root.set("seed", ConfigNode::scalar("0"));
  if (!root.find("threads")) root.set("threads", ConfigNode::scalar("auto"));
  apply_overrides(root, rest);
  out.root = std::move(root);
  return out;
}

}  // namespace skillab
