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

bool Components::has_residual_encoder() const {
  const ConfigNode* s = root_.find(kind_name(PluginKind::Encoder));
  return s && s->is_map() && s->find(kResidualKey) && !s->find(kResidualKey)->is_null();
}

ConfigNode Components::section_of(PluginKind kind, bool residual) const {
  const std::string name(kind_name(kind));
  const ConfigNode* found = root_.find(name);
  ConfigNode s = found ? *found : ConfigNode();
  if (kind != PluginKind::Encoder || !s.is_map()) return s;
  const ConfigNode* over = s.find(kResidualKey);
  if (!over || over->is_null()) {
    s.erase(kResidualKey);
    return s;
  }
  const std::string path = name + "." + kResidualKey;
  if (!over->is_map())
    throw ConfigError(over->loc(), path +
                                       " must be a map of the encoder's settings that a residual "
                                       "module changes (e.g. {max_whitening_dim: 20}), got " +
                                       over->type_name());
  if (over->find("plugin"))
    throw ConfigError(over->find("plugin")->loc(),
                      path +
                          ".plugin: a residual module uses the encoder's plugin; change its "
                          "settings only");
  const ConfigNode changes = *over;
  s.erase(kResidualKey);
  if (residual) s.merge(changes);
  return s;
}

std::string Components::plugin_name(PluginKind kind) const {
  const std::string section(kind_name(kind));
  const ConfigNode* found = root_.find(section);
  const ConfigNode stripped = section_of(kind, false);
  const ConfigNode* s = found ? &stripped : nullptr;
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

std::shared_ptr<void> Components::make_raw(PluginKind kind, const std::string& stream) {
  return make_from(kind, stream, false);
}

std::shared_ptr<Encoder> Components::make_residual_encoder(const std::string& stream) {
  return std::static_pointer_cast<Encoder>(make_from(PluginKind::Encoder, stream, true));
}

std::shared_ptr<void> Components::make_from(PluginKind kind, const std::string& stream,
                                            bool residual) {
  const std::string name = plugin_name(kind);  // checks the section
  const ConfigNode full = section_of(kind, residual);
  PluginArgs args;
  args.section = std::string(kind_name(kind));
  // A residual module's settings are read, and their errors named, under encoder.residual.
  const std::string where =
      residual && has_residual_encoder() ? args.section + "." + kResidualKey : args.section;
  args.seed = derive_seed(seed_, args.section + "/" + stream);
  args.cache_dir = cache_dir_;
  if (kind == PluginKind::Encoder && is_encoder_chain(full)) {
    // Built by the kernel: the stages are plugins. The void pointer points at the Encoder base.
    std::shared_ptr<Encoder> chain =
        make_encoder_chain(full, where, *loader_, args.seed, cache_dir_);
    return std::static_pointer_cast<void>(chain);
  }
  // The section without its `plugin` key, as the plugin receives it.
  ConfigNode section = full;
  section.erase("plugin");
  args.config = &section;
  args.section = where;
  return loader_->create_raw(kind, name, args);
}

}  // namespace skillab
