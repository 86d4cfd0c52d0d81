// Tests of the `batch_sfa` encoder plugin (loaded from its shared object): Wiskott's toy signal and
// 7500-pixel noisy images with a hidden two-state cause, against an SFA computed here with Eigen's
// solvers; rank-deficient input (constant and duplicated dimensions); save/load; configuration
// errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>

#include <Eigen/Dense>

#include "plugin_fixture.hpp"
#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace skillab {
namespace {

PluginLoader& loader() { return test::plugin_loader(); }

std::shared_ptr<Encoder> make(const std::string& yaml) {
  return test::make_plugin<Encoder>("batch_sfa", yaml, "encoder");
}

double corr(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::ArrayXd x = a.array() - a.mean(), y = b.array() - b.mean();
  return (x * y).sum() / std::sqrt((x * x).sum() * (y * y).sum());
}

/// Reference: full-rank batch SFA on the rows of X (covariance eigenproblem, all dimensions
/// whitened).
Eigen::VectorXd reference_sfa(const Eigen::MatrixXd& X) {
  const Eigen::MatrixXd Xc = X.rowwise() - X.colwise().mean();
  const long n = Xc.rows();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(
      (Xc.bottomRows(n - 1) - Xc.topRows(n - 1)).transpose() *
          (Xc.bottomRows(n - 1) - Xc.topRows(n - 1)) / double(n - 1),
      Xc.transpose() * Xc / double(n));  // Ȧ w = λ A w
  return es.eigenvectors().col(0);
}

Eigen::VectorXf toy(double t) {
  const double x1 = std::sin(t) + std::pow(std::cos(11.0 * t), 2);
  const double x2 = std::cos(11.0 * t);
  Eigen::VectorXf v(5);
  v << float(x1), float(x2), float(x1 * x1), float(x1 * x2), float(x2 * x2);
  return v;
}
constexpr double kDt = 2.0 * std::numbers::pi / 100.0;

/// Runs `n` toy samples (optionally padded with constant and duplicated dimensions) through `enc`
/// and returns |corr(y, sin t)| over the next 400 samples, encoded by the final fit.
double toy_score(Encoder& enc, int n, bool rank_deficient, Eigen::VectorXd* y_out = nullptr,
                 Eigen::MatrixXd* x_out = nullptr) {
  auto sample = [&](double t) {
    const Eigen::VectorXf b = toy(t);
    if (!rank_deficient) return b;
    Eigen::VectorXf x(13);
    x << b, 0.7f, 0.7f, -2.0f, b;  // three constant dimensions, then the five again
    return x;
  };
  enc.initialize(rank_deficient ? 13 : 5);
  for (int i = 0; i < n; ++i) enc.update(sample(i * kDt), i > 0);
  Eigen::VectorXd y(400), s(400);
  if (x_out) x_out->resize(400, 5);
  for (int i = 0; i < 400; ++i) {
    const double t = (n + i) * kDt;
    const Eigen::VectorXd out = enc.encode(sample(t));
    EXPECT_TRUE(out.allFinite());
    y(i) = out(0);
    s(i) = std::sin(t);
    if (x_out) x_out->row(i) = toy(t).cast<double>().transpose();
  }
  if (y_out) *y_out = y;
  return std::abs(corr(y, s));
}

// On Wiskott's toy signal the slowest feature over all data seen and over a sliding window matches
// sin t
// (|r| ≥ 0.98) and the SFA computed here (|r| ≥ 0.999).
TEST(BatchSfa, ToySignalGivesSinT) {
  for (const char* yaml : {"window: 0\nrefit_every: 400\nvariance_share: 1.0\n",
                           "window: 400\nrefit_every: 100\nvariance_share: 1.0\n"}) {
    auto enc = make(yaml);
    Eigen::VectorXd y;
    Eigen::MatrixXd X;
    const double score = toy_score(*enc, 800, false, &y, &X);
    EXPECT_GE(score, 0.98) << yaml;
    const Eigen::VectorXd yr = (X.rowwise() - X.colwise().mean()) * reference_sfa(X);
    EXPECT_GE(std::abs(corr(y, yr)), 0.999) << yaml;
    EXPECT_GT(enc->progress(), 0.0);
  }
}

// Rank-deficient input (three constant and five duplicated dimensions) gives the same slow feature,
// finite, with no exception, both over all data and over a window; an all-constant input gives zero
// output.
TEST(BatchSfa, RankDeficientInputIsHandled) {
  for (const char* yaml : {"window: 0\nrefit_every: 400\nvariance_share: 1.0\n",
                           "window: 400\nrefit_every: 100\nvariance_share: 1.0\n"}) {
    auto enc = make(yaml);
    EXPECT_GE(toy_score(*enc, 800, true), 0.98) << yaml;
  }
  auto enc = make("window: 50\nrefit_every: 10\n");
  enc->initialize(8);
  for (int i = 0; i < 100; ++i) {
    const Eigen::VectorXd y = enc->update(Eigen::VectorXf::Constant(8, 0.5f), true);
    ASSERT_TRUE(y.allFinite());
    EXPECT_EQ(y(0), 0.0);
  }
  EXPECT_TRUE(std::isfinite(enc->progress()));
  // Snapshot formulation (window < I): constant input, then input of rank two in 50 dimensions.
  auto g = make("window: 20\nrefit_every: 5\nvariance_share: 1.0\n");
  g->initialize(50);
  for (int i = 0; i < 40; ++i)
    ASSERT_TRUE(g->update(Eigen::VectorXf::Constant(50, 0.5f), true).allFinite());
  const Eigen::VectorXf d1 = Eigen::VectorXf::LinSpaced(50, 0.0f, 1.0f),
                        d2 = Eigen::VectorXf::Ones(50);
  auto mixed = [&](int i) {
    return Eigen::VectorXf(float(std::sin(0.05 * i)) * d1 + float(std::cos(2.5 * i)) * d2);
  };
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(g->update(mixed(i), true).allFinite()) << i;
  Eigen::VectorXd y(20), s(20);  // the last window, encoded by the final fit
  for (int i = 80; i < 100; ++i) {
    y(i - 80) = g->encode(mixed(i))(0);
    s(i - 80) = std::sin(0.05 * i);
  }
  EXPECT_GE(std::abs(corr(y, s)), 0.98);
}

/// Noisy 75 x 100 images in which a bright square appears and disappears (a two-state Markov
/// cause). With `degenerate`, the top rows are constant and the bottom rows duplicate the rows
/// above them.
struct SquareStream {
  static constexpr int kW = 100, kH = 75, kDim = kW * kH;
  Rng rng;
  bool on = false, degenerate = false;
  SquareStream(std::uint64_t seed, bool deg) : rng(seed), degenerate(deg) {}
  Eigen::VectorXf next() {
    if (rng.bernoulli(0.02)) on = !on;
    Eigen::VectorXf x(kDim);
    for (int i = 0; i < kDim; ++i) x(i) = float(0.5 + 0.2 * rng.normal());
    if (on)
      for (int r = 30; r < 42; ++r)
        for (int c = 40; c < 52; ++c) x(r * kW + c) += 0.4f;
    if (degenerate) {
      x.head(10 * kW).setConstant(0.3f);                               // constant pixels
      x.tail(10 * kW) = Eigen::VectorXf(x.segment(55 * kW, 10 * kW));  // duplicated pixels
    }
    return x;
  }
};

// On 7500-pixel noisy images (snapshot formulation: window < I) the first feature separates the two
// hidden states by its sign on ≥ 99 % of held-out frames (positive while the square is shown), also
// with constant and duplicated pixels.
TEST(BatchSfa, SquareImagesGiveStepFeature) {
  for (bool degenerate : {false, true}) {
    SquareStream train(21, degenerate), test(22, degenerate);
    auto enc = make("window: 600\nrefit_every: 600\n");
    enc->initialize(SquareStream::kDim);
    for (int i = 0; i < 600; ++i) enc->update(train.next(), i > 0);
    int agree = 0;
    Eigen::VectorXd y(800), st(800);
    for (int i = 0; i < 800; ++i) {
      const Eigen::VectorXd out = enc->encode(test.next());
      ASSERT_TRUE(out.allFinite());
      y(i) = out(0);
      st(i) = test.on;
      agree += (out(0) > 0) == test.on;
    }
    std::printf("[ batch_sfa ] square images%s: agreement %.4f\n",
                degenerate ? " (degenerate)" : "", agree / 800.0);
    EXPECT_GE(agree / 800.0, 0.99);
    EXPECT_GE(std::abs(corr(y, st)), 0.95);
  }
}

// A restored module gives bit-identical outputs, and refits after the restore match the original's.
TEST(BatchSfa, SaveLoadRoundTripIsExact) {
  for (const char* yaml : {"window: 0\nrefit_every: 50\noutput_dim: 2\n",
                           "window: 60\nrefit_every: 25\n", "window: 20\nrefit_every: 10\n"}) {
    auto a = make(yaml);
    a->initialize(30);
    Rng rng(4);
    auto sample = [&](int t) {
      Eigen::VectorXf x(30);
      for (int i = 0; i < 30; ++i)
        x(i) = float(std::sin(0.02 * t * (1 + i % 5)) + 0.2 * rng.normal());
      return x;
    };
    for (int t = 0; t < 137; ++t) a->update(sample(t), t % 40 != 0);
    std::stringstream ss;
    a->save(ss);
    auto b = make(yaml);
    b->load(ss);
    for (int t = 137; t < 160; ++t) {
      const Eigen::VectorXf x = sample(t);
      ASSERT_EQ(a->encode(x), b->encode(x)) << yaml;
    }
    for (int t = 160; t < 300; ++t) {
      const Eigen::VectorXf x = sample(t);
      ASSERT_EQ(a->update(x, true), b->update(x, true)) << yaml << " t " << t;
    }
    EXPECT_EQ(a->progress(), b->progress());
    std::stringstream other(ss.str());
    auto c = make("window: 7\n");
    EXPECT_THROW(c->load(other), std::runtime_error);
  }
}

// A counter beyond the int it is kept in (the whitening dimension: 2^32 + 1, which an unchecked
// conversion would read as 1) is a corrupt state, not a silently different one.
TEST(BatchSfa, LoadRefusesACounterBeyondItsRange) {
  const char* yaml = "window: 20\nrefit_every: 10\n";
  auto a = make(yaml);
  a->initialize(6);
  for (int t = 0; t < 30; ++t)
    a->update(Eigen::VectorXf::LinSpaced(6, 0, 1) * float(std::sin(0.3 * t)), t > 0);
  std::stringstream ss;
  a->save(ss);
  std::string blob = ss.str();
  // After the header: n, j, window, cap, progress window, head, size, seen, since, fitted, then
  // the whitening dimension.
  std::uint64_t tag = 0;
  for (int i = 0; i < 8; ++i) tag |= std::uint64_t(static_cast<unsigned char>(blob[i])) << (8 * i);
  const std::size_t at = 8 + tag + 8 + 8 * 10;
  const std::uint64_t claim = (std::uint64_t{1} << 32) + 1;
  for (int i = 0; i < 8; ++i) blob[at + i] = static_cast<char>((claim >> (8 * i)) & 0xff);
  std::stringstream in(blob);
  try {
    make(yaml)->load(in);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("batch_sfa state: corrupt counters"), std::string::npos)
        << e.what();
  }
}

// Configuration errors throw ConfigError with the file and line; an input too large for the moment
// matrices is refused at initialize().
TEST(BatchSfa, ConfigValidation) {
  try {
    make("window: 100\nrefit_evry: 10\n");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("test.yaml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("refit_every"), std::string::npos) << m;
  }
  try {
    make("window: 2\n");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml:1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make("eigen_floor: -1\n"), ConfigError);
  auto enc = make("window: 0\nmax_covariance_dim: 100\n");
  EXPECT_THROW(enc->initialize(101), std::invalid_argument);
  enc->initialize(100);
  EXPECT_THROW(enc->update(Eigen::VectorXf::Zero(3), true), std::invalid_argument);
}

// The shipped group file configs/encoder/batch_sfa.yaml names the plugin and only keys it accepts.
TEST(BatchSfa, GroupFileIsValid) {
  ConfigNode cfg =
      ConfigNode::load_file(std::string(SKILLAB_TEST_CONFIG_DIR) + "/encoder/batch_sfa.yaml");
  ASSERT_NE(cfg.find("plugin"), nullptr);
  EXPECT_EQ(cfg.find("plugin")->as_string(), "batch_sfa");
  cfg.erase("plugin");
  PluginArgs args;
  args.config = &cfg;
  args.section = "encoder";
  auto enc = loader().create<Encoder>("batch_sfa", args);
  enc->initialize(16);
  EXPECT_EQ(enc->output_dim(), 1);
}

}  // namespace
}  // namespace skillab
