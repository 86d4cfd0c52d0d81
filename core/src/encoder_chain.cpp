// Encoder chains: see encoder_chain.hpp.
#include "skillab/encoder_chain.hpp"

#include <algorithm>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "skillab/io.hpp"
#include "skillab/rng.hpp"

namespace skillab {

namespace {

constexpr const char* kChainMagic = "skillab-encoder-chain";
constexpr int kChainVersion = 1;

struct StageSpec {
  std::string name, plugin, path;
  ConfigNode section;  // without `plugin`
};

bool valid_plugin_word(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::vector<StageSpec> parse_stages(const ConfigNode& section, const std::string& path) {
  if (!section.is_map())
    throw ConfigError(section.loc(), path + " must be a map, got " + section.type_name());
  ConfigReader r(section, path);
  r.allow("plugin");
  const ConfigNode* list = r.child("stages");
  if (!list)
    throw ConfigError(section.loc(), path +
                                         ": a chain needs 'stages:', the list of its stages in " +
                                         "order (e.g. stages: [histogram, incsfa])");
  if (!list->is_sequence() || list->items().empty())
    throw ConfigError(list->loc(), path + ".stages must be a non-empty list of stages (plugin " +
                                       "names, or maps with a 'plugin:' key), got " +
                                       (list->is_sequence() ? "an empty list" : list->type_name()));
  std::vector<StageSpec> out;
  std::vector<std::string> named;
  for (std::size_t i = 0; i < list->items().size(); ++i) {
    const ConfigNode& item = list->items()[i];
    StageSpec s;
    if (item.is_scalar()) {
      s.name = item.text();
      if (s.name == "plugin" || s.name == "stages" || s.name == "when")
        throw ConfigError(item.loc(),
                          "'" + s.name + "' cannot name a stage (a key of the chain " + "itself)");
      if (std::find(named.begin(), named.end(), s.name) != named.end())
        throw ConfigError(item.loc(), "stage '" + s.name + "' is listed twice; give the second " +
                                          "its own name and section, e.g. stages: [" + s.name +
                                          ", " + s.name + "_2] with " + s.name +
                                          "_2: {plugin: " + s.name + "}");
      named.push_back(s.name);
      s.path = path + "." + s.name;
      const ConfigNode* own = section.find(s.name);
      r.allow(s.name);
      if (own && !own->is_null() && !own->is_map())
        throw ConfigError(own->loc(), s.path + " must be a map of the stage's parameters, got " +
                                          own->type_name());
      s.section = own && own->is_map() ? *own : ConfigNode::map(item.loc());
      s.plugin = s.name;
      if (const ConfigNode* p = s.section.find("plugin")) {
        if (!p->is_scalar())
          throw ConfigError(p->loc(), s.path + ".plugin must name an encoder plugin");
        s.plugin = p->text();
      }
    } else if (item.is_map()) {
      s.path = path + ".stages[" + std::to_string(i) + "]";
      const ConfigNode* p = item.find("plugin");
      if (!p || !p->is_scalar())
        throw ConfigError(item.loc(), s.path + " has no 'plugin:' naming its encoder plugin");
      s.plugin = p->text();
      s.name = s.plugin;
      s.section = item;
    } else {
      throw ConfigError(item.loc(), path + ".stages[" + std::to_string(i) +
                                        "] must be a plugin name or a map with 'plugin:', got " +
                                        item.type_name());
    }
    const SourceLoc where = s.section.find("plugin") ? s.section.find("plugin")->loc() : item.loc();
    if (s.plugin == kChainPlugin)
      throw ConfigError(where, s.path + ": a stage cannot itself be a chain (list its stages in " +
                                   "this chain instead)");
    if (!valid_plugin_word(s.plugin))
      throw ConfigError(where, s.path + ": '" + s.plugin + "' is not a plugin name ([a-z0-9_]+)");
    s.section.erase("plugin");
    out.push_back(std::move(s));
  }
  r.finish();
  return out;
}

std::string chain_name(const std::vector<std::string>& plugins) {
  std::string n = std::string(kChainPlugin) + "(";
  for (std::size_t i = 0; i < plugins.size(); ++i) n += (i ? "," : "") + plugins[i];
  return n + ")";
}

std::string stage_label(std::size_t i, const EncoderChain::Stage& s) {
  return "stage " + std::to_string(i + 1) + " (" +
         (s.name == s.plugin ? s.plugin : s.name + ": " + s.plugin) + ")";
}

}  // namespace

bool is_encoder_chain(const ConfigNode& section) {
  if (!section.is_map()) return false;
  const ConfigNode* p = section.find("plugin");
  return p && p->is_scalar() && p->text() == kChainPlugin;
}

std::string encoder_chain_name(const ConfigNode& section, const std::string& path) {
  std::vector<std::string> plugins;
  for (const auto& s : parse_stages(section, path)) plugins.push_back(s.plugin);
  return chain_name(plugins);
}

std::shared_ptr<Encoder> make_encoder_chain(const ConfigNode& section, const std::string& path,
                                            PluginLoader& loader, std::uint64_t seed,
                                            const std::filesystem::path& cache_dir) {
  std::vector<EncoderChain::Stage> stages;
  const auto specs = parse_stages(section, path);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    PluginArgs args;
    args.config = &specs[i].section;
    args.section = specs[i].path;
    args.seed = i == 0 ? seed : derive_seed(seed, "stage" + std::to_string(i));
    args.cache_dir = cache_dir;
    auto p = std::static_pointer_cast<Encoder>(
        loader.create_raw(PluginKind::Encoder, specs[i].plugin, args));
    stages.push_back({specs[i].name, specs[i].plugin, std::move(p)});
  }
  return std::make_shared<EncoderChain>(std::move(stages));
}

EncoderChain::EncoderChain(std::vector<Stage> stages) : stages_(std::move(stages)) {
  if (stages_.empty()) throw std::invalid_argument("an encoder chain needs at least one stage");
  for (const auto& s : stages_)
    if (!s.encoder) throw std::invalid_argument("encoder chain: stage '" + s.name + "' is null");
}

std::string EncoderChain::name() const {
  std::vector<std::string> plugins;
  for (const auto& s : stages_) plugins.push_back(s.plugin);
  return chain_name(plugins);
}

void EncoderChain::initialize(int input_dim) {
  int d = input_dim;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    try {
      stages_[i].encoder->initialize(d);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(stage_label(i, stages_[i]) + ", " + std::to_string(d) +
                                  " inputs: " + e.what());
    }
    d = stages_[i].encoder->output_dim();
  }
  input_dim_ = input_dim;
}

int EncoderChain::input_dim() const { return input_dim_; }
int EncoderChain::output_dim() const { return stages_.back().encoder->output_dim(); }

Eigen::VectorXd EncoderChain::update_stages(const Eigen::Ref<const Eigen::VectorXf>& x,
                                            bool continues, std::vector<Eigen::VectorXd>& outs) {
  outs.resize(stages_.size());
  outs[0] = stages_[0].encoder->update(x, continues);
  for (std::size_t i = 1; i < stages_.size(); ++i) {
    const Eigen::VectorXf in = outs[i - 1].cast<float>();
    outs[i] = stages_[i].encoder->update(in, continues);
  }
  return outs.back();
}

Eigen::VectorXd EncoderChain::encode_stages(const Eigen::Ref<const Eigen::VectorXf>& x,
                                            std::vector<Eigen::VectorXd>& outs) const {
  outs.resize(stages_.size());
  outs[0] = stages_[0].encoder->encode(x);
  for (std::size_t i = 1; i < stages_.size(); ++i) {
    const Eigen::VectorXf in = outs[i - 1].cast<float>();
    outs[i] = stages_[i].encoder->encode(in);
  }
  return outs.back();
}

Eigen::VectorXd EncoderChain::update(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues) {
  if (stages_.size() == 1) return stages_[0].encoder->update(x, continues);
  Eigen::VectorXd y = stages_[0].encoder->update(x, continues);
  for (std::size_t i = 1; i < stages_.size(); ++i) {
    const Eigen::VectorXf in = y.cast<float>();
    y = stages_[i].encoder->update(in, continues);
  }
  return y;
}

Eigen::VectorXd EncoderChain::encode(const Eigen::Ref<const Eigen::VectorXf>& x) const {
  Eigen::VectorXd y = stages_[0].encoder->encode(x);
  for (std::size_t i = 1; i < stages_.size(); ++i) {
    const Eigen::VectorXf in = y.cast<float>();
    y = stages_[i].encoder->encode(in);
  }
  return y;
}

double EncoderChain::progress() const {
  double p = 0.0;
  for (const auto& s : stages_) p += s.encoder->progress();
  return p;
}

void EncoderChain::save(std::ostream& out) const {
  out << kChainMagic << ' ' << kChainVersion << '\n' << stages_.size() << '\n';
  for (const auto& s : stages_) {
    std::ostringstream st(std::ios::binary);
    s.encoder->save(st);
    const std::string blob = st.str();
    out << s.plugin << ' ' << blob.size() << '\n';
    out.write(blob.data(), static_cast<std::streamsize>(blob.size()));
    out << '\n';
  }
  if (!out) throw std::runtime_error("encoder chain: writing the state failed");
}

void EncoderChain::load(std::istream& in) {
  std::string magic;
  int version = 0;
  std::size_t n = 0;
  if (!(in >> magic) || magic != kChainMagic)
    throw std::runtime_error("not an encoder chain's state (this run's encoder is " + name() +
                             "; the stored abstraction was made by a single encoder)");
  if (!(in >> version) || version != kChainVersion)
    throw std::runtime_error("encoder chain state version " + std::to_string(version) +
                             ", this build reads version " + std::to_string(kChainVersion));
  if (!(in >> n)) throw std::runtime_error("encoder chain state: corrupt header");
  std::vector<std::string> plugins;
  std::vector<std::string> blobs;
  for (std::size_t i = 0; i < n; ++i) {
    std::string plugin;
    std::size_t bytes = 0;
    if (!(in >> plugin >> bytes) || in.get() != '\n')
      throw std::runtime_error("encoder chain state: corrupt header of stage " +
                               std::to_string(i + 1));
    // A stage claiming more bytes than are left is refused before they are allocated.
    if (bytes > remaining_bytes(in))
      throw std::runtime_error("encoder chain state: stage " + std::to_string(i + 1) + " claims " +
                               std::to_string(bytes) + " bytes, but only " +
                               std::to_string(remaining_bytes(in)) +
                               " are left (corrupt or truncated)");
    std::string blob(bytes, '\0');
    if (!in.read(blob.data(), static_cast<std::streamsize>(bytes)) || in.get() != '\n')
      throw std::runtime_error("encoder chain state: stage " + std::to_string(i + 1) +
                               " is truncated");
    plugins.push_back(plugin);
    blobs.push_back(std::move(blob));
  }
  if (chain_name(plugins) != name())
    throw std::runtime_error("the state was written by " + chain_name(plugins) +
                             ", this run's encoder is " + name());
  // Every stage checks its own parameters (a failed load leaves the chain unusable).
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    std::istringstream st(blobs[i], std::ios::binary);
    try {
      stages_[i].encoder->load(st);
    } catch (const std::exception& e) {
      throw std::runtime_error(stage_label(i, stages_[i]) + ": " + e.what());
    }
  }
  for (std::size_t i = 1; i < stages_.size(); ++i)
    if (stages_[i].encoder->input_dim() != stages_[i - 1].encoder->output_dim())
      throw std::runtime_error(stage_label(i, stages_[i]) + " expects " +
                               std::to_string(stages_[i].encoder->input_dim()) + " inputs, " +
                               stage_label(i - 1, stages_[i - 1]) + " gives " +
                               std::to_string(stages_[i - 1].encoder->output_dim()));
  input_dim_ = stages_[0].encoder->input_dim();
}

}  // namespace skillab
