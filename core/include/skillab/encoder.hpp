// The encoder interface: learns and applies a slow-feature abstraction y = φ(x).
#pragma once

#include <iosfwd>

#include <Eigen/Core>

#include "skillab/export.hpp"
#include "skillab/plugin.hpp"

namespace skillab {

class SKILLAB_EXPORT Encoder {
 public:
  virtual ~Encoder() = default;

  /// Prepares for inputs of `input_dim` values. Called once, before the first update(); load() does
  /// it too. Throws std::invalid_argument for a dimension the configuration cannot handle.
  virtual void initialize(int input_dim) = 0;
  virtual int input_dim() const = 0;
  /// J, the number of slow features.
  virtual int output_dim() const = 0;

  /// One online learning step. `continues` is false when `x` does not follow the previous sample in
  /// time (the first sample, or the first of a new stream): no time difference is taken across it.
  /// Returns y(t) for `x` under the abstraction as updated.
  virtual Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues) = 0;

  /// Applies the current abstraction without learning.
  virtual Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const = 0;

  /// Learning progress: a recent average of ‖W(t) − W(t−1)‖ (0 when not learning).
  virtual double progress() const = 0;

  /// Writes the full learned state (enough for load() to give identical outputs).
  virtual void save(std::ostream& out) const = 0;
  /// Restores a state written by save() of the same plugin. Throws std::runtime_error if the data
  /// is corrupt or was written under an incompatible configuration (the message says which).
  virtual void load(std::istream& in) = 0;
};

template <>
struct PluginKindOf<Encoder> {
  static constexpr PluginKind value = PluginKind::Encoder;
};

}  // namespace skillab
