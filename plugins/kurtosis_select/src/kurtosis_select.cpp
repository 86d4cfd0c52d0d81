// Encoder stage `kurtosis_select`: keeps running estimates of each input's excess kurtosis and
// outputs the input whose kurtosis is lowest (with hysteresis), unchanged. Meant after an IncSFA
// stage with several outputs: a signal that switches between two levels has excess kurtosis near
// -2, a uniformly spread pose feature about -1.2 and noise about 0 (docs/stand-in-world.md), so the
// choice finds a two-state cause among the slow features without a label.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/io.hpp"

namespace skillab {
namespace {

class KurtosisSelect final : public Encoder {
 public:
  explicit KurtosisSelect(const PluginArgs& args) {
    ConfigReader r(args.config, args.section);
    window_ = r.number("window", 2000, Bounds::at_least(1));
    warmup_ = r.integer("warmup", 500, Bounds::at_least(0));
    hysteresis_ = r.number("hysteresis", 0.3, Bounds::at_least(0));
    r.finish();
  }

  void initialize(int input_dim) override {
    if (input_dim < 1) throw std::invalid_argument("kurtosis_select: needs at least one input");
    dim_ = input_dim;
    moments_.assign(static_cast<std::size_t>(4 * dim_), 0.0);
    n_ = 0;
    chosen_ = 0;
  }
  int input_dim() const override { return dim_; }
  int output_dim() const override { return 1; }

  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool) override {
    check(x);
    ++n_;
    // Plain averages for the first `window` samples, then exponential forgetting over `window`.
    const double w = std::max(1.0 / static_cast<double>(n_), 1.0 / window_);
    for (int j = 0; j < dim_; ++j) {
      const double v = x(j);
      double* m = moments_.data() + 4 * j;
      double p = v;
      for (int k = 0; k < 4; ++k, p *= v) m[k] += w * (p - m[k]);
    }
    if (n_ >= warmup_) {
      const double kc = kurtosis(chosen_);
      int best = chosen_;
      double kb = kc;
      for (int j = 0; j < dim_; ++j)
        if (const double k = kurtosis(j); k < kb) {
          kb = k;
          best = j;
        }
      if (best != chosen_ && (kb < kc - hysteresis_ || !std::isfinite(kc))) chosen_ = best;
    }
    return encode(x);
  }

  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    check(x);
    return Eigen::VectorXd::Constant(1, x(chosen_));
  }

  double progress() const override { return 0.0; }

  /// Excess kurtosis of input j from the running raw moments (NaN while its variance is 0).
  double kurtosis(int j) const {
    const double* m = moments_.data() + 4 * j;
    const double mu = m[0];
    const double var = m[1] - mu * mu;
    if (!(var > 1e-12 * std::max(1.0, m[1]))) return std::numeric_limits<double>::quiet_NaN();
    const double m4 = m[3] - 4 * mu * m[2] + 6 * mu * mu * m[1] - 3 * mu * mu * mu * mu;
    return m4 / (var * var) - 3.0;
  }

  void save(std::ostream& out) const override {
    write_header(out, "kurtosis_select", 1);
    write_f64(out, window_);
    write_f64(out, static_cast<double>(warmup_));
    write_f64(out, hysteresis_);
    write_f64(out, dim_);
    write_f64(out, static_cast<double>(n_));
    write_f64(out, chosen_);
    for (double m : moments_) write_f64(out, m);
  }

  void load(std::istream& in) override {
    read_header(in, "kurtosis_select", 1);
    const double window = read_f64(in), warmup = read_f64(in), hysteresis = read_f64(in);
    auto differs = [](const std::string& what, double stored, double now) {
      return std::runtime_error("kurtosis_select: the state was written with " + what + " " +
                                std::to_string(stored) + ", this configuration has " +
                                std::to_string(now));
    };
    if (window != window_) throw differs("window", window, window_);
    if (warmup != static_cast<double>(warmup_))
      throw differs("warmup", warmup, static_cast<double>(warmup_));
    if (hysteresis != hysteresis_) throw differs("hysteresis", hysteresis, hysteresis_);
    const double dim = read_f64(in), n = read_f64(in), chosen = read_f64(in);
    // The three counts are written as doubles: each must be a whole number in its range before
    // it is converted (a count of 1e300 does not fit in an integer).
    auto whole = [](double v, double below) { return v >= 0 && v < below && v == std::floor(v); };
    if (!whole(dim, 1e6) || dim < 1)
      throw std::runtime_error("kurtosis_select: corrupt state (input dimension " +
                               format_number(dim) + ", expected a whole number from 1 to 999999)");
    if (!whole(chosen, dim))
      throw std::runtime_error("kurtosis_select: corrupt state (chosen input " +
                               format_number(chosen) + " of " + format_number(dim) + ")");
    if (!whole(n, 9007199254740992.0))  // 2^53: every count below is exact in a double
      throw std::runtime_error("kurtosis_select: corrupt state (sample count " + format_number(n) +
                               ")");
    const std::uint64_t need = 4 * static_cast<std::uint64_t>(dim) * 8;
    if (need > remaining_bytes(in))
      throw std::runtime_error("kurtosis_select: corrupt state (claims " + format_number(dim) +
                               " inputs, whose moments need " + std::to_string(need) +
                               " bytes, but only " + std::to_string(remaining_bytes(in)) +
                               " are left)");
    std::vector<double> moments(static_cast<std::size_t>(4 * dim));
    for (double& m : moments) m = read_f64(in);
    dim_ = static_cast<int>(dim);
    n_ = static_cast<std::int64_t>(n);
    chosen_ = static_cast<int>(chosen);
    moments_ = std::move(moments);
  }

 private:
  void check(const Eigen::Ref<const Eigen::VectorXf>& x) const {
    if (dim_ == 0) throw std::logic_error("kurtosis_select: used before initialize()");
    if (x.size() != dim_)
      throw std::invalid_argument("kurtosis_select: input has " + std::to_string(x.size()) +
                                  " values, expected " + std::to_string(dim_));
  }

  double window_ = 2000, hysteresis_ = 0.3;
  std::int64_t warmup_ = 500;
  int dim_ = 0;
  std::int64_t n_ = 0;
  int chosen_ = 0;
  std::vector<double> moments_;  // per input: running E[x], E[x²], E[x³], E[x⁴]
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::Encoder, "kurtosis_select", "1.0.0", skillab::KurtosisSelect)
