// Encoder chains: an encoder made of encoder plugins applied in order (as MDP's flows chain nodes).
//
//     encoder:
//       plugin: chain
//       stages: [histogram, incsfa]   # stage names, applied in this order
//       histogram: {bins: 32}         # a stage's parameters under its name
//       incsfa: {max_whitening_dim: 10}
//
// A stage's name is its plugin unless its section says `plugin:` (two stages of one plugin need two
// names). A stage may also be written inline: `stages: [{plugin: histogram, bins: 32}, incsfa]`.
// Components::make<Encoder>() builds a chain for a section whose plugin is `chain`, so every place
// that makes an encoder takes one. The chain's name (Components::plugin_name, the stored
// abstraction's `encoder_plugin`) is "chain(histogram,incsfa)".
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/export.hpp"
#include "skillab/loader.hpp"

namespace skillab {

/// The reserved plugin name of an encoder chain.
inline constexpr const char* kChainPlugin = "chain";

class SKILLAB_EXPORT EncoderChain final : public Encoder {
 public:
  struct Stage {
    std::string name;    ///< the stage's name in the config (its plugin unless aliased)
    std::string plugin;  ///< the encoder plugin
    std::shared_ptr<Encoder> encoder;
  };

  /// Takes ownership of the stages (at least one), applied in order.
  explicit EncoderChain(std::vector<Stage> stages);

  void initialize(int input_dim) override;
  int input_dim() const override;
  int output_dim() const override;
  /// Passes the sample down the chain: stage i learns from (and returns) the output stage i − 1
  /// just returned; `continues` goes to every stage.
  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues) override;
  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override;
  /// The sum of the stages' progress (stages that do not learn report 0).
  double progress() const override;
  /// A versioned container: a header, then each stage's plugin name, state size and state.
  void save(std::ostream& out) const override;
  /// Refuses a state of another chain (stage count or plugins) and passes each stage's own check
  /// (another stage parameter), naming the stage in the message.
  void load(std::istream& in) override;

  /// update() that also writes every stage's output (outs[i] for stage i; outs.back() is returned).
  Eigen::VectorXd update_stages(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues,
                                std::vector<Eigen::VectorXd>& outs);
  /// encode() with every stage's output.
  Eigen::VectorXd encode_stages(const Eigen::Ref<const Eigen::VectorXf>& x,
                                std::vector<Eigen::VectorXd>& outs) const;

  std::size_t size() const { return stages_.size(); }
  const Stage& stage(std::size_t i) const { return stages_.at(i); }
  /// "chain(histogram,incsfa)".
  std::string name() const;

 private:
  std::vector<Stage> stages_;
  int input_dim_ = 0;
};

/// Whether an encoder section describes a chain (`plugin: chain`).
bool is_encoder_chain(const ConfigNode& section);

/// The chain's name, "chain(p1,p2,...)", from its section (validated as make_encoder_chain does,
/// without loading plugins). Throws ConfigError.
std::string encoder_chain_name(const ConfigNode& section, const std::string& path);

/// Builds a chain from an encoder section (with or without its `plugin: chain` key). `path` is the
/// section's path in the run config ("encoder"); stage i gets its own section (path
/// "encoder.<name>") and seed: `seed` for stage 0, derive_seed(seed, "stage<i>") for the others,
/// so a chain of one is the plain encoder, seed and all. Throws ConfigError (bad section, at its
/// file, line and column) or PluginError.
std::shared_ptr<Encoder> make_encoder_chain(const ConfigNode& section, const std::string& path,
                                            PluginLoader& loader, std::uint64_t seed,
                                            const std::filesystem::path& cache_dir);

}  // namespace skillab
