// Tests of the residual module encoder (residual_encoder.hpp): what it takes out of a frame, that
// it turns a second module from the first cause to the second, and its saved state.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "plugin_fixture.hpp"
#include "skillab/components.hpp"
#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/residual_encoder.hpp"
#include "skillab/rng.hpp"

namespace skillab {
namespace {

// y = aᵀx: an earlier module whose output is a known linear function of the frame.
class LinearEncoder final : public Encoder {
 public:
  explicit LinearEncoder(Eigen::VectorXd a) : a_(std::move(a)) {}
  void initialize(int) override {}
  int input_dim() const override { return static_cast<int>(a_.size()); }
  int output_dim() const override { return 1; }
  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool) override {
    return encode(x);
  }
  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    return Eigen::VectorXd::Constant(1, a_.dot(x.cast<double>()));
  }
  double progress() const override { return 0.0; }
  void save(std::ostream& out) const override { out << "linear"; }
  void load(std::istream&) override {}

 private:
  Eigen::VectorXd a_;
};

// Counts its updates and keeps the last input it learned from.
class Recorder final : public Encoder {
 public:
  void initialize(int d) override { d_ = d; }
  int input_dim() const override { return d_; }
  int output_dim() const override { return 1; }
  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool) override {
    last = x;
    return Eigen::VectorXd::Zero(1);
  }
  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>&) const override {
    return Eigen::VectorXd::Zero(1);
  }
  double progress() const override { return 0.0; }
  void save(std::ostream&) const override {}
  void load(std::istream&) override {}
  Eigen::VectorXf last;

 private:
  int d_ = 0;
};

// 60 pixels: cause A (slowest, pixels 0-14 bright) and cause B (slower than the noise, pixels
// 30-44 bright), each a two-state signal, over seeded per-sample noise on every pixel.
struct Stream {
  std::vector<Eigen::VectorXf> x;
  std::vector<bool> a, b;
};
Stream two_causes(int n, std::uint64_t seed) {
  Rng rng(seed);
  Stream s;
  bool a = false, b = false;
  for (int t = 0; t < n; ++t) {
    if (rng.uniform() < 0.004) a = !a;
    if (rng.uniform() < 0.02) b = !b;
    Eigen::VectorXf x(60);
    for (int i = 0; i < 60; ++i) x(i) = static_cast<float>(0.3 * rng.uniform());
    for (int i = 0; i < 15; ++i) {
      if (a) x(i) += 0.6f;
      if (b) x(30 + i) += 0.6f;
    }
    s.x.push_back(x);
    s.a.push_back(a);
    s.b.push_back(b);
  }
  return s;
}

struct Made {
  ConfigNode root;
  std::unique_ptr<Components> comps;
};
// Components for `yaml`, held in `m` (they refer to its config, so `m` stays where it is).
Components& components_of(Made& m, const std::string& yaml) {
  m.root = ConfigNode::parse(yaml, "test.yaml");
  m.comps = std::make_unique<Components>(m.root, 5, std::filesystem::temp_directory_path());
  return *m.comps;
}

const char* kIncsfa = "encoder: {plugin: incsfa, max_whitening_dim: 6}";

// Encoder `name` of `cfg`, initialized for 60 pixels and trained on the first `n` samples of `s`.
std::shared_ptr<Encoder> trained(Made& cfg, const std::string& name, const Stream& s, int n) {
  auto e = cfg.comps->make<Encoder>(name);
  e->initialize(60);
  for (int t = 0; t < n; ++t) e->update(s.x[static_cast<std::size_t>(t)], t > 0);
  return e;
}

double agreement(const Encoder& e, const Stream& s, const std::vector<bool>& cause, int from) {
  int agree = 0, n = 0;
  for (std::size_t t = static_cast<std::size_t>(from); t < s.x.size(); ++t, ++n)
    agree += (e.encode(s.x[t])(0) > 0) == cause[t];
  const double r = static_cast<double>(agree) / n;
  return std::max(r, 1.0 - r);
}

TEST(ResidualEncoder, TakesOutTheBatchRegressionOnTheEarlierOutput) {
  // Shows: after a stream, the frames reaching the inner encoder are x − B (y − ȳ) with B the
  // least-squares regression of the frames on the earlier output over that stream (solved in
  // batch here), and every pixel of them is uncorrelated with that output.
  Eigen::VectorXd a = Eigen::VectorXd::Zero(60);
  for (int i = 0; i < 15; ++i) a(i) = 1.0 / 15;
  a(40) = 0.5;
  auto rec = std::make_shared<Recorder>();
  ResidualEncoder r(rec, {std::make_shared<LinearEncoder>(a)});
  r.initialize(60);
  const Stream s = two_causes(3000, 1);
  for (std::size_t t = 0; t < s.x.size(); ++t) r.update(s.x[t], t > 0);
  EXPECT_EQ(r.samples(), 3000);

  // Batch: centre X and y, B = Xcᵀ yc / (ycᵀ yc).
  Eigen::MatrixXd X(3000, 60);
  Eigen::VectorXd y(3000);
  for (int t = 0; t < 3000; ++t) {
    X.row(t) = s.x[static_cast<std::size_t>(t)].cast<double>().transpose();
    y(t) = a.dot(X.row(t).transpose());
  }
  const Eigen::RowVectorXd mx = X.colwise().mean();
  const double my = y.mean();
  const Eigen::MatrixXd Xc = X.rowwise() - mx;
  const Eigen::VectorXd yc = y.array() - my;
  const Eigen::VectorXd b = Xc.transpose() * yc / yc.squaredNorm();

  // The last update's input and encode()'s residual are the batch residual of that frame.
  const Eigen::VectorXd want_last = X.row(2999).transpose() - b * yc(2999);
  EXPECT_LT((rec->last.cast<double>() - want_last).cwiseAbs().maxCoeff(), 1e-4);
  Eigen::MatrixXd R(3000, 60);
  for (int t = 0; t < 3000; ++t)
    R.row(t) = r.residual(s.x[static_cast<std::size_t>(t)]).cast<double>().transpose();
  const Eigen::MatrixXd Rc = R.rowwise() - R.colwise().mean();
  // Correlation of each residual pixel with y: 0 up to float rounding; the raw pixels of cause A
  // correlate strongly.
  for (int i = 0; i < 60; ++i) {
    const double c = Rc.col(i).dot(yc) / std::sqrt(Rc.col(i).squaredNorm() * yc.squaredNorm());
    EXPECT_LT(std::abs(c), 1e-3) << "pixel " << i;
  }
  EXPECT_GT(Xc.col(0).dot(yc) / std::sqrt(Xc.col(0).squaredNorm() * yc.squaredNorm()), 0.5);
}

TEST(ResidualEncoder, ASecondModuleFindsTheSecondCause) {
  // Shows why it exists: a plain incsfa module trained on a stream with two slow causes finds the
  // slower one, A, as the module before it did; the same incsfa behind a residual encoder over
  // that first module finds B (sign agreement on held-out samples).
  Made cfg;
  components_of(cfg, kIncsfa);
  const Stream s = two_causes(12000, 2);
  auto first = trained(cfg, "module1", s, 8000);
  ASSERT_GE(agreement(*first, s, s.a, 8000), 0.95);

  auto plain = cfg.comps->make<Encoder>("module2");
  plain->initialize(60);
  ResidualEncoder second(cfg.comps->make<Encoder>("module2"), {first});
  second.initialize(60);
  for (int t = 0; t < 8000; ++t) {
    plain->update(s.x[static_cast<std::size_t>(t)], t > 0);
    second.update(s.x[static_cast<std::size_t>(t)], t > 0);
  }
  EXPECT_GE(agreement(*plain, s, s.a, 8000), 0.95);
  EXPECT_LT(agreement(*plain, s, s.b, 8000), 0.7);
  EXPECT_GE(agreement(second, s, s.b, 8000), 0.95);
  EXPECT_LT(agreement(second, s, s.a, 8000), 0.7);
}

TEST(ResidualEncoder, ItsStateLoadsAloneWithItsEarlierModules) {
  // Shows: load_module_encoder rebuilds a residual encoder (earlier module included) from its state
  // alone, with identical outputs; a plain state loads as the plain encoder; a truncated or
  // altered state is refused with a message.
  Made cfg;
  components_of(cfg, kIncsfa);
  const Stream s = two_causes(3000, 3);
  auto first = trained(cfg, "module1", s, 2000);
  ResidualEncoder second(cfg.comps->make<Encoder>("module2"), {first});
  second.initialize(60);
  for (int t = 0; t < 2000; ++t) second.update(s.x[static_cast<std::size_t>(t)], t > 0);
  std::ostringstream out(std::ios::binary);
  second.save(out);
  const std::string state = out.str();
  const auto make = [&](bool residual) {
    return residual ? cfg.comps->make_residual_encoder("loaded")
                    : cfg.comps->make<Encoder>("loaded");
  };

  std::istringstream in(state, std::ios::binary);
  EXPECT_TRUE(ResidualEncoder::is_residual_state(in));
  const auto loaded = load_module_encoder(make, in);
  ASSERT_NE(std::dynamic_pointer_cast<ResidualEncoder>(loaded), nullptr);
  for (int t = 2000; t < 2100; ++t)
    ASSERT_EQ(loaded->encode(s.x[static_cast<std::size_t>(t)]),
              second.encode(s.x[static_cast<std::size_t>(t)]))
        << t;

  std::ostringstream plain_out(std::ios::binary);
  first->save(plain_out);
  std::istringstream plain_in(plain_out.str(), std::ios::binary);
  EXPECT_FALSE(ResidualEncoder::is_residual_state(plain_in));
  const auto plain = load_module_encoder(make, plain_in);
  EXPECT_EQ(std::dynamic_pointer_cast<ResidualEncoder>(plain), nullptr);
  EXPECT_EQ(plain->encode(s.x[5]), first->encode(s.x[5]));

  std::istringstream cut(state.substr(0, state.size() / 2), std::ios::binary);
  EXPECT_THROW(load_module_encoder(make, cut), std::runtime_error);
  // Loading into an encoder built over another earlier module is refused.
  auto other = cfg.comps->make<Encoder>("other");
  other->initialize(60);
  ResidualEncoder wrong(cfg.comps->make<Encoder>("module2"), {other});
  wrong.initialize(60);
  std::istringstream again(state, std::ios::binary);
  test::expect_throw_naming<std::runtime_error>([&] { wrong.load(again); },
                                                "other earlier modules");
}

TEST(ResidualEncoder, RefusesWhatCannotWork) {
  // Shows: no earlier module, a missing encoder, or an earlier module of another input size is an
  // error with a message, not a silent plain encoder.
  Made cfg;
  components_of(cfg, kIncsfa);
  EXPECT_THROW(ResidualEncoder(cfg.comps->make<Encoder>("m"), {}), std::invalid_argument);
  EXPECT_THROW(ResidualEncoder(nullptr, {cfg.comps->make<Encoder>("m")}), std::invalid_argument);
  auto first = cfg.comps->make<Encoder>("module1");
  first->initialize(30);
  ResidualEncoder r(cfg.comps->make<Encoder>("module2"), {first});
  EXPECT_THROW(r.initialize(60), std::invalid_argument);
}

TEST(ResidualEncoderSettings, TheResidualMapChangesOnlyTheResidualModules) {
  // Shows: `encoder.residual` is merged over the encoder section for make_residual_encoder() only
  // (incsfa refuses to load a state written with another max_whitening_dim, which tells the two
  // apart), the plain encoder and the plugin name ignore it, and bad maps are errors that name it.
  Made m;
  Components& c = components_of(
      m, "encoder: {plugin: incsfa, max_whitening_dim: 4, residual: {max_whitening_dim: 6}}");
  EXPECT_TRUE(c.has_residual_encoder());
  EXPECT_EQ(c.plugin_name(PluginKind::Encoder), "incsfa");
  auto plain = c.make<Encoder>("a");
  auto wide = c.make_residual_encoder("a");
  plain->initialize(60);
  wide->initialize(60);
  const Stream s = two_causes(50, 4);
  for (int t = 0; t < 50; ++t) {
    plain->update(s.x[static_cast<std::size_t>(t)], t > 0);
    wide->update(s.x[static_cast<std::size_t>(t)], t > 0);
  }
  std::ostringstream ws(std::ios::binary);
  wide->save(ws);
  auto reader = c.make<Encoder>("b");
  std::istringstream in(ws.str(), std::ios::binary);
  EXPECT_THROW(reader->load(in), std::runtime_error);  // written with 6 dims, read with 4
  auto wide_reader = c.make_residual_encoder("b");
  std::istringstream again(ws.str(), std::ios::binary);
  EXPECT_NO_THROW(wide_reader->load(again));

  Made none;
  EXPECT_FALSE(components_of(none, "encoder: {plugin: incsfa}").has_residual_encoder());

  const auto residual_of = [](const std::string& yaml) {
    Made made;
    components_of(made, yaml).make_residual_encoder("x");
  };
  test::expect_config_error(residual_of, "encoder: {plugin: incsfa, residual: 20}",
                            "encoder.residual must be a map");
  test::expect_config_error(residual_of, "encoder: {plugin: incsfa, residual: {plugin: ccipca}}",
                            "encoder.residual.plugin");
  test::expect_config_error(residual_of, "encoder: {plugin: incsfa, residual: {max_whitening: 20}}",
                            "encoder.residual");
  Made typo;
  Components& ct = components_of(typo, "encoder: {plugin: incsfa, residual: {max_whitening: 20}}");
  EXPECT_NO_THROW(ct.make<Encoder>("x"));  // the plain encoder does not read the map
}

}  // namespace
}  // namespace skillab
