// frame_mean: a one-feature encoder for demonstration. y(t) = (mean(x(t)) − m) / s, where m and s
// are the running mean and standard deviation of the frame means seen in training (Welford's
// update). It responds to global brightness changes, e.g. the interactor's arm entering the view.
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>

#include <skillab/encoder.hpp>
#include <skillab/io.hpp>

namespace {

class FrameMean final : public skillab::Encoder {
 public:
  explicit FrameMean(const skillab::PluginArgs& args) {
    skillab::ConfigReader r(args.config, args.section);
    min_std_ = r.number("min_std", 1e-6, skillab::Bounds::positive());  // floor for s
    r.finish();
  }
  void initialize(int input_dim) override {
    if (input_dim <= 0) throw std::invalid_argument("frame_mean: input_dim must be positive");
    dim_ = input_dim;
  }
  int input_dim() const override { return dim_; }
  int output_dim() const override { return 1; }
  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool) override {
    const double v = x.cast<double>().mean();
    ++n_;
    const double d = v - mean_;
    mean_ += d / static_cast<double>(n_);
    m2_ += d * (v - mean_);
    return encode(x);
  }
  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    const double s =
        n_ > 1 ? std::max(std::sqrt(m2_ / static_cast<double>(n_ - 1)), min_std_) : 1.0;
    return Eigen::VectorXd::Constant(1, (x.cast<double>().mean() - mean_) / s);
  }
  double progress() const override { return 0.0; }
  void save(std::ostream& out) const override {
    skillab::write_header(out, "frame_mean", 1);
    skillab::write_u64(out, static_cast<std::uint64_t>(dim_));
    skillab::write_u64(out, n_);
    skillab::write_f64(out, mean_);
    skillab::write_f64(out, m2_);
  }
  void load(std::istream& in) override {
    skillab::read_header(in, "frame_mean", 1);
    dim_ = static_cast<int>(skillab::read_u64(in));
    n_ = skillab::read_u64(in);
    mean_ = skillab::read_f64(in);
    m2_ = skillab::read_f64(in);
  }

 private:
  double min_std_ = 1e-6;
  int dim_ = 0;
  std::uint64_t n_ = 0;
  double mean_ = 0.0, m2_ = 0.0;
};

}  // namespace

SKILLAB_PLUGIN(skillab::Encoder, "frame_mean", "1.0.0", FrameMean)
