// Encoder stage `ccipca`: online whitening. An amnesic running mean and K principal directions by
// CCIPCA (Weng, Zhang & Hwang 2003; the rules of incsfa's first stage, plugins/incsfa/README.md),
// updated once per sample; the output is the whitened projection
// z_j = v̂_jᵀ(x − mean)/√λ_j of all K directions, in order of the eigenvalues. Unlike incsfa it
// stops there: no time differences, no MCA, a fixed number of outputs, so a stage after it
// (quadratic, then batch_sfa or incsfa) sees the whitened space itself rather than a rotation of it
// that is still converging.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/io.hpp"

namespace skillab {
namespace {

class CcipcaEncoder final : public Encoder {
 public:
  explicit CcipcaEncoder(const PluginArgs& args) {
    ConfigReader r(args.config, args.section);
    k_ = r.int_value("output_dim", 10, Bounds::range(1, 1000));
    amnesic_ = r.number("amnesic", 0.4, {0.0, 1.0, false, true});
    eigen_floor_ = r.number("eigen_floor", 1e-6, {0.0, 1.0, false, true});
    r.finish();
  }

  void initialize(int input_dim) override {
    if (input_dim < k_)
      throw std::invalid_argument(
          "ccipca: " + std::to_string(input_dim) + " inputs cannot give output_dim = " +
          std::to_string(k_) + " principal directions (set output_dim to at most the input size)");
    dim_ = input_dim;
    t_ = 0;
    mean_ = Eigen::VectorXd::Zero(dim_);
    v_ = Eigen::MatrixXd::Zero(dim_, k_);
    n_.assign(static_cast<std::size_t>(k_), 0);
    u_.resize(dim_);
    r_.resize(dim_);
    progress_ = 0.0;
  }
  int input_dim() const override { return dim_; }
  int output_dim() const override { return k_; }

  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool) override {
    check(x);
    ++t_;
    const double l = amnesic_;
    if (t_ == 1) {
      mean_ = x.cast<double>();
    } else {
      // mean ← (t − 1 − l)/t · mean + (1 + l)/t · x, written as a step towards x so that a
      // constant input leaves the mean exactly on it.
      const double t = static_cast<double>(t_);
      mean_ += ((1.0 + l) / t) * (x.cast<double>() - mean_);
    }
    u_ = x.cast<double>() - mean_;
    r_ = u_;
    double moved = 0.0;
    for (int j = 0; j < k_; ++j) {
      auto v = v_.col(j);
      auto& n = n_[static_cast<std::size_t>(j)];
      if (n == 0) {
        // A direction starts at the first non-zero residual after the ones before it have started
        // (one new direction per sample).
        if (r_.squaredNorm() > 0.0) {
          v = r_;
          n = 1;
          moved += r_.norm();
        }
        break;
      }
      ++n;
      const double nn = static_cast<double>(n);
      const double norm = v.norm();
      const double step = ((1.0 + l) / nn) * (r_.dot(v) / norm);
      const double keep = (nn - 1.0 - l) / nn;
      moved += ((keep - 1.0) * v + step * r_).norm() / std::max(norm, 1e-300);
      v = keep * v + step * r_;
      const double vn = v.norm();
      if (vn > 0.0) r_ -= (r_.dot(v) / (vn * vn)) * v;
    }
    progress_ = moved / k_;
    return encode(x);
  }

  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    check(x);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(k_);
    double lmax = 0.0;
    for (int j = 0; j < k_; ++j)
      if (n_[static_cast<std::size_t>(j)] > 0) lmax = std::max(lmax, v_.col(j).norm());
    if (!(lmax > 0.0)) return z;
    const Eigen::VectorXd u = x.cast<double>() - mean_;
    for (int j = 0; j < k_; ++j) {
      if (n_[static_cast<std::size_t>(j)] == 0) continue;
      const double lambda = v_.col(j).norm();
      if (!(lambda > eigen_floor_ * lmax)) continue;
      z(j) = v_.col(j).dot(u) / (lambda * std::sqrt(lambda));
    }
    return z;
  }

  /// The mean relative change of the K direction vectors at the last update.
  double progress() const override { return progress_; }

  void save(std::ostream& out) const override {
    write_header(out, "ccipca", 1);
    write_u64(out, static_cast<std::uint64_t>(k_));
    write_f64(out, amnesic_);
    write_f64(out, eigen_floor_);
    write_u64(out, static_cast<std::uint64_t>(dim_));
    write_u64(out, t_);
    write_f64(out, progress_);
    for (std::uint64_t n : n_) write_u64(out, n);
    write_doubles(out, mean_.data(), static_cast<std::size_t>(mean_.size()));
    write_doubles(out, v_.data(), static_cast<std::size_t>(v_.size()));
  }

  void load(std::istream& in) override {
    read_header(in, "ccipca", 1);
    const std::uint64_t k = read_u64(in);
    const double amnesic = read_f64(in), floor = read_f64(in);
    if (k != static_cast<std::uint64_t>(k_))
      throw std::runtime_error("ccipca: the state was written with output_dim " +
                               std::to_string(k) + ", this configuration has " +
                               std::to_string(k_));
    if (amnesic != amnesic_)
      throw std::runtime_error("ccipca: the state was written with amnesic " +
                               format_number(amnesic) + ", this configuration has " +
                               format_number(amnesic_));
    if (floor != eigen_floor_)
      throw std::runtime_error("ccipca: the state was written with eigen_floor " +
                               format_number(floor) + ", this configuration has " +
                               format_number(eigen_floor_));
    const std::uint64_t dim = read_u64(in);
    if (dim < k || dim > 100000000)
      throw std::runtime_error("ccipca: corrupt state (input dimension " + std::to_string(dim) +
                               ")");
    const std::uint64_t t = read_u64(in);
    const double progress = read_f64(in);
    std::vector<std::uint64_t> n(static_cast<std::size_t>(k));
    for (auto& c : n) {
      c = read_u64(in);
      if (c > t) throw std::runtime_error("ccipca: corrupt state (a direction's sample count)");
    }
    const std::uint64_t need = dim * (k + 1) * 8;
    if (need > remaining_bytes(in))
      throw std::runtime_error("ccipca: corrupt state (" + std::to_string(dim) + " inputs need " +
                               std::to_string(need) + " bytes, " +
                               std::to_string(remaining_bytes(in)) + " are left)");
    Eigen::VectorXd mean(static_cast<Eigen::Index>(dim));
    Eigen::MatrixXd v(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(k));
    read_doubles(in, mean.data(), static_cast<std::size_t>(mean.size()));
    read_doubles(in, v.data(), static_cast<std::size_t>(v.size()));
    if (!mean.allFinite() || !v.allFinite())
      throw std::runtime_error("ccipca: corrupt state (non-finite values)");
    dim_ = static_cast<int>(dim);
    t_ = t;
    progress_ = progress;
    n_ = std::move(n);
    mean_ = std::move(mean);
    v_ = std::move(v);
    u_.resize(dim_);
    r_.resize(dim_);
  }

 private:
  void check(const Eigen::Ref<const Eigen::VectorXf>& x) const {
    if (dim_ == 0) throw std::logic_error("ccipca: used before initialize()");
    if (x.size() != dim_)
      throw std::invalid_argument("ccipca: input has " + std::to_string(x.size()) +
                                  " values, expected " + std::to_string(dim_));
    if (!x.allFinite()) throw std::invalid_argument("ccipca: input is not finite");
  }

  int k_ = 10;
  double amnesic_ = 0.4, eigen_floor_ = 1e-6;
  int dim_ = 0;
  std::uint64_t t_ = 0;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd v_;             // I x K: the unnormalised directions, λ_j = ‖v_j‖
  std::vector<std::uint64_t> n_;  // samples each direction has seen (0: not started)
  Eigen::VectorXd u_, r_;         // work vectors
  double progress_ = 0.0;
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::Encoder, "ccipca", "1.0.0", skillab::CcipcaEncoder)
