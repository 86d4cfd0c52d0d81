// A module's encoder that learns what the earlier modules do not encode (Curious Dr. MISFA's
// "residual" modules): each frame reaches the inner encoder with what the earlier modules' outputs
// explain of it taken out,
//
//     x' = x − B (y − ȳ),   y = the earlier modules' outputs on x (stacked),
//     B = Cov(x, y) Cov(y)⁻¹ on this module's own training stream (running averages),
//
// so on that stream every linear function of x' is uncorrelated with every earlier output, and the
// slowest feature the inner encoder finds is the slowest thing the earlier modules do not already
// say. Without it a second module trained near the cup finds "cup away from home" again, the
// first module's feature on that stream, where a held cup is what is new (docs/findings.md).
//
// The statistics are learned with the inner encoder (update()) and kept fixed by encode(). The
// saved state is self-contained: it holds the earlier modules' encoder states too, so a stored
// abstraction or skill loads without the run that made it. load_module_encoder() reads any module
// encoder's state, plain or residual.
#pragma once

#include <functional>
#include <iosfwd>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "skillab/encoder.hpp"
#include "skillab/export.hpp"

namespace skillab {

class SKILLAB_EXPORT ResidualEncoder final : public Encoder {
 public:
  /// Makes a fresh encoder of the run's encoder configuration (for loading states): a plain
  /// module's (false) or a residual module's inner one (true; Components::make_residual_encoder).
  using Factory = std::function<std::shared_ptr<Encoder>(bool residual)>;

  /// `inner` learns on the residual frames; `earlier` (at least one, initialized, not trained
  /// further) are the modules whose outputs are taken out. Throws std::invalid_argument when
  /// `earlier` is empty or an encoder is missing.
  ResidualEncoder(std::shared_ptr<Encoder> inner, std::vector<std::shared_ptr<Encoder>> earlier);

  /// Initializes the inner encoder; throws std::invalid_argument when an earlier module expects
  /// another input dimension.
  void initialize(int input_dim) override;
  int input_dim() const override { return inner_->input_dim(); }
  int output_dim() const override { return inner_->output_dim(); }
  /// Updates the statistics with x, then trains the inner encoder on x' under the updated B.
  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues) override;
  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override;
  double progress() const override { return inner_->progress(); }
  /// Header, the statistics, each earlier module's state, then the inner encoder's.
  void save(std::ostream& out) const override;
  /// Restores the statistics and the inner encoder's state; the earlier modules' states must be
  /// the ones this encoder was built with (refused otherwise). load_module_encoder() builds the
  /// earlier modules from the state itself.
  void load(std::istream& in) override;

  /// x' for a frame under the current statistics.
  Eigen::VectorXf residual(const Eigen::Ref<const Eigen::VectorXf>& x) const;
  /// The stacked outputs of the earlier modules on x.
  Eigen::VectorXd earlier_outputs(const Eigen::Ref<const Eigen::VectorXf>& x) const;
  std::size_t earlier_count() const { return earlier_.size(); }
  const Encoder& inner() const { return *inner_; }
  /// Samples the statistics were estimated on.
  std::int64_t samples() const { return n_; }

  /// Whether a saved state (at the stream's position, which is left unchanged) is a residual
  /// encoder's.
  static bool is_residual_state(std::istream& in);

 private:
  friend SKILLAB_EXPORT std::shared_ptr<Encoder> load_module_encoder(const Factory& make,
                                                                     std::istream& in);
  void recompute();
  void read_statistics(std::istream& in);
  /// What follows the earlier modules in a state: the statistics and the inner encoder, checked.
  void read_rest(std::istream& in);

  std::shared_ptr<Encoder> inner_;
  std::vector<std::shared_ptr<Encoder>> earlier_;
  int m_ = 0;  ///< stacked earlier outputs
  std::int64_t n_ = 0;
  Eigen::VectorXd mean_x_;  ///< D
  Eigen::VectorXd mean_y_;  ///< m
  Eigen::MatrixXd cxy_;     ///< D x m: running Cov(x, y)
  Eigen::MatrixXd cyy_;     ///< m x m: running Cov(y)
  Eigen::MatrixXf b_;       ///< D x m: Cov(x, y) Cov(y)⁻¹ (0 until two samples are known)
};

/// Reads a module encoder's saved state: a residual encoder's (its earlier modules and inner
/// encoder made by `make`, recursively) or a plain one's (`make(false)` then load()). Throws
/// std::runtime_error for a corrupt state or one the run's encoder cannot read.
SKILLAB_EXPORT std::shared_ptr<Encoder> load_module_encoder(const ResidualEncoder::Factory& make,
                                                            std::istream& in);

}  // namespace skillab
