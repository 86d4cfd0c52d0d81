// What the prototype clusterers (`roc`, `online_kmeans`) share: a set of prototypes, each with the
// estimation error it stored when it last won, the nearest one and the distance to it, the total
// error, the checks on inputs, and the prototypes' part of the saved state.
#pragma once

#include <cmath>
#include <cstdint>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "skillab/io.hpp"

namespace skillab {

struct Prototype {
  Eigen::VectorXd v;
  double weight = 0.0;  ///< used by clusterers that weigh their prototypes (roc)
  double error = 0.0;   ///< ξ^j: the estimation error stored when this node was last activated
};

class PrototypeSet {
 public:
  /// `name` starts every message ("roc: input has ...").
  explicit PrototypeSet(std::string name) : name_(std::move(name)) {}

  void initialize(int dim) {
    if (dim < 1)
      throw std::invalid_argument(name_ + ": input dimension must be at least 1, got " +
                                  std::to_string(dim));
    dim_ = dim;
    items.clear();
    latest_error = 0.0;
  }
  int dim() const { return dim_; }

  void check_input(const Eigen::VectorXd& y) const {
    if (dim_ < 1) throw std::logic_error(name_ + ": initialize() or load() must come first");
    if (y.size() != dim_)
      throw std::invalid_argument(name_ + ": input has " + std::to_string(y.size()) +
                                  " values, expected " + std::to_string(dim_));
    if (!y.allFinite()) throw std::invalid_argument(name_ + ": input has a NaN or infinite value");
  }

  /// Nearest prototype (lowest index on ties) and its distance; -1 and +inf when there is none.
  /// Distances that overflow to +inf (finite values near the largest double) tie at +inf, and the
  /// lowest index wins those too: the result is a prototype whenever there is one.
  int nearest(const Eigen::VectorXd& y, double& dist) const {
    int best = -1;
    double best_sq = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < items.size(); ++k) {
      const double sq = (items[k].v - y).squaredNorm();
      if (best < 0 || sq < best_sq) {
        best_sq = sq;
        best = static_cast<int>(k);
      }
    }
    dist = std::sqrt(best_sq);
    return best;
  }
  int assign(const Eigen::VectorXd& y) const {
    check_input(y);
    double d;
    return nearest(y, d);
  }
  double distance(const Eigen::VectorXd& y) const {
    check_input(y);
    double d;
    nearest(y, d);
    return d;
  }

  /// ξ: the latest winner's error (`module`) or the sum of every node's stored error.
  double total_error(bool module) const {
    if (module) return latest_error;
    double s = 0.0;
    for (const auto& p : items) s += p.error;
    return s;
  }
  std::vector<Eigen::VectorXd> centers() const {
    std::vector<Eigen::VectorXd> out;
    out.reserve(items.size());
    for (const auto& p : items) out.push_back(p.v);
    return out;
  }

  /// The prototypes' part of the state: count, then per prototype its values, its weight (when
  /// `weighted`) and its error.
  void write(std::ostream& out, bool weighted) const {
    write_u64(out, items.size());
    for (const auto& p : items) {
      write_doubles(out, p.v.data(), static_cast<std::size_t>(dim_));
      if (weighted) write_f64(out, p.weight);
      write_f64(out, p.error);
    }
  }
  /// Reads and checks the input dimension of a saved state (it must match initialize()'s, if any).
  std::uint64_t read_dim(std::istream& in) const {
    const std::uint64_t dim = read_u64(in);
    if (dim < 1 || dim > (1u << 24))
      throw std::runtime_error(name_ + " state: bad dimension " + std::to_string(dim));
    if (dim_ > 0 && static_cast<std::uint64_t>(dim_) != dim)
      throw std::runtime_error(name_ + " state: written for inputs of " + std::to_string(dim) +
                               " values, initialized for " + std::to_string(dim_));
    return dim;
  }
  /// Reads what write() wrote, at most `max_count` prototypes of `dim` values; nothing changes
  /// unless commit() is called on the result.
  std::vector<Prototype> read(std::istream& in, std::uint64_t dim, std::uint64_t max_count,
                              bool weighted) const {
    const std::uint64_t n = read_u64(in);
    if (n > max_count)
      throw std::runtime_error(name_ + " state: " + std::to_string(n) + " prototypes, more than " +
                               std::to_string(max_count));
    // Each prototype takes dim + 2 words (the values' count, the values, the error), one more with
    // a weight: a state claiming more than its bytes can hold is refused before anything is
    // allocated.
    const std::uint64_t need = n * (dim + (weighted ? 3 : 2)) * 8;
    if (need > remaining_bytes(in))
      throw std::runtime_error(name_ + " state: claims " + std::to_string(n) + " prototypes of " +
                               std::to_string(dim) + " values, which need " + std::to_string(need) +
                               " bytes, but only " + std::to_string(remaining_bytes(in)) +
                               " are left (corrupt or truncated)");
    std::vector<Prototype> protos(n);
    for (auto& p : protos) {
      p.v.resize(static_cast<Eigen::Index>(dim));
      read_doubles(in, p.v.data(), dim);
      if (weighted) p.weight = read_f64(in);
      p.error = read_f64(in);
      if (!p.v.allFinite() || !std::isfinite(p.weight) || !std::isfinite(p.error) || p.weight < 0 ||
          p.error < 0)
        throw std::runtime_error(name_ + " state: corrupt prototype values");
    }
    return protos;
  }
  void commit(std::uint64_t dim, double latest, std::vector<Prototype> protos) {
    dim_ = static_cast<int>(dim);
    latest_error = latest;
    items = std::move(protos);
  }

  std::vector<Prototype> items;
  double latest_error = 0.0;

 private:
  std::string name_;
  int dim_ = 0;
};

}  // namespace skillab
