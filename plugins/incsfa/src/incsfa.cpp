// Encoder `incsfa`: incremental slow feature analysis (Kompella, Luciw, Schmidhuber 2012).
//
// Per sample: running mean → CCIPCA (candid covariance-free incremental PCA, amnesic averaging) →
// whitening with a variable number of dimensions → time difference of the whitened signal →
// sequential minor component analysis with the lower-bound trick → J slow features y = Wᵀ (x −
// mean).
//
// Cost per sample is O(I·K) in two passes over the K eigenvectors. Every residual and updated
// eigenvector of CCIPCA's sequential deflation is a linear combination of the centred input u0 and
// the old eigenvectors, so all the dot products and norms it needs follow from p = Vᵀu0 and the
// carried Gram matrix G = VᵀV (O(K³) scalar work, in double). Pass 1 computes the mean, u0 and p;
// the MCA and the new W = V S are then known as coefficients, and pass 2 applies every eigenvector
// update, forms W and its statistics in one loop. G is re-computed exactly every `kResync` samples
// against rounding drift. No I x I matrix is ever formed, and update() allocates only its return
// value.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <istream>
#include <limits>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/io.hpp"
#include "skillab/plugin.hpp"
#include "skillab/rng.hpp"

namespace skillab {
namespace {

constexpr const char* kStateTag = "skillab.encoder.incsfa";
constexpr std::uint64_t kStateVersion = 1;

/// A principal component is started from the residual only when the residual still holds this share
/// of the sample's squared norm (below it the residual is rounding noise of the earlier
/// components).
constexpr double kBirthShare = 1e-4;
/// The carried Gram matrix VᵀV and column sums Vᵀ1 are re-computed exactly this often (samples).
constexpr int kResync = 128;
/// A component whose squared eigenvector norm falls below this is treated as gone and restarted.
constexpr double kTinyNorm2 = 1e-30;
/// Hysteresis of the sign rule: flip only when Σ_i W_ij < −kSignBand · Σ_i |W_ij|.
constexpr double kSignBand = 0.1;

enum class Schedule { Constant, ThreeSegment };

/// The typed, immutable configuration.
struct IncSfaConfig {
  int output_dim = 1;
  int max_whitening_dim = 10;
  double variance_share = 0.99;
  double eigen_floor = 1e-6;
  Schedule schedule = Schedule::Constant;
  double amnesic = 0.4;
  double amnesic_t1 = 20.0;
  double amnesic_t2 = 200.0;
  double amnesic_c = 3.0;
  double amnesic_r = 2000.0;
  double mca_rate = 0.01;
  double mca_gamma = 0.0;  // 0: automatic
  double gamma_factor = 1.2;
  bool sign_positive_sum = true;
  int progress_window = 100;
  bool use_double = false;
  std::uint64_t seed = 0;

  /// The amnesic parameter l(n) after n samples.
  double amnesic_at(double n) const {
    if (schedule == Schedule::Constant) return amnesic;
    if (n < amnesic_t1) return 0.0;
    if (n < amnesic_t2) return amnesic_c * (n - amnesic_t1) / (amnesic_t2 - amnesic_t1);
    return amnesic_c + (n - amnesic_t2) / amnesic_r;
  }
  /// Weight of the newest sample in an amnesic average over n samples: (1 + l(n)) / n, at most 1.
  double new_weight(double n) const { return std::min(1.0, (1.0 + amnesic_at(n)) / n); }
};

IncSfaConfig read_config(const PluginArgs& args) {
  ConfigReader r(args.config, args.section.empty() ? std::string("encoder") : args.section);
  IncSfaConfig c;
  c.output_dim = static_cast<int>(r.integer("output_dim", 1, Bounds::range(1, 64)));
  c.max_whitening_dim =
      static_cast<int>(r.integer("max_whitening_dim", 10, Bounds::range(1, 1000)));
  c.variance_share = r.number("variance_share", 0.99, {0.0, 1.0, true, false});
  c.eigen_floor = r.number("eigen_floor", 1e-6, {0.0, 1.0, false, true});
  const std::string sched = r.text("amnesic_schedule", "constant", {"constant", "three_segment"});
  c.schedule = sched == "constant" ? Schedule::Constant : Schedule::ThreeSegment;
  c.amnesic = r.number("amnesic", 0.4, {0.0, 1.0, false, true});
  c.amnesic_t1 = r.number("amnesic_t1", 20.0, Bounds::at_least(1.0));
  c.amnesic_t2 = r.number("amnesic_t2", 200.0, Bounds::at_least(1.0));
  c.amnesic_c = r.number("amnesic_c", 3.0, Bounds::range(0.0, 100.0));
  c.amnesic_r = r.number("amnesic_r", 2000.0, Bounds::at_least(1.0));
  if (c.amnesic_t2 <= c.amnesic_t1) r.fail("amnesic_t2", "must be greater than amnesic_t1");
  c.mca_rate = r.number("mca_rate", 0.01, Bounds::open(0.0, 0.5));
  c.mca_gamma = r.number("mca_gamma", 0.0, Bounds::at_least(0.0));
  c.gamma_factor = r.number("gamma_factor", 1.2, Bounds::range(1.0, 100.0));
  const std::string sign = r.text("sign_convention", "positive_sum", {"positive_sum", "none"});
  c.sign_positive_sum = sign == "positive_sum";
  c.progress_window =
      static_cast<int>(r.integer("progress_window", 100, Bounds::range(1, 1000000)));
  const std::string prec = r.text("precision", "float", {"float", "double"});
  c.use_double = prec == "double";
  r.finish();
  c.seed = args.seed;
  return c;
}

/// The per-run state and the update rules, in the internal precision T.
class Engine {
 public:
  virtual ~Engine() = default;
  virtual void initialize(int input_dim) = 0;
  virtual Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues) = 0;
  virtual Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const = 0;
  virtual void save(std::ostream& out) const = 0;
  virtual void load(std::istream& in) = 0;
  virtual double progress() const = 0;
  virtual int input_dim() const = 0;
};

template <class T>
class EngineT final : public Engine {
 public:
  using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

  explicit EngineT(const IncSfaConfig& cfg) : cfg_(cfg) {}

  int input_dim() const override { return n_; }

  void initialize(int input_dim) override {
    if (input_dim < 1) throw std::invalid_argument("incsfa: input dimension must be at least 1");
    n_ = input_dim;
    k_ = std::min(cfg_.max_whitening_dim, n_);
    j_ = cfg_.output_dim;
    t_ = 0.0;
    total_var_ = 0.0;
    mean_ = Vec::Zero(n_);
    u0_ = Vec::Zero(n_);
    G_ = Eigen::MatrixXd::Zero(k_, k_);
    q_ = Eigen::VectorXd::Zero(k_);
    B_ = Eigen::MatrixXd::Zero(k_ + 1, k_ + 1);
    BC_ = Eigen::MatrixXd::Zero(k_ + 1, k_);
    qn_ = Eigen::VectorXd::Zero(k_);
    Cv_ = Eigen::MatrixXd::Zero(k_ + 1, k_);
    R_ = Eigen::VectorXd::Zero(k_ + 1);
    BR_ = Eigen::VectorXd::Zero(k_ + 1);
    tmp_ = Eigen::VectorXd::Zero(k_ + 1);
    pv_ = Vec::Zero(k_);
    coef_a_ = Vec::Zero(k_);
    coef_b_ = Vec::Zero(k_);
    coef_c_ = Vec::Zero(k_);
    since_resync_ = 0;
    l1_prev_.assign(j_, 0.0);
    y_.assign(j_, 0.0);
    V_ = Mat::Zero(n_, k_);
    W_ = Mat::Zero(n_, j_);
    Wn_ = Mat::Zero(n_, j_);
    count_.assign(k_, 0.0);
    vn2_.assign(k_, 0.0);
    proj_.assign(k_, 0.0);
    updated_.assign(k_, 0);
    active_.assign(k_, 0);
    active_prev_.assign(k_, 0);
    z_ = Eigen::VectorXd::Zero(k_);
    z_prev_ = Eigen::VectorXd::Zero(k_);
    zd_ = Eigen::VectorXd::Zero(k_);
    cm_ = Eigen::VectorXd::Zero(k_);
    maskv_ = Eigen::VectorXd::Zero(k_);
    S_ = Mat::Zero(k_, j_);
    have_prev_ = false;
    // Minor components start as seeded random unit vectors.
    Rng rng(derive_seed(cfg_.seed, "incsfa.mca"));
    M_ = Eigen::MatrixXd(k_, j_);
    for (int c = 0; c < j_; ++c) {
      for (int i = 0; i < k_; ++i) M_(i, c) = rng.normal();
      M_.col(c).normalize();
    }
    gv_ = Eigen::VectorXd::Zero(k_);
    gcount_ = 0.0;
    ring_.assign(cfg_.progress_window, 0.0);
    ring_pos_ = 0;
    ring_fill_ = 0;
    ring_sum_ = 0.0;
    last_active_k_ = 0;
  }

  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues) override {
    check_input(x);
    if (!all_finite(x))
      throw std::invalid_argument("incsfa: input contains NaN or infinite values");
    t_ += 1.0;
    const T wm = static_cast<T>(cfg_.new_weight(t_));

    // Pass 1: mean, centred input u0, ‖u0‖² and Σ u0; then p = Vᵀ u0.
    const float* xp = x.data();
    T* mp = mean_.data();
    T* up = u0_.data();
    T uu = 0, su = 0;
#pragma omp simd reduction(+ : uu, su)
    for (int i = 0; i < n_; ++i) {
      const T xi = static_cast<T>(xp[i]);
      const T mi = mp[i] + wm * (xi - mp[i]);
      mp[i] = mi;
      const T ui = xi - mi;
      up[i] = ui;
      uu += ui * ui;
      su += ui;
    }
    const double uu_d = static_cast<double>(uu);
    total_var_ += static_cast<double>(wm) * (uu_d - total_var_);
    pv_.noalias() = V_.transpose() * u0_;

    ccipca_coefficients(uu_d, static_cast<double>(su));
    choose_active();
    mca(continues);
    whitening_times_mca();
    apply_pass();
    if (++since_resync_ >= kResync) resync();

    Eigen::VectorXd y(j_);
    for (int c = 0; c < j_; ++c) y(c) = y_[c];
    return y;
  }

  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    check_input(x);
    Eigen::VectorXd y(j_);
    for (int c = 0; c < j_; ++c)
      y(c) = static_cast<double>(W_.col(c).dot(x.template cast<T>() - mean_));
    return y;
  }

  double progress() const override { return ring_fill_ ? ring_sum_ / ring_fill_ : 0.0; }

  void save(std::ostream& out) const override {
    write_header(out, kStateTag, kStateVersion);
    write_u64(out, static_cast<std::uint64_t>(n_));
    write_u64(out, static_cast<std::uint64_t>(k_));
    write_u64(out, static_cast<std::uint64_t>(j_));
    write_u64(out, cfg_.use_double ? 8 : 4);
    write_u64(out, ring_.size());
    write_f64(out, t_);
    write_f64(out, total_var_);
    write_f64(out, gcount_);
    write_u64(out, have_prev_ ? 1 : 0);
    write_u64(out, ring_pos_);
    write_u64(out, ring_fill_);
    write_u64(out, static_cast<std::uint64_t>(last_active_k_));
    write_doubles(out, count_.data(), count_.size());
    write_doubles(out, vn2_.data(), vn2_.size());
    std::vector<double> act(active_prev_.begin(), active_prev_.end());
    write_doubles(out, act.data(), act.size());
    write_doubles(out, z_prev_.data(), z_prev_.size());
    write_doubles(out, M_.data(), M_.size());
    write_doubles(out, gv_.data(), gv_.size());
    write_doubles(out, ring_.data(), ring_.size());
    write_u64(out, static_cast<std::uint64_t>(since_resync_));
    write_doubles(out, G_.data(), G_.size());
    write_doubles(out, q_.data(), q_.size());
    write_doubles(out, l1_prev_.data(), l1_prev_.size());
    write_block(out, mean_.data(), mean_.size());
    write_block(out, V_.data(), V_.size());
    write_block(out, W_.data(), W_.size());
  }

  void load(std::istream& in) override {
    read_header(in, kStateTag, kStateVersion);
    const auto n = read_u64(in);
    const auto k = read_u64(in);
    const auto j = read_u64(in);
    const auto bytes = read_u64(in);
    const auto window = read_u64(in);
    if (n < 1 || n > (1u << 30)) throw std::runtime_error("incsfa state: corrupt input dimension");
    const std::uint64_t expect_k = std::min<std::uint64_t>(cfg_.max_whitening_dim, n);
    if (k != expect_k)
      throw std::runtime_error("incsfa state: written with " + std::to_string(k) +
                               " whitening components, this configuration keeps " +
                               std::to_string(expect_k) + " (max_whitening_dim)");
    if (j != static_cast<std::uint64_t>(cfg_.output_dim))
      throw std::runtime_error("incsfa state: written with output_dim " + std::to_string(j) +
                               ", this configuration has " + std::to_string(cfg_.output_dim));
    if (bytes != (cfg_.use_double ? 8u : 4u))
      throw std::runtime_error(std::string("incsfa state: written with precision ") +
                               (bytes == 8 ? "double" : "float") + ", this configuration has " +
                               (cfg_.use_double ? "double" : "float"));
    if (window != static_cast<std::uint64_t>(cfg_.progress_window))
      throw std::runtime_error("incsfa state: written with progress_window " +
                               std::to_string(window) + ", this configuration has " +
                               std::to_string(cfg_.progress_window));
    // The mean, V and W hold (1 + k + j) values per input: a state claiming more inputs than its
    // bytes can hold is refused before anything is allocated for them.
    const std::uint64_t need = n * (1 + k + j) * bytes;
    if (need > remaining_bytes(in))
      throw std::runtime_error("incsfa state: claims " + std::to_string(n) +
                               " inputs, which need " + std::to_string(need) + " bytes, but only " +
                               std::to_string(remaining_bytes(in)) +
                               " are left (corrupt or truncated)");
    initialize(static_cast<int>(n));
    t_ = read_f64(in);
    total_var_ = read_f64(in);
    gcount_ = read_f64(in);
    have_prev_ = read_u64(in) != 0;
    ring_pos_ = read_u64(in);
    ring_fill_ = read_u64(in);
    // Counters are range-checked as u64s, before they are converted to the ints they are kept in.
    const auto active_k = read_u64(in);
    if (ring_pos_ >= ring_.size() || ring_fill_ > ring_.size() ||
        active_k > static_cast<std::uint64_t>(k_))
      throw std::runtime_error("incsfa state: corrupt counters");
    last_active_k_ = static_cast<int>(active_k);
    read_doubles(in, count_.data(), count_.size());
    read_doubles(in, vn2_.data(), vn2_.size());
    std::vector<double> act(k_);
    read_doubles(in, act.data(), act.size());
    for (int i = 0; i < k_; ++i) active_prev_[i] = act[i] != 0.0;
    read_doubles(in, z_prev_.data(), z_prev_.size());
    read_doubles(in, M_.data(), M_.size());
    read_doubles(in, gv_.data(), gv_.size());
    read_doubles(in, ring_.data(), ring_.size());
    const auto since = read_u64(in);
    if (since >= static_cast<std::uint64_t>(kResync))
      throw std::runtime_error("incsfa state: corrupt counters");
    since_resync_ = static_cast<int>(since);
    read_doubles(in, G_.data(), G_.size());
    read_doubles(in, q_.data(), q_.size());
    read_doubles(in, l1_prev_.data(), l1_prev_.size());
    read_block(in, mean_.data(), mean_.size());
    read_block(in, V_.data(), V_.size());
    read_block(in, W_.data(), W_.size());
    ring_sum_ = 0.0;
    for (std::size_t i = 0; i < ring_fill_; ++i) ring_sum_ += ring_[i];
    for (int i = 0; i < k_; ++i)
      if (!std::isfinite(vn2_[i]) || vn2_[i] < 0 || count_[i] < 0)
        throw std::runtime_error("incsfa state: corrupt component data");
  }

 private:
  void check_input(const Eigen::Ref<const Eigen::VectorXf>& x) const {
    if (n_ == 0) throw std::logic_error("incsfa: initialize() was not called");
    if (x.size() != n_)
      throw std::invalid_argument("incsfa: input has " + std::to_string(x.size()) +
                                  " values, expected " + std::to_string(n_));
  }

  /// Vectorised finiteness check (Eigen's allFinite() is a scalar loop): x·0 is NaN for NaN or
  /// ±inf.
  static bool all_finite(const Eigen::Ref<const Eigen::VectorXf>& x) {
    const float* p = x.data();
    const int n = static_cast<int>(x.size());
    float acc = 0.0f;
#pragma omp simd reduction(+ : acc)
    for (int i = 0; i < n; ++i) acc += p[i] * 0.0f;
    return acc == 0.0f;
  }

  static void write_block(std::ostream& out, const T* p, std::size_t n) {
    if constexpr (std::is_same_v<T, double>) {
      write_doubles(out, p, n);
    } else {
      std::vector<double> buf(p, p + n);
      write_doubles(out, buf.data(), n);
    }
  }
  static void read_block(std::istream& in, T* p, std::size_t n) {
    if constexpr (std::is_same_v<T, double>) {
      read_doubles(in, p, n);
    } else {
      std::vector<double> buf(n);
      read_doubles(in, buf.data(), n);
      for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<T>(buf[i]);
    }
  }

  /// CCIPCA's sequential update, in coefficients. With the basis [u0, v_0 .. v_{K-1}] (old
  /// eigenvectors) and its Gram matrix B, the residual r_j is B-coordinates R; component j becomes
  /// v_j' = a_j v_j + b_j r_j (Weng's amnesic average: a = (n−1−l)/n, b = (1+l)/n · r_jᵀv_j /
  /// ‖v_j‖) and the residual is deflated, r_{j+1} = r_j − c_j v_j'. Fills coef_a/b/c, the new Gram
  /// G, p = V'ᵀu0, q = V'ᵀ1.
  void ccipca_coefficients(double uu, double su) {
    const int K = k_;
    B_(0, 0) = uu;
    for (int k = 0; k < K; ++k) {
      B_(0, 1 + k) = B_(1 + k, 0) = static_cast<double>(pv_(k));
    }
    B_.bottomRightCorner(K, K) = G_;
    R_.setZero();
    R_(0) = 1.0;
    Cv_.setZero();
    std::fill(updated_.begin(), updated_.end(), 0);
    for (int j = 0; j < K; ++j) {
      coef_a_(j) = T(1);
      coef_b_(j) = T(0);
      coef_c_(j) = T(0);
      Cv_(1 + j, j) = 1.0;
    }
    for (int j = 0; j < K; ++j) {
      if (count_[j] > 0 && G_(j, j) < kTinyNorm2)
        count_[j] = 0.0;  // decayed to nothing: restart it
      BR_.noalias() = B_ * R_;
      const double rr = std::max(0.0, R_.dot(BR_));
      if (count_[j] == 0.0) {
        // A new component starts from the residual, scaled so that ‖v‖ is its one-sample
        // eigenvalue.
        if (rr > kBirthShare * uu && rr > kTinyNorm2) {
          const double sr = std::sqrt(rr);
          coef_a_(j) = T(0);
          coef_b_(j) = static_cast<T>(sr);
          coef_c_(j) = static_cast<T>(1.0 / sr);
          Cv_.col(j) = sr * R_;
          count_[j] = 1.0;
          updated_[j] = 1;
        }
        break;  // the residual after a new component is zero; later ones start on later samples
      }
      count_[j] += 1.0;
      const double nj = count_[j];
      const double l = std::min(cfg_.amnesic_at(nj), nj - 1.0);
      const double a = (nj - 1.0 - l) / nj;
      const double d = BR_(1 + j);  // r_jᵀ v_j
      const double b = (1.0 + l) / nj * d / std::sqrt(G_(j, j));
      Cv_.col(j) = b * R_;
      Cv_(1 + j, j) += a;
      tmp_.noalias() = B_ * Cv_.col(j);
      const double vv = Cv_.col(j).dot(tmp_);
      const double rv = R_.dot(tmp_);
      const double c = vv > kTinyNorm2 ? rv / vv : 0.0;
      coef_a_(j) = static_cast<T>(a);
      coef_b_(j) = static_cast<T>(b);
      coef_c_(j) = static_cast<T>(c);
      R_ -= c * Cv_.col(j);
      updated_[j] = 1;
    }
    // New Gram matrix, projections and column sums of V' = [u0, V] Cv.
    BC_.noalias() = B_ * Cv_;
    G_.noalias() = Cv_.transpose() * BC_;
    qn_.noalias() = Cv_.bottomRows(K).transpose() * q_;
    q_ = qn_ + su * Cv_.row(0).transpose();
    for (int j = 0; j < K; ++j) {
      proj_[j] = BC_(0, j);
      vn2_[j] = G_(j, j);
    }
  }

  /// Re-computes G = VᵀV and q = Vᵀ1 from the stored eigenvectors (rounding of V drifts from the
  /// carried values otherwise).
  void resync() {
    since_resync_ = 0;
    G_ = (V_.transpose() * V_).template cast<double>();
    q_ = V_.colwise().sum().transpose().template cast<double>();
    for (int j = 0; j < k_; ++j) vn2_[j] = G_(j, j);
  }

  /// Picks the whitening dimensions: components in order, skipping eigenvalues below eigen_floor
  /// times the largest, until their eigenvalues hold variance_share of the total variance or
  /// max_whitening_dim are kept. Fills active_ and the whitened signal z_.
  void choose_active() {
    double lmax = 0.0;
    for (int j = 0; j < k_; ++j)
      if (updated_[j]) lmax = std::max(lmax, std::sqrt(vn2_[j]));
    std::fill(active_.begin(), active_.end(), 0);
    maskv_.setZero();
    z_.setZero();
    double cum = 0.0;
    int kept = 0;
    for (int j = 0; j < k_ && lmax > 0.0; ++j) {
      if (!updated_[j]) continue;
      const double lam = std::sqrt(vn2_[j]);
      if (lam < cfg_.eigen_floor * lmax || lam <= 0.0) continue;
      active_[j] = 1;
      maskv_(j) = 1.0;
      ++kept;
      z_(j) = proj_[j] / std::pow(vn2_[j], 0.75);  // v̂ᵀu0 / √λ, with λ = ‖v‖
      cum += lam;
      if (cum >= cfg_.variance_share * total_var_) break;
    }
    last_active_k_ = kept;
  }

  /// Masks minor component c to the active dimensions and normalises it; restarts it when nothing
  /// is left.
  void mask_normalise(int c) {
    // Only the active part is the feature; inactive entries keep their (random) values as the start
    // of a dimension that becomes active later, so features never coincide by construction.
    const double nrm = M_.col(c).cwiseProduct(maskv_).norm();
    if (nrm > 1e-12 && std::isfinite(nrm)) {
      for (int i = 0; i < k_; ++i)
        if (active_[i]) M_(i, c) /= nrm;
      return;
    }
    // Restart on the (c+1)-th last active dimension: the low-variance end is the likeliest slow
    // guess.
    for (int i = 0; i < k_; ++i)
      if (active_[i]) M_(i, c) = 0.0;
    int seen = 0;
    for (int i = k_ - 1; i >= 0; --i)
      if (active_[i] && seen++ == c) M_(i, c) = 1.0;
    if (seen <= c)
      for (int i = k_ - 1; i >= 0; --i)
        if (active_[i]) {
          M_(i, c) = 1.0;
          break;
        }
  }

  /// Sequential MCA on the time difference ż of the whitened signal.
  void mca(bool continues) {
    const bool same_dims = active_ == active_prev_;
    if (!same_dims)
      for (int c = 0; c < j_; ++c) mask_normalise(c);
    if (continues && have_prev_ && same_dims && last_active_k_ > 0) {
      zd_ = z_ - z_prev_;
      const double zz = zd_.squaredNorm();
      // γ: gamma_factor times a one-component CCIPCA estimate of the largest eigenvalue of E[ż żᵀ].
      double gamma = cfg_.mca_gamma;
      if (gamma <= 0.0) {
        if (gcount_ == 0.0) {
          if (zz > 0.0) {
            gv_ = zd_ * std::sqrt(zz);
            gcount_ = 1.0;
          }
        } else {
          gcount_ += 1.0;
          const double wn = cfg_.new_weight(gcount_);
          const double gn = gv_.norm();
          if (gn > 0.0) gv_ = (1.0 - wn) * gv_ + (wn * zd_.dot(gv_) / gn) * zd_;
        }
        const double lam = gv_.norm();
        gamma = cfg_.gamma_factor * (lam > 0.0 ? lam : 4.0);
      }
      for (int c = 0; c < j_; ++c) {
        auto m = M_.col(c);
        cm_ = zd_ * zd_.dot(m);  // ż is zero outside the active dimensions
        for (int p = 0; p < c; ++p)
          cm_ += (gamma * M_.col(p).cwiseProduct(maskv_).dot(m)) * M_.col(p).cwiseProduct(maskv_);
        // Limit the step so that η‖C_j‖ ≤ 1: a single large jump cannot overturn the component.
        const double cnorm = zz + (c > 0 ? gamma : 0.0);
        const double eta = std::min(cfg_.mca_rate, 1.0 / std::max(cnorm, 1e-300));
        for (int i = 0; i < k_; ++i)
          if (active_[i]) m(i) = (1.5 - eta) * m(i) - eta * cm_(i);
        mask_normalise(c);
      }
    }
    z_prev_ = z_;
    active_prev_ = active_;
    have_prev_ = true;
  }

  /// S = diag(‖v‖^{-3/2}) M over the active components (so W' = V' S), with the sign rule applied:
  /// Σ_i W_ic = Sᵀ(V'ᵀ1) is known from the carried column sums; the band uses the previous ‖W_c‖₁.
  void whitening_times_mca() {
    S_.setZero();
    for (int i = 0; i < k_; ++i)
      if (active_[i])
        for (int c = 0; c < j_; ++c) S_(i, c) = static_cast<T>(M_(i, c) / std::pow(vn2_[i], 0.75));
    if (!cfg_.sign_positive_sum) return;
    for (int c = 0; c < j_; ++c) {
      double sum = 0.0;
      for (int i = 0; i < k_; ++i) sum += static_cast<double>(S_(i, c)) * q_(i);
      if (sum < -kSignBand * l1_prev_[c]) {
        S_.col(c) = -S_.col(c);
        M_.col(c) = -M_.col(c);
      }
    }
  }

  /// Pass 2 for K components: applies v_j ← a_j v_j + b_j r_j, r_{j+1} = r_j − c_j v_j for every
  /// element, and forms W's first column with ‖ΔW‖², Σ W, ‖W‖₁ and y = Wᵀu0 on the way.
  template <int K>
  void pass2(int kd) {
    T la[K > 0 ? K : 1], lb[K > 0 ? K : 1], lc[K > 0 ? K : 1], ls[K > 0 ? K : 1];
    const int kk = K > 0 ? K : kd;
    for (int j = 0; j < kk && K > 0; ++j) {
      la[j] = coef_a_(j);
      lb[j] = coef_b_(j);
      lc[j] = coef_c_(j);
      ls[j] = S_(j, 0);
    }
    const T* ca = K > 0 ? la : coef_a_.data();
    const T* cb = K > 0 ? lb : coef_b_.data();
    const T* cc = K > 0 ? lc : coef_c_.data();
    const T* cs = K > 0 ? ls : S_.col(0).data();
    T* V = V_.data();
    const T* u = u0_.data();
    const T* wo = W_.col(0).data();
    T* wn = Wn_.col(0).data();
    const int n = n_;
    T dm = 0, sum = 0, l1 = 0, y = 0;
#pragma omp simd reduction(+ : dm, sum, l1, y)
    for (int i = 0; i < n; ++i) {
      T r = u[i];
      T w = 0;
      for (int j = 0; j < kk; ++j) {
        const T v = ca[j] * V[static_cast<std::ptrdiff_t>(j) * n + i] + cb[j] * r;
        V[static_cast<std::ptrdiff_t>(j) * n + i] = v;
        r -= cc[j] * v;
        w += cs[j] * v;
      }
      wn[i] = w;
      const T dw = w - wo[i];
      dm += dw * dw;
      sum += w;
      l1 += std::abs(w);
      y += w * u[i];
    }
    delta2_ = static_cast<double>(dm);
    l1_prev_[0] = static_cast<double>(l1);
    y_[0] = static_cast<double>(y);
    (void)sum;
  }

  void apply_pass() {
    switch (k_) {
#define SKILLAB_INCSFA_CASE(N) \
  case N:                      \
    pass2<N>(k_);              \
    break;
      SKILLAB_INCSFA_CASE(1)
      SKILLAB_INCSFA_CASE(2)
      SKILLAB_INCSFA_CASE(3)
      SKILLAB_INCSFA_CASE(4)
      SKILLAB_INCSFA_CASE(5)
      SKILLAB_INCSFA_CASE(6)
      SKILLAB_INCSFA_CASE(7) SKILLAB_INCSFA_CASE(8) SKILLAB_INCSFA_CASE(9) SKILLAB_INCSFA_CASE(10)
          SKILLAB_INCSFA_CASE(11) SKILLAB_INCSFA_CASE(12) SKILLAB_INCSFA_CASE(13)
              SKILLAB_INCSFA_CASE(14) SKILLAB_INCSFA_CASE(15) SKILLAB_INCSFA_CASE(16)
#undef SKILLAB_INCSFA_CASE
                  default : pass2<0>(k_);
    }
    double delta2 = delta2_;
    for (int c = 1; c < j_; ++c) {  // further features: one matrix-vector product each
      Wn_.col(c).noalias() = V_ * S_.col(c);
      delta2 += static_cast<double>((Wn_.col(c) - W_.col(c)).squaredNorm());
      l1_prev_[c] = static_cast<double>(Wn_.col(c).template lpNorm<1>());
      y_[c] = static_cast<double>(Wn_.col(c).dot(u0_));
    }
    W_.swap(Wn_);
    // Recent mean of ‖ΔW‖ over progress_window samples.
    if (ring_fill_ < ring_.size()) ++ring_fill_;
    ring_[ring_pos_] = std::sqrt(delta2);
    ring_pos_ = (ring_pos_ + 1) % ring_.size();
    ring_sum_ = 0.0;
    for (std::size_t i = 0; i < ring_fill_; ++i) ring_sum_ += ring_[i];
  }

  IncSfaConfig cfg_;
  int n_ = 0, k_ = 0, j_ = 0;
  double t_ = 0.0, total_var_ = 0.0;
  Vec mean_, u0_, pv_, coef_a_, coef_b_, coef_c_;
  Mat V_, W_, Wn_, S_;
  Eigen::MatrixXd G_, B_, BC_, Cv_;
  Eigen::VectorXd q_, qn_, R_, BR_, tmp_;
  int since_resync_ = 0;
  double delta2_ = 0.0;
  std::vector<double> l1_prev_, y_;
  std::vector<double> count_, vn2_, proj_;
  std::vector<char> updated_, active_, active_prev_;
  int last_active_k_ = 0;
  Eigen::VectorXd z_, z_prev_, zd_, cm_, gv_, maskv_;
  Eigen::MatrixXd M_;
  double gcount_ = 0.0;
  bool have_prev_ = false;
  std::vector<double> ring_;
  std::size_t ring_pos_ = 0, ring_fill_ = 0;
  double ring_sum_ = 0.0;
};

class IncSfa final : public Encoder {
 public:
  explicit IncSfa(const PluginArgs& args) : cfg_(read_config(args)) {
    if (cfg_.use_double)
      engine_ = std::make_unique<EngineT<double>>(cfg_);
    else
      engine_ = std::make_unique<EngineT<float>>(cfg_);
  }
  void initialize(int input_dim) override { engine_->initialize(input_dim); }
  int input_dim() const override { return engine_->input_dim(); }
  int output_dim() const override { return cfg_.output_dim; }
  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues) override {
    return engine_->update(x, continues);
  }
  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    return engine_->encode(x);
  }
  double progress() const override { return engine_->progress(); }
  void save(std::ostream& out) const override { engine_->save(out); }
  void load(std::istream& in) override { engine_->load(in); }

 private:
  IncSfaConfig cfg_;
  std::unique_ptr<Engine> engine_;
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::Encoder, "incsfa", "0.1.0", skillab::IncSfa)
