// Encoder stage `quadratic`: the degree-2 expansion of its input, x -> [x_i (optional), x_i x_j for
// i <= j], as in quadratic SFA (Wiskott & Sejnowski 2002). Nothing is learned: update() is
// encode(). After a whitening stage of K dimensions it turns a linear slow-feature stage into a
// quadratic one over those K dimensions (configs/encoder/ccipca_quadratic_sfa.yaml).
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>

#include "skillab/config.hpp"
#include "skillab/encoder.hpp"

namespace skillab {
namespace {

class QuadraticEncoder final : public Encoder {
 public:
  explicit QuadraticEncoder(const PluginArgs& args) {
    ConfigReader r(args.config, args.section);
    linear_ = r.flag("linear", true);
    max_input_dim_ = r.int_value("max_input_dim", 64, Bounds::range(1, 1024));
    r.finish();
  }

  void initialize(int input_dim) override {
    if (input_dim < 1 || input_dim > max_input_dim_)
      throw std::invalid_argument(
          "quadratic: " + std::to_string(input_dim) + " inputs, at most max_input_dim = " +
          std::to_string(max_input_dim_) + " (the output grows as K²/2: put a whitening stage " +
          "that keeps few dimensions before it, e.g. ccipca with output_dim 10)");
    input_dim_ = input_dim;
  }
  int input_dim() const override { return input_dim_; }
  int output_dim() const override { return output_size(input_dim_); }

  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool) override {
    return encode(x);
  }

  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    if (input_dim_ == 0) throw std::logic_error("quadratic: encode() before initialize()");
    if (x.size() != input_dim_)
      throw std::invalid_argument("quadratic: input has " + std::to_string(x.size()) +
                                  " values, expected " + std::to_string(input_dim_));
    Eigen::VectorXd y(output_dim());
    Eigen::Index k = 0;
    if (linear_)
      for (int i = 0; i < input_dim_; ++i) y(k++) = x(i);
    for (int i = 0; i < input_dim_; ++i) {
      const double xi = x(i);
      for (int j = i; j < input_dim_; ++j) y(k++) = xi * static_cast<double>(x(j));
    }
    return y;
  }

  double progress() const override { return 0.0; }

  void save(std::ostream& out) const override {
    out << "quadratic 1 " << (linear_ ? 1 : 0) << ' ' << max_input_dim_ << ' ' << input_dim_
        << '\n';
  }

  void load(std::istream& in) override {
    std::string tag;
    int version = 0, linear = -1, max_input_dim = 0, input_dim = 0;
    if (!(in >> tag >> version) || tag != "quadratic" || version != 1)
      throw std::runtime_error("quadratic: not a quadratic state (version 1)");
    if (!(in >> linear >> max_input_dim >> input_dim) || (linear != 0 && linear != 1))
      throw std::runtime_error("quadratic: corrupt state");
    if ((linear == 1) != linear_)
      throw std::runtime_error(std::string("quadratic: the state was written with linear ") +
                               (linear ? "true" : "false") + ", this configuration has " +
                               (linear_ ? "true" : "false"));
    if (input_dim < 1 || input_dim > max_input_dim_)
      throw std::runtime_error("quadratic: the state has " + std::to_string(input_dim) +
                               " inputs, this configuration takes at most max_input_dim = " +
                               std::to_string(max_input_dim_));
    input_dim_ = input_dim;
  }

 private:
  int output_size(int d) const { return d == 0 ? 0 : (linear_ ? d : 0) + d * (d + 1) / 2; }

  bool linear_ = true;
  int max_input_dim_ = 64;
  int input_dim_ = 0;
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::Encoder, "quadratic", "1.0.0", skillab::QuadraticEncoder)
