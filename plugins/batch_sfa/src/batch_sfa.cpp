// Encoder `batch_sfa`: linear slow feature analysis solved exactly, refitted every `refit_every`
// samples over a sliding window of the last `window` samples or over all data seen (window: 0).
//
// Fit: PCA of the input covariance → whitening with the leading eigen-directions (dropping
// near-zero ones: constant pixels and duplicated dimensions make the covariance rank-deficient) →
// eigenproblem of the second moment of the whitened signal's time differences → the eigenvectors
// with the smallest eigenvalues are the slow features. Two formulations, chosen automatically:
//   - covariance (I x I moments): for all data seen, and for windows at least as long as the input
//   dimension;
//   - snapshot (N x N Gram matrix of the window): for windows shorter than the input dimension
//   (images).
// Everything is computed in double; the window is stored as float (the inputs are float).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/io.hpp"
#include "skillab/plugin.hpp"

namespace skillab {
namespace {

constexpr const char* kStateTag = "skillab.encoder.batch_sfa";
constexpr std::uint64_t kStateVersion = 1;
/// Rows converted to double at a time when forming moment or Gram matrices.
constexpr int kChunk = 256;

struct BatchSfaConfig {
  int output_dim = 1;
  int window = 1000;
  int refit_every = 500;
  int max_whitening_dim = 10;
  double variance_share = 0.99;
  double eigen_floor = 1e-9;
  int max_covariance_dim = 4096;
  int progress_window = 100;
};

BatchSfaConfig read_config(const PluginArgs& args) {
  ConfigReader r(args.config, args.section.empty() ? std::string("encoder") : args.section);
  BatchSfaConfig c;
  c.output_dim = static_cast<int>(r.integer("output_dim", 1, Bounds::range(1, 64)));
  c.window = static_cast<int>(r.integer("window", 1000, Bounds::range(0, 1000000)));
  if (c.window == 1 || c.window == 2)
    r.fail("window", "must be 0 (all data) or at least 3 samples");
  c.refit_every = static_cast<int>(r.integer("refit_every", 500, Bounds::range(1, 10000000)));
  c.max_whitening_dim =
      static_cast<int>(r.integer("max_whitening_dim", 10, Bounds::range(1, 10000)));
  c.variance_share = r.number("variance_share", 0.99, {0.0, 1.0, true, false});
  c.eigen_floor = r.number("eigen_floor", 1e-9, {0.0, 1.0, false, true});
  c.max_covariance_dim =
      static_cast<int>(r.integer("max_covariance_dim", 4096, Bounds::range(1, 65536)));
  c.progress_window =
      static_cast<int>(r.integer("progress_window", 100, Bounds::range(1, 1000000)));
  r.finish();
  return c;
}

class BatchSfa final : public Encoder {
 public:
  explicit BatchSfa(const PluginArgs& args) : cfg_(read_config(args)) {}

  void initialize(int input_dim) override {
    if (input_dim < 1) throw std::invalid_argument("batch_sfa: input dimension must be at least 1");
    gram_ = cfg_.window > 0 && cfg_.window < input_dim;
    if (!gram_ && input_dim > cfg_.max_covariance_dim)
      throw std::invalid_argument(
          "batch_sfa: input dimension " + std::to_string(input_dim) + " needs " +
          std::to_string(input_dim) + " x " + std::to_string(input_dim) +
          " moment matrices, above max_covariance_dim " + std::to_string(cfg_.max_covariance_dim) +
          (cfg_.window == 0 ? "; use a window shorter than the input dimension"
                            : "; use a shorter window"));
    n_ = input_dim;
    j_ = cfg_.output_dim;
    cap_ = cfg_.window > 0 ? cfg_.window : cfg_.refit_every;
    rows_ = Eigen::MatrixXf::Zero(n_, cap_);  // one sample per column
    cont_.assign(cap_, 0);
    head_ = 0;
    size_ = 0;
    seen_ = 0;
    since_refit_ = 0;
    mean_ = Eigen::VectorXd::Zero(n_);
    W_ = Eigen::MatrixXd::Zero(n_, j_);
    fitted_ = false;
    whitening_dim_ = 0;
    ring_.assign(cfg_.progress_window, 0.0);
    ring_pos_ = ring_fill_ = 0;
    if (cfg_.window == 0) {
      shift_ = Eigen::VectorXd::Zero(n_);
      s1_ = Eigen::VectorXd::Zero(n_);
      s2_ = Eigen::MatrixXd::Zero(n_, n_);
      d2_ = Eigen::MatrixXd::Zero(n_, n_);
      last_ = Eigen::VectorXd::Zero(n_);
      count_ = dcount_ = 0.0;
      have_last_ = false;
    }
  }

  int input_dim() const override { return n_; }
  int output_dim() const override { return cfg_.output_dim; }

  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues) override {
    check_input(x);
    if (!x.allFinite())
      throw std::invalid_argument("batch_sfa: input contains NaN or infinite values");
    // Store the sample (in a window, the oldest is overwritten).
    const int slot = (head_ + size_) % cap_;
    if (size_ == cap_) {
      head_ = (head_ + 1) % cap_;
      // In a window, the new oldest sample has no predecessor any more.
      cont_[head_] = 0;
    } else {
      ++size_;
    }
    rows_.col(slot) = x;
    cont_[slot] = (continues && (size_ > 1 || cfg_.window == 0)) ? 1 : 0;
    ++seen_;
    ++since_refit_;
    double delta = 0.0;
    if (cfg_.window == 0 && size_ == cap_)
      delta = fold_and_maybe_refit();
    else if (cfg_.window > 0 && since_refit_ >= cfg_.refit_every)
      delta = refit_window();
    record_progress(delta);
    return W_.transpose() * (x.cast<double>() - mean_);
  }

  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    check_input(x);
    return W_.transpose() * (x.cast<double>() - mean_);
  }

  double progress() const override {
    if (!ring_fill_) return 0.0;
    double s = 0.0;
    for (std::size_t i = 0; i < ring_fill_; ++i) s += ring_[i];
    return s / ring_fill_;
  }

  /// Number of whitening dimensions of the current fit (for tests and reports).
  int whitening_dim() const { return whitening_dim_; }

  void save(std::ostream& out) const override {
    write_header(out, kStateTag, kStateVersion);
    write_u64(out, static_cast<std::uint64_t>(n_));
    write_u64(out, static_cast<std::uint64_t>(j_));
    write_u64(out, static_cast<std::uint64_t>(cfg_.window));
    write_u64(out, static_cast<std::uint64_t>(cap_));
    write_u64(out, ring_.size());
    write_u64(out, static_cast<std::uint64_t>(head_));
    write_u64(out, static_cast<std::uint64_t>(size_));
    write_u64(out, seen_);
    write_u64(out, static_cast<std::uint64_t>(since_refit_));
    write_u64(out, fitted_ ? 1 : 0);
    write_u64(out, static_cast<std::uint64_t>(whitening_dim_));
    write_u64(out, ring_pos_);
    write_u64(out, ring_fill_);
    write_doubles(out, ring_.data(), ring_.size());
    write_doubles(out, mean_.data(), mean_.size());
    write_doubles(out, W_.data(), W_.size());
    std::vector<double> c(cont_.begin(), cont_.end());
    write_doubles(out, c.data(), c.size());
    // Only the occupied slots of the sample store.
    std::vector<double> col(n_);
    for (int s = 0; s < size_; ++s) {
      const int slot = (head_ + s) % cap_;
      for (int i = 0; i < n_; ++i) col[i] = rows_(i, slot);
      write_doubles(out, col.data(), col.size());
    }
    if (cfg_.window == 0) {
      write_f64(out, count_);
      write_f64(out, dcount_);
      write_u64(out, have_last_ ? 1 : 0);
      write_doubles(out, shift_.data(), shift_.size());
      write_doubles(out, last_.data(), last_.size());
      write_doubles(out, s1_.data(), s1_.size());
      write_doubles(out, s2_.data(), s2_.size());
      write_doubles(out, d2_.data(), d2_.size());
    }
  }

  void load(std::istream& in) override {
    read_header(in, kStateTag, kStateVersion);
    const auto n = read_u64(in);
    const auto j = read_u64(in);
    const auto window = read_u64(in);
    const auto cap = read_u64(in);
    const auto pw = read_u64(in);
    if (n < 1 || n > (1u << 30))
      throw std::runtime_error("batch_sfa state: corrupt input dimension");
    if (j != static_cast<std::uint64_t>(cfg_.output_dim))
      throw std::runtime_error("batch_sfa state: written with output_dim " + std::to_string(j) +
                               ", this configuration has " + std::to_string(cfg_.output_dim));
    if (window != static_cast<std::uint64_t>(cfg_.window))
      throw std::runtime_error("batch_sfa state: written with window " + std::to_string(window) +
                               ", this configuration has " + std::to_string(cfg_.window));
    if (pw != static_cast<std::uint64_t>(cfg_.progress_window))
      throw std::runtime_error("batch_sfa state: written with progress_window " +
                               std::to_string(pw) + ", this configuration has " +
                               std::to_string(cfg_.progress_window));
    // The mean and W hold (1 + j) doubles per input: a state claiming more inputs than its bytes
    // can hold is refused before anything is allocated for them.
    const std::uint64_t need = n * (1 + j) * 8;
    if (need > remaining_bytes(in))
      throw std::runtime_error("batch_sfa state: claims " + std::to_string(n) +
                               " inputs, which need " + std::to_string(need) + " bytes, but only " +
                               std::to_string(remaining_bytes(in)) +
                               " are left (corrupt or truncated)");
    initialize(static_cast<int>(n));
    if (cap != static_cast<std::uint64_t>(cap_))
      throw std::runtime_error("batch_sfa state: written with refit_every " + std::to_string(cap) +
                               ", this configuration has " + std::to_string(cap_));
    const auto head = read_u64(in);
    const auto size = read_u64(in);
    seen_ = read_u64(in);
    const auto since = read_u64(in);
    fitted_ = read_u64(in) != 0;
    const auto whitening = read_u64(in);
    ring_pos_ = read_u64(in);
    ring_fill_ = read_u64(in);
    // Every counter is range-checked as a u64, before it is converted to the int it is kept in.
    if (head >= cap || size > cap || ring_pos_ >= ring_.size() || ring_fill_ > ring_.size() ||
        whitening > n || since > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error("batch_sfa state: corrupt counters");
    whitening_dim_ = static_cast<int>(whitening);
    since_refit_ = static_cast<int>(since);
    read_doubles(in, ring_.data(), ring_.size());
    read_doubles(in, mean_.data(), mean_.size());
    read_doubles(in, W_.data(), W_.size());
    std::vector<double> c(cap_);
    read_doubles(in, c.data(), c.size());
    // Occupied slots were written oldest first; store them from slot 0.
    std::vector<double> col(n_);
    std::vector<char> cont(cap_, 0);
    for (int s = 0; s < static_cast<int>(size); ++s) {
      read_doubles(in, col.data(), col.size());
      for (int i = 0; i < n_; ++i) rows_(i, s) = static_cast<float>(col[i]);
      cont[s] = c[(head + s) % cap] != 0.0;
    }
    cont_ = cont;
    head_ = 0;
    size_ = static_cast<int>(size);
    if (cfg_.window == 0) {
      count_ = read_f64(in);
      dcount_ = read_f64(in);
      have_last_ = read_u64(in) != 0;
      read_doubles(in, shift_.data(), shift_.size());
      read_doubles(in, last_.data(), last_.size());
      read_doubles(in, s1_.data(), s1_.size());
      read_doubles(in, s2_.data(), s2_.size());
      read_doubles(in, d2_.data(), d2_.size());
    }
  }

 private:
  void check_input(const Eigen::Ref<const Eigen::VectorXf>& x) const {
    if (n_ == 0) throw std::logic_error("batch_sfa: initialize() was not called");
    if (x.size() != n_)
      throw std::invalid_argument("batch_sfa: input has " + std::to_string(x.size()) +
                                  " values, expected " + std::to_string(n_));
  }

  void record_progress(double delta) {
    if (ring_fill_ < ring_.size()) ++ring_fill_;
    ring_[ring_pos_] = delta;
    ring_pos_ = (ring_pos_ + 1) % ring_.size();
  }

  int slot_at(int s) const { return (head_ + s) % cap_; }

  /// Whitening directions from eigenvalues `ev` (ascending, as Eigen returns them): indices of the
  /// kept ones, largest first: above eigen_floor times the largest, until variance_share of the
  /// total is held or max_whitening_dim are kept.
  std::vector<int> keep_dims(const Eigen::VectorXd& ev) const {
    std::vector<int> keep;
    const long m = ev.size();
    if (m == 0) return keep;
    const double lmax = ev(m - 1);
    if (!(lmax > 0.0) || !std::isfinite(lmax)) return keep;
    double total = 0.0;
    for (long i = 0; i < m; ++i) total += std::max(0.0, ev(i));
    double cum = 0.0;
    for (long i = m - 1; i >= 0; --i) {
      if (ev(i) <= cfg_.eigen_floor * lmax || ev(i) <= 0.0) break;
      keep.push_back(static_cast<int>(i));
      cum += ev(i);
      if (static_cast<int>(keep.size()) >= cfg_.max_whitening_dim ||
          cum >= cfg_.variance_share * total)
        break;
    }
    return keep;
  }

  /// The slowest J directions of the whitened derivative second moment Bd (K x K): columns of Q.
  Eigen::MatrixXd slowest(const Eigen::MatrixXd& bd) const {
    const int k = static_cast<int>(bd.rows());
    Eigen::MatrixXd q = Eigen::MatrixXd::Zero(k, j_);
    if (k == 0) return q;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(bd);
    for (int c = 0; c < std::min(j_, k); ++c) q.col(c) = es.eigenvectors().col(c);
    return q;
  }

  /// Installs a new fit: sign aligned with the previous W (or Σ W ≥ 0 on the first fit); returns
  /// ‖ΔW‖.
  double install(Eigen::MatrixXd w, const Eigen::VectorXd& mean) {
    if (!w.allFinite()) return 0.0;  // keep the previous fit (cannot happen with the floors above)
    for (int c = 0; c < j_; ++c) {
      const double align = fitted_ ? w.col(c).dot(W_.col(c)) : 0.0;
      const bool flip = align != 0.0 ? align < 0.0 : w.col(c).sum() < 0.0;
      if (flip) w.col(c) = -w.col(c);
    }
    const double delta = (w - W_).norm();
    W_ = std::move(w);
    mean_ = mean;
    fitted_ = true;
    return delta;
  }

  /// All data seen: folds the stored block into the moment sums, then refits if due.
  double fold_and_maybe_refit() {
    Eigen::MatrixXd chunk(n_, kChunk), dchunk(n_, kChunk);
    int nc = 0, nd = 0;
    auto flush = [&]() {
      if (nc) {
        s2_.selfadjointView<Eigen::Lower>().rankUpdate(chunk.leftCols(nc));
        s1_ += chunk.leftCols(nc).rowwise().sum();
      }
      if (nd) d2_.selfadjointView<Eigen::Lower>().rankUpdate(dchunk.leftCols(nd));
      nc = nd = 0;
    };
    for (int s = 0; s < size_; ++s) {
      const Eigen::VectorXd x = rows_.col(slot_at(s)).cast<double>();
      if (count_ == 0.0) shift_ = x;  // moments about the first sample: no cancellation
      chunk.col(nc++) = x - shift_;
      count_ += 1.0;
      if (cont_[slot_at(s)] && have_last_) {
        dchunk.col(nd++) = x - last_;
        dcount_ += 1.0;
      }
      last_ = x;
      have_last_ = true;
      if (nc == kChunk || nd == kChunk) flush();
    }
    flush();
    size_ = 0;
    head_ = 0;
    if (since_refit_ < cfg_.refit_every || count_ < 3.0 || dcount_ < 1.0) return 0.0;
    since_refit_ = 0;
    const Eigen::VectorXd m1 = s1_ / count_;
    Eigen::MatrixXd cov = s2_.selfadjointView<Eigen::Lower>();
    cov /= count_;
    cov.noalias() -= m1 * m1.transpose();
    Eigen::MatrixXd d2 = d2_.selfadjointView<Eigen::Lower>();
    d2 /= dcount_;
    return fit_covariance(cov, d2, shift_ + m1);
  }

  /// Covariance formulation: whitening P = U_K Λ_K^{-1/2}, then the eigenproblem of Pᵀ D P.
  double fit_covariance(const Eigen::MatrixXd& cov, const Eigen::MatrixXd& d2,
                        const Eigen::VectorXd& mean) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov);
    if (es.info() != Eigen::Success) return 0.0;
    const std::vector<int> keep = keep_dims(es.eigenvalues());
    const int k = static_cast<int>(keep.size());
    whitening_dim_ = k;
    Eigen::MatrixXd p(n_, k);
    for (int i = 0; i < k; ++i)
      p.col(i) = es.eigenvectors().col(keep[i]) / std::sqrt(es.eigenvalues()(keep[i]));
    const Eigen::MatrixXd bd = p.transpose() * d2 * p;
    return install(p * slowest(bd), mean);
  }

  /// Sliding window: refits from the stored samples.
  double refit_window() {
    since_refit_ = 0;
    if (size_ < 3) return 0.0;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(n_);
    for (int s = 0; s < size_; ++s) mean += rows_.col(slot_at(s)).cast<double>();
    mean /= size_;
    int m = 0;
    for (int s = 1; s < size_; ++s) m += cont_[slot_at(s)] ? 1 : 0;
    if (m < 1) return 0.0;
    return gram_ ? fit_gram(mean, m) : fit_window_covariance(mean, m);
  }

  double fit_window_covariance(const Eigen::VectorXd& mean, int m) {
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n_, n_), d2 = Eigen::MatrixXd::Zero(n_, n_);
    Eigen::MatrixXd chunk(n_, kChunk), dchunk(n_, kChunk);
    int nc = 0, nd = 0;
    auto flush = [&]() {
      if (nc) cov.selfadjointView<Eigen::Lower>().rankUpdate(chunk.leftCols(nc));
      if (nd) d2.selfadjointView<Eigen::Lower>().rankUpdate(dchunk.leftCols(nd));
      nc = nd = 0;
    };
    for (int s = 0; s < size_; ++s) {
      chunk.col(nc++) = rows_.col(slot_at(s)).cast<double>() - mean;
      if (s > 0 && cont_[slot_at(s)])
        dchunk.col(nd++) = (rows_.col(slot_at(s)) - rows_.col(slot_at(s - 1))).cast<double>();
      if (nc == kChunk || nd == kChunk) flush();
    }
    flush();
    Eigen::MatrixXd c = cov.selfadjointView<Eigen::Lower>();
    c /= size_;
    Eigen::MatrixXd d = d2.selfadjointView<Eigen::Lower>();
    d /= m;
    return fit_covariance(c, d, mean);
  }

  /// Snapshot formulation for N < I: centred Gram matrix G = Xc Xcᵀ (N x N, time order) with
  /// eigenpairs (σ², α); whitened samples are z_t = √N α_t, and W = Xcᵀ A diag(√N / σ²) Q.
  double fit_gram(const Eigen::VectorXd& mean, int m) {
    const int N = size_;
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(N, N);
    Eigen::MatrixXd block(kChunk, N);  // a block of input dimensions, centred, for all samples
    for (int i0 = 0; i0 < n_; i0 += kChunk) {
      const int nb = std::min(kChunk, n_ - i0);
      for (int s = 0; s < N; ++s)
        block.col(s).head(nb) =
            rows_.col(slot_at(s)).segment(i0, nb).cast<double>() - mean.segment(i0, nb);
      g.selfadjointView<Eigen::Lower>().rankUpdate(block.topRows(nb).transpose());
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(g.selfadjointView<Eigen::Lower>());
    if (es.info() != Eigen::Success) return 0.0;
    const std::vector<int> keep = keep_dims(es.eigenvalues() / N);
    const int k = static_cast<int>(keep.size());
    whitening_dim_ = k;
    Eigen::MatrixXd z(N, k);
    for (int i = 0; i < k; ++i) z.col(i) = es.eigenvectors().col(keep[i]) * std::sqrt(double(N));
    Eigen::MatrixXd bd = Eigen::MatrixXd::Zero(k, k);
    for (int s = 1; s < N; ++s)
      if (cont_[slot_at(s)]) {
        const Eigen::VectorXd dz = (z.row(s) - z.row(s - 1)).transpose();
        bd.noalias() += dz * dz.transpose();
      }
    bd /= m;
    const Eigen::MatrixXd q = slowest(bd);
    Eigen::MatrixXd gamma(N, j_);
    gamma.setZero();
    for (int i = 0; i < k; ++i)
      gamma += es.eigenvectors().col(keep[i]) *
               (q.row(i) * (std::sqrt(double(N)) / es.eigenvalues()(keep[i])));
    // W = Xcᵀ Γ, a block of input dimensions at a time.
    Eigen::MatrixXd w(n_, j_);
    for (int i0 = 0; i0 < n_; i0 += kChunk) {
      const int nb = std::min(kChunk, n_ - i0);
      for (int s = 0; s < N; ++s)
        block.col(s).head(nb) =
            rows_.col(slot_at(s)).segment(i0, nb).cast<double>() - mean.segment(i0, nb);
      w.middleRows(i0, nb).noalias() = block.topRows(nb) * gamma;
    }
    return install(std::move(w), mean);
  }

  BatchSfaConfig cfg_;
  int n_ = 0, j_ = 0, cap_ = 0;
  bool gram_ = false;
  Eigen::MatrixXf rows_;
  std::vector<char> cont_;
  int head_ = 0, size_ = 0;
  std::uint64_t seen_ = 0;
  int since_refit_ = 0;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd W_;
  bool fitted_ = false;
  int whitening_dim_ = 0;
  // All data seen: moment sums about `shift_`.
  Eigen::VectorXd shift_, s1_, last_;
  Eigen::MatrixXd s2_, d2_;
  double count_ = 0.0, dcount_ = 0.0;
  bool have_last_ = false;
  std::vector<double> ring_;
  std::size_t ring_pos_ = 0, ring_fill_ = 0;
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::Encoder, "batch_sfa", "0.1.0", skillab::BatchSfa)
