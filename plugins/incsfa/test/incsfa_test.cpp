// Tests of the `incsfa` encoder plugin (loaded from its shared object) against batch SFA computed
// here with Eigen's solvers, on Wiskott's toy signal and on 7500-pixel noisy images with a hidden
// two-state cause.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "plugin_fixture.hpp"
#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace skillab {
namespace {

PluginLoader& loader() { return test::plugin_loader(); }

std::shared_ptr<Encoder> make(const std::string& yaml, std::uint64_t seed = 1) {
  return test::make_plugin<Encoder>("incsfa", yaml, "encoder", seed);
}

double corr(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::ArrayXd x = a.array() - a.mean(), y = b.array() - b.mean();
  return (x * y).sum() / std::sqrt((x * x).sum() * (y * y).sum());
}

/// Reference batch SFA (in double, Eigen's eigensolvers): rows of X are samples; returns the
/// input-space weights of the slowest feature (applied to X minus its column mean) with at most
/// `max_dims` whitening dimensions.
Eigen::VectorXd batch_sfa(const Eigen::MatrixXd& X, int max_dims) {
  const Eigen::RowVectorXd mu = X.colwise().mean();
  const Eigen::MatrixXd Xc = X.rowwise() - mu;
  const long n = Xc.rows();
  Eigen::MatrixXd P;  // I x K whitening
  if (Xc.cols() <= n) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es((Xc.transpose() * Xc) / double(n));
    const long I = Xc.cols();
    const int k = std::min<int>(max_dims, static_cast<int>(I));
    P.resize(I, k);
    for (int j = 0; j < k; ++j)
      P.col(j) = es.eigenvectors().col(I - 1 - j) / std::sqrt(es.eigenvalues()(I - 1 - j));
  } else {  // snapshot PCA through the n x n Gram matrix
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Xc * Xc.transpose());
    const int k = max_dims;
    P.resize(Xc.cols(), k);
    for (int j = 0; j < k; ++j) {
      const double s2 = es.eigenvalues()(n - 1 - j);  // σ², eigenvalue of the covariance is σ²/n
      P.col(j) = Xc.transpose() * es.eigenvectors().col(n - 1 - j) * (std::sqrt(double(n)) / s2);
    }
  }
  const Eigen::MatrixXd Z = Xc * P;
  const Eigen::MatrixXd Zd = Z.bottomRows(n - 1) - Z.topRows(n - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ed((Zd.transpose() * Zd) / double(n - 1));
  return P * ed.eigenvectors().col(0);
}

/// Wiskott's toy signal, quadratically expanded: [x1, x2, x1², x1 x2, x2²].
Eigen::VectorXf toy(double t) {
  const double x1 = std::sin(t) + std::pow(std::cos(11.0 * t), 2);
  const double x2 = std::cos(11.0 * t);
  Eigen::VectorXf v(5);
  v << float(x1), float(x2), float(x1 * x1), float(x1 * x2), float(x2 * x2);
  return v;
}

constexpr int kPeriod = 100;  // samples per period of sin t
constexpr double kDt = 2.0 * std::numbers::pi / kPeriod;

// On the toy signal, batch SFA and IncSFA both recover sin t (|r| ≥ 0.98); reports how many samples
// IncSFA needs (checked every 50 samples on a held-out stretch), in float, in double, and with the
// three-segment amnesic schedule.
TEST(IncSfa, ToySignalMatchesBatchSfaAndSinT) {
  // One period of test data.
  Eigen::MatrixXd Xtest(kPeriod * 4, 5);
  Eigen::VectorXd sin_t(kPeriod * 4);
  for (int i = 0; i < Xtest.rows(); ++i) {
    const double t = 1000.0 + i * kDt;
    Xtest.row(i) = toy(t).cast<double>().transpose();
    sin_t(i) = std::sin(t);
  }
  const Eigen::VectorXd wb = batch_sfa(Xtest, 5);
  const Eigen::VectorXd yb = (Xtest.rowwise() - Xtest.colwise().mean()) * wb;
  EXPECT_GE(std::abs(corr(yb, sin_t)), 0.98) << "batch SFA reference";

  const std::pair<std::string, std::string> cases[] = {
      {"float", "precision: float\n"},
      {"double", "precision: double\n"},
      {"float_three_segment", "precision: float\namnesic_schedule: three_segment\n"}};
  for (const auto& [label, yaml] : cases) {
    auto enc = make("variance_share: 1.0\n" + yaml);
    enc->initialize(5);
    int reached = -1;
    double last = 0.0;
    const int total = 20000;
    for (int i = 0; i < total; ++i) {
      enc->update(toy(i * kDt), i > 0);
      if ((i + 1) % 50 == 0) {
        Eigen::VectorXd y(Xtest.rows());
        for (int r = 0; r < Xtest.rows(); ++r)
          y(r) = enc->encode(Xtest.row(r).transpose().cast<float>())(0);
        last = std::abs(corr(y, sin_t));
        if (last >= 0.98 && reached < 0) reached = i + 1;
        if (last < 0.98) reached = -1;  // must stay above once reached
        ASSERT_TRUE(y.allFinite());
      }
    }
    std::printf("[ incsfa ] %s: |corr(y, sin t)| >= 0.98 from %d samples on (final %.4f)\n",
                label.c_str(), reached, last);
    RecordProperty("samples_to_0.98_" + label, reached);
    EXPECT_GE(last, 0.98);
    EXPECT_GT(reached, 0);
    EXPECT_LE(reached, 15000);
    EXPECT_GT(enc->progress(), 0.0);
  }
}

/// Noisy 75 x 100 images in which a bright square appears and disappears (a two-state Markov
/// cause).
struct SquareStream {
  static constexpr int kW = 100, kH = 75, kDim = kW * kH;
  Rng rng;
  bool on = false;
  explicit SquareStream(std::uint64_t seed) : rng(seed) {}
  Eigen::VectorXf next() {
    if (rng.bernoulli(0.02)) on = !on;
    Eigen::VectorXf x(kDim);
    for (int i = 0; i < kDim; ++i) x(i) = float(0.5 + 0.2 * rng.normal());
    if (on)
      for (int r = 30; r < 42; ++r)
        for (int c = 40; c < 52; ++c) x(r * kW + c) += 0.4f;
    return x;
  }
};

// On 7500-pixel noisy images, the first IncSFA feature is a step function of the hidden state: its
// sign (positive while the square is shown, by the sign convention) agrees with the state on ≥ 99 %
// of held-out frames, as does batch SFA computed here.
TEST(IncSfa, SquareImagesGiveStepFeature) {
  SquareStream train(11), test(12);
  auto enc = make("{}");
  enc->initialize(SquareStream::kDim);
  Eigen::MatrixXd Xb(800, SquareStream::kDim);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::VectorXf x = train.next();
    if (i < Xb.rows()) Xb.row(i) = x.cast<double>().transpose();
    enc->update(x, i > 0);
  }
  const Eigen::VectorXd wb = batch_sfa(Xb, 10);
  const Eigen::RowVectorXd mu = Xb.colwise().mean();
  const int n = 1000;
  int agree = 0, agree_b = 0;
  Eigen::VectorXd y(n), yb(n), state(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXf x = test.next();
    y(i) = enc->encode(x)(0);
    yb(i) = (x.cast<double>().transpose() - mu).dot(wb);
    state(i) = test.on ? 1.0 : -1.0;
    agree += (y(i) > 0) == test.on;
    agree_b += (yb(i) > 0) == test.on;
  }
  const double a = double(agree) / n;
  const double ab = std::max(double(agree_b) / n, 1.0 - double(agree_b) / n);
  std::printf(
      "[ incsfa ] square images: agreement %.4f (batch reference %.4f), corr with batch %.4f\n", a,
      ab, corr(y, yb));
  EXPECT_GE(a, 0.99);   // sign convention: positive while the (bright) square is shown
  EXPECT_GE(ab, 0.99);  // the batch reference's sign is arbitrary
  EXPECT_GE(std::abs(corr(y, state)), 0.95);  // a step function of the state
}

// A frozen module restored from save() gives bit-identical outputs, and continued learning from the
// restored state matches continued learning of the original.
TEST(IncSfa, SaveLoadRoundTripIsExact) {
  for (const char* precision : {"float", "double"}) {
    const std::string yaml = std::string("output_dim: 2\nprecision: ") + precision + "\n";
    auto a = make(yaml);
    a->initialize(40);
    Rng rng(5);
    auto sample = [&](int t) {
      Eigen::VectorXf x(40);
      for (int i = 0; i < 40; ++i)
        x(i) = float(std::sin(0.01 * t * (1 + i % 7)) + 0.3 * rng.normal());
      return x;
    };
    for (int t = 0; t < 500; ++t) a->update(sample(t), t % 100 != 0);
    std::stringstream ss;
    a->save(ss);
    auto b = make(yaml, 99);  // a different seed: everything must come from the state
    b->load(ss);
    EXPECT_EQ(b->input_dim(), 40);
    EXPECT_EQ(a->progress(), b->progress());
    for (int t = 500; t < 700; ++t) {
      const Eigen::VectorXf x = sample(t);
      ASSERT_EQ(a->encode(x), b->encode(x)) << precision;
    }
    for (int t = 700; t < 800; ++t) {
      const Eigen::VectorXf x = sample(t);
      ASSERT_EQ(a->update(x, true), b->update(x, true)) << precision;
    }
  }
}

// load() refuses a state written under another configuration or cut short, with a message saying
// why.
TEST(IncSfa, LoadRejectsIncompatibleOrTruncatedState) {
  auto a = make("output_dim: 2\n");
  a->initialize(12);
  Eigen::VectorXf x = Eigen::VectorXf::LinSpaced(12, 0, 1);
  for (int t = 0; t < 20; ++t) a->update(x * float(std::sin(t)), true);
  std::stringstream ss;
  a->save(ss);
  const std::string blob = ss.str();
  {
    std::stringstream in(blob);
    auto b = make("output_dim: 1\n");
    try {
      b->load(in);
      FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("output_dim"), std::string::npos) << e.what();
    }
  }
  {
    std::stringstream in(blob);
    auto b = make("output_dim: 2\nprecision: double\n");
    EXPECT_THROW(b->load(in), std::runtime_error);
  }
  {
    std::stringstream in(blob.substr(0, blob.size() / 2));
    auto b = make("output_dim: 2\n");
    EXPECT_THROW(b->load(in), std::runtime_error);
  }
}

// A state claiming more inputs than its bytes can hold is refused, naming the claim, before
// anything is allocated for those inputs (2^30 inputs used to take 32 s, then bad_alloc).
TEST(IncSfa, LoadRefusesAnInputCountItsBytesCannotHold) {
  auto a = make("output_dim: 2\n");
  a->initialize(12);
  Eigen::VectorXf x = Eigen::VectorXf::LinSpaced(12, 0, 1);
  for (int t = 0; t < 20; ++t) a->update(x * float(std::sin(t)), true);
  std::stringstream ss;
  a->save(ss);
  std::string blob = ss.str();
  // After the header: the input count.
  skillab::test::patch_u64(blob, skillab::test::after_header(blob), 100000);
  std::stringstream in(blob);
  auto b = make("output_dim: 2\n");
  try {
    b->load(in);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("incsfa state: claims 100000 inputs"), std::string::npos)
        << e.what();
  }
}

// A counter beyond the int it is kept in (the active whitening dimensions: 2^32 + 1, which an
// unchecked conversion would read as 1) is a corrupt state, not a silently different one.
TEST(IncSfa, LoadRefusesACounterBeyondItsRange) {
  auto a = make("output_dim: 2\n");
  a->initialize(12);
  Eigen::VectorXf x = Eigen::VectorXf::LinSpaced(12, 0, 1);
  for (int t = 0; t < 20; ++t) a->update(x * float(std::sin(t)), true);
  std::stringstream ss;
  a->save(ss);
  std::string blob = ss.str();
  // After the header: 5 dimension words, 3 doubles, have_prev, ring_pos, ring_fill, then the
  // active dimensions' count.
  skillab::test::patch_u64(blob, skillab::test::after_header(blob) + 8 * 11,
                           (std::uint64_t{1} << 32) + 1);
  std::stringstream in(blob);
  try {
    make("output_dim: 2\n")->load(in);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("incsfa state: corrupt counters"), std::string::npos)
        << e.what();
  }
}

// Constant pixels and duplicated pixels (rank-deficient input) give finite outputs, and a stream
// restart (continues = false) is accepted at any time.
TEST(IncSfa, RankDeficientInputStaysFinite) {
  auto enc = make("variance_share: 1.0\n");
  enc->initialize(30);
  Rng rng(3);
  for (int t = 0; t < 3000; ++t) {
    Eigen::VectorXf x = Eigen::VectorXf::Constant(30, 0.25f);  // constant pixels
    const float s = float(std::sin(0.05 * t)), f = float(rng.normal());
    for (int i = 0; i < 10; ++i) {
      x(i) = s;       // ten copies of a slow signal
      x(10 + i) = f;  // ten copies of a fast one
    }
    const Eigen::VectorXd y = enc->update(x, t % 500 != 0);
    ASSERT_TRUE(y.allFinite()) << "sample " << t;
  }
  Eigen::VectorXf probe = Eigen::VectorXf::Constant(30, 0.25f);
  probe.head(10).setConstant(1.0f);
  EXPECT_TRUE(enc->encode(probe).allFinite());
  EXPECT_TRUE(std::isfinite(enc->progress()));
}

// Configuration errors (unknown key, out-of-range value, bad choice) throw ConfigError naming the
// file, line and key.
TEST(IncSfa, ConfigValidation) {
  try {
    make("mca_rate: 0.02\nmca_rat: 0.01\n");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("test.yaml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("mca_rat"), std::string::npos) << m;
    EXPECT_NE(m.find("mca_rate"), std::string::npos) << m;  // the suggestion
  }
  try {
    make("output_dim: 1\nvariance_share: 1.5\n");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("test.yaml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("variance_share"), std::string::npos) << m;
  }
  EXPECT_THROW(make("precision: half\n"), ConfigError);
  EXPECT_THROW(make("max_whitening_dim: 0\n"), ConfigError);
  EXPECT_THROW(make("amnesic_schedule: three_segment\namnesic_t1: 300\n"), ConfigError);
  auto enc = make("amnesic_schedule: three_segment\n");
  EXPECT_THROW(enc->initialize(0), std::invalid_argument);
  enc->initialize(4);
  EXPECT_THROW(enc->update(Eigen::VectorXf::Zero(5), true), std::invalid_argument);
  Eigen::VectorXf bad = Eigen::VectorXf::Zero(4);
  bad(2) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(enc->update(bad, true), std::invalid_argument);
  EXPECT_TRUE(enc->update(Eigen::VectorXf::Ones(4), true).allFinite());  // the state is untouched
}

// The shipped group file configs/encoder/incsfa.yaml names the plugin and only keys it accepts.
TEST(IncSfa, GroupFileIsValid) {
  ConfigNode cfg =
      ConfigNode::load_file(std::string(SKILLAB_TEST_CONFIG_DIR) + "/encoder/incsfa.yaml");
  ASSERT_NE(cfg.find("plugin"), nullptr);
  EXPECT_EQ(cfg.find("plugin")->as_string(), "incsfa");
  cfg.erase("plugin");
  PluginArgs args;
  args.config = &cfg;
  args.section = "encoder";
  auto enc = loader().create<Encoder>("incsfa", args);
  enc->initialize(16);
  EXPECT_EQ(enc->output_dim(), 1);
}

// With J = 2 the lower-bound trick gives the two slowest sources of a linear mixture in order, as
// batch SFA computed here does (|r| ≥ 0.95 with each source and with the reference's features).
TEST(IncSfa, TwoFeaturesFollowTheSlownessOrder) {
  const int dim = 8, n = 30000;
  Rng rng(8);
  // A well-conditioned mixing (a random rotation times scales 1..2.4): CCIPCA's minor components
  // are slow to converge when the mixing is nearly singular, which is what variance_share < 1 is
  // for.
  Eigen::MatrixXd g(dim, dim);
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) g(i, j) = rng.normal();
  const Eigen::MatrixXd rot = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
  Eigen::VectorXd scale(dim);
  for (int i = 0; i < dim; ++i) scale(i) = 1.0 + 0.2 * i;
  const Eigen::MatrixXd mix = rot * scale.asDiagonal();
  auto sources = [&](int t) {
    Eigen::VectorXd s(dim);
    s(0) = std::sin(0.05 * t);
    s(1) = std::sin(0.2 * t + 1.0);
    s(2) = std::sin(0.6 * t + 2.0);
    for (int i = 3; i < dim; ++i) s(i) = rng.normal();
    return s;
  };
  auto enc = make("output_dim: 2\nvariance_share: 1.0\n");
  enc->initialize(dim);
  for (int t = 0; t < n; ++t) enc->update((mix * sources(t)).cast<float>(), t > 0);
  const int m = 2000;
  Eigen::MatrixXd X(m, dim), S(m, dim), Y(m, 2);
  for (int t = 0; t < m; ++t) {
    S.row(t) = sources(n + t).transpose();
    X.row(t) = (mix * S.row(t).transpose()).transpose();
    Y.row(t) = enc->encode(X.row(t).transpose().cast<float>()).transpose();
  }
  // Reference: batch SFA's two slowest features on the held-out data.
  const Eigen::MatrixXd Xc = X.rowwise() - X.colwise().mean();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(
      (Xc.bottomRows(m - 1) - Xc.topRows(m - 1)).transpose() *
          (Xc.bottomRows(m - 1) - Xc.topRows(m - 1)) / double(m - 1),
      Xc.transpose() * Xc / double(m));
  for (int c = 0; c < 2; ++c) {
    const Eigen::VectorXd yr = Xc * es.eigenvectors().col(c);
    const double r_src = std::abs(corr(Y.col(c), S.col(c)));
    const double r_ref = std::abs(corr(Y.col(c), yr));
    std::printf("[ incsfa ] J = 2, feature %d: |r| with source %.4f, with batch SFA %.4f\n", c + 1,
                r_src, r_ref);
    EXPECT_GE(r_src, 0.95);
    EXPECT_GE(r_ref, 0.95);
  }
}

}  // namespace
}  // namespace skillab
