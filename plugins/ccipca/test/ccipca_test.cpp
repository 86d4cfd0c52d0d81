// Tests of the `ccipca` encoder stage (loaded from its shared object): it whitens a stream with
// known principal axes, and its limits, errors and saved state.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/QR>

#include "plugin_fixture.hpp"
#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace skillab {
namespace {

std::shared_ptr<Encoder> make(const std::string& yaml) {
  return test::make_plugin<Encoder>("ccipca", yaml, "encoder");
}

// Six inputs x = 0.5 + R s, R a fixed rotation, s independent normals with standard deviations
// 3, 2, 1, 0.3, 0.1, 0.05: the principal axes are R's columns, in that order.
struct Source {
  Rng rng{23};
  Eigen::MatrixXd rot;
  const double sd[6] = {3, 2, 1, 0.3, 0.1, 0.05};
  Source() {
    Rng r(5);
    Eigen::MatrixXd a(6, 6);
    for (int i = 0; i < 36; ++i) a(i) = r.normal();
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
    rot = qr.householderQ();
  }
  Eigen::VectorXf next(Eigen::VectorXd* s_out = nullptr) {
    Eigen::VectorXd s(6);
    for (int i = 0; i < 6; ++i) s(i) = sd[i] * rng.normal();
    if (s_out) *s_out = s;
    return (Eigen::VectorXd::Constant(6, 0.5) + rot * s).cast<float>();
  }
};

TEST(Ccipca, WhitensAlongThePrincipalAxesInOrder) {
  // Shows: after 20,000 samples the three outputs follow the three largest sources in order
  // (|r| > 0.98 each) with unit variance (within 10 %), and are uncorrelated (|r| < 0.1).
  auto e = make("output_dim: 3\n");
  e->initialize(6);
  Source src;
  for (int t = 0; t < 20000; ++t) e->update(src.next(), t > 0);
  const int n = 5000;
  Eigen::MatrixXd z(n, 3), s(n, 6);
  for (int t = 0; t < n; ++t) {
    Eigen::VectorXd st;
    const Eigen::VectorXf x = src.next(&st);
    z.row(t) = e->encode(x).transpose();
    s.row(t) = st.transpose();
  }
  auto corr = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    const Eigen::VectorXd ca = a.array() - a.mean(), cb = b.array() - b.mean();
    return ca.dot(cb) / std::sqrt(ca.squaredNorm() * cb.squaredNorm());
  };
  for (int j = 0; j < 3; ++j) {
    EXPECT_GT(std::abs(corr(z.col(j), s.col(j))), 0.98) << "output " << j;
    const Eigen::VectorXd c = z.col(j).array() - z.col(j).mean();
    EXPECT_NEAR(c.squaredNorm() / n, 1.0, 0.1) << "output " << j;
    for (int k = j + 1; k < 3; ++k) EXPECT_LT(std::abs(corr(z.col(j), z.col(k))), 0.1);
  }
}

TEST(Ccipca, FirstSampleAndConstantInputGiveZeros) {
  // Shows: nothing is known after one sample (all outputs 0), and a constant stream never starts a
  // direction (zeros, no NaN).
  auto e = make("output_dim: 2\n");
  e->initialize(4);
  Eigen::VectorXf x = Eigen::VectorXf::Constant(4, 0.3f);
  for (int t = 0; t < 50; ++t) {
    const Eigen::VectorXd z = e->update(x, t > 0);
    ASSERT_EQ(z.size(), 2);
    EXPECT_EQ(z(0), 0.0);
    EXPECT_EQ(z(1), 0.0);
  }
}

TEST(Ccipca, TooFewInputsAndBadInputThrow) {
  auto e = make("output_dim: 5\n");
  test::expect_throw_naming<std::invalid_argument>([&] { e->initialize(4); }, "output_dim");
  auto f = make("output_dim: 2\n");
  EXPECT_THROW(f->encode(Eigen::VectorXf::Zero(3)), std::logic_error);
  f->initialize(3);
  EXPECT_THROW(f->update(Eigen::VectorXf::Zero(4), true), std::invalid_argument);
  Eigen::VectorXf bad = Eigen::VectorXf::Zero(3);
  bad(1) = std::nanf("");
  EXPECT_THROW(f->update(bad, true), std::invalid_argument);
}

TEST(Ccipca, BadConfigNamesFileLineAndColumn) {
  auto expect_error = [](const std::string& yaml, const std::string& where) {
    test::expect_config_error(make, yaml, where);
  };
  expect_error("output_dim: 0\n", "test.yaml:1:13");
  expect_error("amnesic: 1\n", "test.yaml:1:10");
  expect_error("eigen_floor: -1\n", "test.yaml:1:14");
  expect_error("output_dim: 3\noutput_dims: 3\n", "test.yaml:2");
}

TEST(Ccipca, SaveLoadChecksTheParameters) {
  // Shows: a trained state loads into the same configuration (identical outputs) and is refused,
  // naming the parameter, by one with another output_dim or amnesic.
  auto a = make("output_dim: 2\n");
  a->initialize(6);
  Source src;
  for (int t = 0; t < 500; ++t) a->update(src.next(), t > 0);
  std::stringstream s;
  a->save(s);
  auto b = make("output_dim: 2\n");
  b->load(s);
  const Eigen::VectorXf x = src.next();
  EXPECT_EQ(a->encode(x), b->encode(x));
  for (const char* other : {"output_dim: 3\n", "output_dim: 2\namnesic: 0\n"}) {
    std::stringstream s2;
    a->save(s2);
    auto c = make(other);
    const std::string want =
        std::string(other).find("amnesic") != std::string::npos ? "amnesic" : "output_dim";
    test::expect_throw_naming<std::runtime_error>([&] { c->load(s2); }, want);
  }
}

}  // namespace
}  // namespace skillab
