// Components: plugin sections of a run config → validated plugin instances.
#include "skillab/components.hpp"

#include <cstdlib>
#include <limits>

#include "skillab/encoder_chain.hpp"

namespace skillab {

namespace {
std::vector<std::filesystem::path> read_plugin_paths(const ConfigNode& root) {
  std::vector<std::filesystem::path> out;
  const ConfigNode* p = root.find("plugin_paths");
  if (!p || p->is_null()) return out;
  if (p->is_scalar()) {
    out.emplace_back(p->text());
    return out;
  }
  if (!p->is_sequence()) throw ConfigError(p->loc(), "plugin_paths must be a list of directories");
  for (const auto& item : p->items()) {
    if (!item.is_scalar()) throw ConfigError(item.loc(), "plugin_paths entries must be paths");
    out.emplace_back(item.text());
  }
  return out;
}
}  // namespace

std::filesystem::path default_cache_dir() {
  namespace fs = std::filesystem;
  if (const char* d = std::getenv("SKILLAB_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return fs::path(d) / "skillab";
  if (const char* d = std::getenv("HOME"); d && *d) return fs::path(d) / ".cache" / "skillab";
  return fs::temp_directory_path() / "skillab-cache";
}

std::uint64_t config_seed(const ConfigNode& root) {
  const ConfigNode* s = root.find("seed");
  if (!s || s->is_null()) return 0;
  const std::string range =
      "a seed is an integer from 0 to " + std::to_string(std::numeric_limits<std::int64_t>::max());
  if (!s->is_scalar() || s->quoted())
    throw ConfigError(s->loc(), "expected a seed, got " + s->type_name() + "; " + range);
  std::int64_t v = -1;
  try {
    v = s->as_int();
  } catch (const ConfigError&) {
    throw ConfigError(s->loc(), "seed '" + s->text() + "' is not valid: " + range);
  }
  if (v < 0) throw ConfigError(s->loc(), "seed '" + s->text() + "' is not valid: " + range);
  return static_cast<std::uint64_t>(v);
}

Components::Components(const ConfigNode& root, std::uint64_t seed, std::filesystem::path cache_dir)
    : root_(root),
      seed_(seed),
      cache_dir_(std::move(cache_dir)),
      loader_(std::make_unique<PluginLoader>(read_plugin_paths(root))) {}

bool Components::has(PluginKind kind) const {
  const ConfigNode* s = root_.find(kind_name(kind));
  return s && !s->is_null();
}

std::string Components::plugin_name(PluginKind kind) const {
  const std::string section(kind_name(kind));
  const ConfigNode* s = root_.find(section);
  if (!s || s->is_null())
    throw ConfigError(root_.loc(), "the config has no '" + section + "' section (add e.g. '" +
                                       section + ": <name>')");
  if (!s->is_map())
    throw ConfigError(s->loc(), "section '" + section + "' must be a map, got " + s->type_name());
  const ConfigNode* p = s->find("plugin");
  if (!p || !p->is_scalar())
    throw ConfigError(s->loc(), "section '" + section + "' has no 'plugin:' naming its plugin");
  // An encoder chain is named by its stages: "chain(histogram,incsfa)".
  if (kind == PluginKind::Encoder && is_encoder_chain(*s)) return encoder_chain_name(*s, section);
  return p->text();
}

// The section without its `plugin` key, as the plugin receives it.
static ConfigNode plugin_section(const Components& c, PluginKind kind) {
  c.plugin_name(kind);  // checks the section
  ConfigNode s = *c.root().find(kind_name(kind));
  s.erase("plugin");
  return s;
}

std::shared_ptr<void> Components::make_raw(PluginKind kind, const std::string& stream) {
  const std::string name = plugin_name(kind);
  const ConfigNode section = plugin_section(*this, kind);
  PluginArgs args;
  args.config = &section;
  args.section = std::string(kind_name(kind));
  args.seed = derive_seed(seed_, args.section + "/" + stream);
  args.cache_dir = cache_dir_;
  if (kind == PluginKind::Encoder && is_encoder_chain(*root_.find(args.section))) {
    // Built by the kernel: the stages are plugins. The void pointer points at the Encoder base.
    std::shared_ptr<Encoder> chain = make_encoder_chain(*root_.find(args.section), args.section,
                                                        *loader_, args.seed, cache_dir_);
    return std::static_pointer_cast<void>(chain);
  }
  return loader_->create_raw(kind, name, args);
}

}  // namespace skillab
