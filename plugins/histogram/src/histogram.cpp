// Encoder stage `histogram`: splits the input into `parts` equal consecutive parts (one per camera
// image) and outputs each part's gray-level histogram as shares of its values (each part's bins sum
// to 1). Nothing is learned: update() is encode(). The histogram of an image does not change when
// the view shifts, only when what is seen changes (docs/stand-in-world.md, the moving-head lead).
#include <algorithm>
#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>

#include "skillab/config.hpp"
#include "skillab/encoder.hpp"

namespace skillab {
namespace {

class HistogramEncoder final : public Encoder {
 public:
  explicit HistogramEncoder(const PluginArgs& args) {
    ConfigReader r(args.config, args.section);
    parts_ = static_cast<int>(r.integer("parts", 2, Bounds::range(1, 64)));
    bins_ = static_cast<int>(r.integer("bins", 32, Bounds::range(2, 4096)));
    const auto range = r.numbers("range", {0.0, 1.0}, 2);
    if (!(range[0] < range[1])) r.fail("range", "range must be [low, high] with low < high");
    lo_ = range[0];
    hi_ = range[1];
    binning_ = r.text("binning", "hard", {"hard", "linear"});
    r.finish();
  }

  void initialize(int input_dim) override {
    if (input_dim < parts_ || input_dim % parts_ != 0)
      throw std::invalid_argument("histogram: " + std::to_string(input_dim) +
                                  " inputs cannot be split into " + std::to_string(parts_) +
                                  " equal parts (set `parts` to the number of cameras)");
    input_dim_ = input_dim;
  }
  int input_dim() const override { return input_dim_; }
  int output_dim() const override { return parts_ * bins_; }

  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool) override {
    return encode(x);
  }

  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    if (input_dim_ == 0) throw std::logic_error("histogram: encode() before initialize()");
    if (x.size() != input_dim_)
      throw std::invalid_argument("histogram: input has " + std::to_string(x.size()) +
                                  " values, expected " + std::to_string(input_dim_));
    const int n = input_dim_ / parts_;
    const double scale = bins_ / (hi_ - lo_);
    const double share = 1.0 / n;
    const bool linear = binning_ == "linear";
    Eigen::VectorXd h = Eigen::VectorXd::Zero(output_dim());
    for (int p = 0; p < parts_; ++p) {
      double* out = h.data() + static_cast<std::ptrdiff_t>(p) * bins_;
      const float* in = x.data() + static_cast<std::ptrdiff_t>(p) * n;
      for (int i = 0; i < n; ++i) {
        const double v = in[i];
        if (!std::isfinite(v))
          throw std::invalid_argument("histogram: input " + std::to_string(p * n + i) +
                                      " is not finite");
        const double u = (v - lo_) * scale;  // in bin units, [0, bins] inside the range
        if (!linear) {
          // Clamped as a double: a value far outside the range (u beyond any int) must not be
          // converted to int before it is put into the edge bin.
          const int b = static_cast<int>(std::clamp(std::floor(u), 0.0, bins_ - 1.0));
          out[b] += share;
        } else {
          // Linear binning: the value's weight is split between the two nearest bin centres
          // (centre of bin k at k + 0.5); beyond the outer centres it all goes to the edge bin.
          const double c = u - 0.5;
          if (c <= 0.0) {
            out[0] += share;
          } else if (c >= bins_ - 1) {
            out[bins_ - 1] += share;
          } else {
            const int b = static_cast<int>(c);
            const double f = c - b;
            out[b] += share * (1.0 - f);
            out[b + 1] += share * f;
          }
        }
      }
    }
    return h;
  }

  double progress() const override { return 0.0; }

  void save(std::ostream& out) const override {
    out.precision(std::numeric_limits<double>::max_digits10);
    out << "histogram 1 " << parts_ << ' ' << bins_ << ' ' << lo_ << ' ' << hi_ << ' ' << binning_
        << ' ' << input_dim_ << '\n';
  }

  void load(std::istream& in) override {
    std::string tag, binning;
    int version = 0, parts = 0, bins = 0, input_dim = 0;
    double lo = 0, hi = 0;
    if (!(in >> tag >> version) || tag != "histogram" || version != 1)
      throw std::runtime_error("histogram: not a histogram state (version 1)");
    if (!(in >> parts >> bins >> lo >> hi >> binning >> input_dim))
      throw std::runtime_error("histogram: corrupt state");
    auto differs = [](const std::string& what, const std::string& stored, const std::string& now) {
      return std::runtime_error("histogram: the state was written with " + what + " " + stored +
                                ", this configuration has " + now);
    };
    if (parts != parts_) throw differs("parts", std::to_string(parts), std::to_string(parts_));
    if (bins != bins_) throw differs("bins", std::to_string(bins), std::to_string(bins_));
    if (lo != lo_ || hi != hi_)
      throw differs("range", "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
                    "[" + std::to_string(lo_) + ", " + std::to_string(hi_) + "]");
    if (binning != binning_) throw differs("binning", binning, binning_);
    if (input_dim < parts_ || input_dim % parts_ != 0)
      throw std::runtime_error("histogram: corrupt state (input dimension)");
    input_dim_ = input_dim;
  }

 private:
  int parts_ = 2, bins_ = 32;
  double lo_ = 0.0, hi_ = 1.0;
  std::string binning_ = "hard";
  int input_dim_ = 0;
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::Encoder, "histogram", "1.0.0", skillab::HistogramEncoder)
