// Tests of the `quadratic` encoder stage (loaded from its shared object): hand-computed expansions,
// its limits and errors, and the point of the stage: a slow cause that is the product of two fast
// inputs is found by IncSFA after the expansion and not without it.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "plugin_fixture.hpp"
#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace skillab {
namespace {

std::shared_ptr<Encoder> make(const std::string& yaml) {
  return test::make_plugin<Encoder>("quadratic", yaml, "encoder");
}

Eigen::VectorXf vec(std::initializer_list<float> v) { return test::floats(v); }

void expect_eq(const Eigen::VectorXd& got, std::initializer_list<double> want) {
  ASSERT_EQ(got.size(), static_cast<Eigen::Index>(want.size()));
  Eigen::Index i = 0;
  for (double w : want) {
    EXPECT_DOUBLE_EQ(got(i), w) << "output " << i;
    ++i;
  }
}

TEST(Quadratic, ExpandsToTheInputsAndTheirPairwiseProducts) {
  // Shows: [2, 3, -1] -> [2, 3, -1, 4, 6, -2, 9, -3, 1] (inputs, then x_i x_j for i <= j, row by
  // row); update() gives the same as encode().
  auto e = make("");
  e->initialize(3);
  EXPECT_EQ(e->output_dim(), 9);
  const Eigen::VectorXf x = vec({2.0f, 3.0f, -1.0f});
  expect_eq(e->encode(x), {2, 3, -1, 4, 6, -2, 9, -3, 1});
  EXPECT_EQ(e->update(x, true), e->encode(x));
  EXPECT_EQ(e->progress(), 0.0);
}

TEST(Quadratic, WithoutLinearOnlyTheProducts) {
  // Shows: linear: false drops the inputs: K(K+1)/2 = 3 outputs for K = 2.
  auto e = make("linear: false\n");
  e->initialize(2);
  EXPECT_EQ(e->output_dim(), 3);
  expect_eq(e->encode(vec({0.5f, -2.0f})), {0.25, -1.0, 4.0});
}

TEST(Quadratic, TooManyInputsAreRefusedWithTheFix) {
  // Shows: 65 inputs with the default max_input_dim 64 are refused; the message names the key and
  // says to whiten first. 65 are accepted with max_input_dim: 65 (2,210 outputs).
  auto e = make("");
  test::expect_throw_naming<std::invalid_argument>([&] { e->initialize(65); }, "max_input_dim");
  auto f = make("max_input_dim: 65\n");
  f->initialize(65);
  EXPECT_EQ(f->output_dim(), 65 + 65 * 66 / 2);
}

TEST(Quadratic, WrongInputSizeAndUseBeforeInitializeThrow) {
  auto e = make("");
  EXPECT_THROW(e->encode(vec({1.0f})), std::logic_error);
  e->initialize(2);
  EXPECT_THROW(e->encode(vec({1.0f, 2.0f, 3.0f})), std::invalid_argument);
}

TEST(Quadratic, BadConfigNamesFileLineAndColumn) {
  auto expect_error = [](const std::string& yaml, const std::string& where) {
    test::expect_config_error(make, yaml, where);
  };
  expect_error("max_input_dim: 0\n", "test.yaml:1:16");
  expect_error("max_input_dim: 2000\n", "test.yaml:1:16");
  expect_error("linear: maybe\n", "test.yaml:1:9");
  expect_error("linear: true\nlinaer: true\n", "test.yaml:2");
}

TEST(Quadratic, SaveLoadChecksTheParameters) {
  // Shows: a state loads into the same configuration (same input size, same outputs) and is
  // refused, naming the parameter, by one with linear: false or a smaller max_input_dim.
  auto a = make("");
  a->initialize(5);
  std::stringstream s;
  a->save(s);
  auto b = make("");
  b->load(s);
  EXPECT_EQ(b->input_dim(), 5);
  const Eigen::VectorXf x = vec({0.1f, 0.2f, 0.3f, 0.4f, 0.5f});
  EXPECT_EQ(a->encode(x), b->encode(x));
  for (const char* other : {"linear: false\n", "max_input_dim: 4\n"}) {
    std::stringstream s2;
    a->save(s2);
    auto c = make(other);
    const std::string key = std::string(other).substr(0, std::string(other).find(':'));
    test::expect_throw_naming<std::runtime_error>([&] { c->load(s2); }, key);
  }
}

// |correlation| of the slow feature with the hidden cause after `n` samples, with or without the
// expansion in front of IncSFA.
double slow_feature_correlation(bool expand, int n) {
  // x0 = r, x1 = r c (+ noise): r is a fresh random sign each step, c a sign that flips with
  // probability 0.01. Each input flips every other step; only their product x0 x1 ~ c is slow.
  Rng rng(17);
  std::shared_ptr<Encoder> quad = make("");
  auto sfa = test::make_plugin<Encoder>(
      "incsfa", "max_whitening_dim: 5\nvariance_share: 1.0\noutput_dim: 1\n", "encoder");
  quad->initialize(2);
  sfa->initialize(expand ? quad->output_dim() : 2);
  double c = 1.0, sy = 0, sc = 0, syy = 0, scc = 0, syc = 0;
  int m = 0;
  for (int t = 0; t < n; ++t) {
    if (rng.bernoulli(0.01)) c = -c;
    const double r = rng.bernoulli(0.5) ? 1.0 : -1.0;
    Eigen::VectorXf x(2);
    x(0) = static_cast<float>(r + 0.1 * rng.normal());
    x(1) = static_cast<float>(r * c + 0.1 * rng.normal());
    Eigen::VectorXd in = expand ? quad->update(x, t > 0) : x.cast<double>();
    const double y = sfa->update(in.cast<float>(), t > 0)(0);
    if (t >= n / 2) {  // the second half, after IncSFA has settled
      sy += y, sc += c, syy += y * y, scc += c * c, syc += y * c;
      ++m;
    }
  }
  const double cov = syc / m - sy / m * sc / m;
  return std::abs(cov) / std::sqrt((syy / m - sy / m * sy / m) * (scc / m - sc / m * sc / m));
}

TEST(Quadratic, IncSfaFindsAProductCauseOnlyAfterTheExpansion) {
  // Shows the point of the stage: the hidden slow sign c is the product of two fast inputs. Linear
  // IncSFA on the inputs cannot express it; after the expansion its slow feature follows c.
  const double with = slow_feature_correlation(true, 20000);
  const double without = slow_feature_correlation(false, 20000);
  EXPECT_GT(with, 0.9);
  EXPECT_LT(without, 0.3);
}

}  // namespace
}  // namespace skillab
