// The clusterer interface: maps slow-feature outputs y to discrete states and keeps the estimation
// error.
#pragma once

#include <iosfwd>
#include <vector>

#include <Eigen/Core>

#include "skillab/export.hpp"
#include "skillab/plugin.hpp"

namespace skillab {

/// The result of one clustering update.
struct ClusterStep {
  int winner = -1;           ///< index of the nearest prototype before adaptation
  double error = 0.0;        ///< that node's estimation error ξ^j(t) = min_w ‖y − v_w‖
  double total_error = 0.0;  ///< ξ(t): the sum of the stored errors of all nodes (paper, sec. II-B)
};

class SKILLAB_EXPORT Clusterer {
 public:
  virtual ~Clusterer() = default;
  /// Prepares for inputs of `dim` values (the encoder's J). Called once before update(); load()
  /// too.
  virtual void initialize(int dim) = 0;
  /// One online step on y.
  virtual ClusterStep update(const Eigen::VectorXd& y) = 0;
  /// Index of the nearest prototype (no learning); -1 when there is none yet.
  virtual int assign(const Eigen::VectorXd& y) const = 0;
  /// min_w ‖y − v_w‖ over the prototypes (no learning); +inf when there is none yet.
  virtual double distance(const Eigen::VectorXd& y) const = 0;
  /// The current total estimation error ξ.
  virtual double total_error() const = 0;
  /// The prototypes (cluster centres).
  virtual std::vector<Eigen::VectorXd> centers() const = 0;
  virtual void save(std::ostream& out) const = 0;
  /// Throws std::runtime_error on corrupt or incompatible data.
  virtual void load(std::istream& in) = 0;
};

template <>
struct PluginKindOf<Clusterer> {
  static constexpr PluginKind value = PluginKind::Clusterer;
};

}  // namespace skillab
