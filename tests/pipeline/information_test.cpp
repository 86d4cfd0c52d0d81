// Tests of what an abstraction is said to encode and whether it adds information to the robot's
// own state: the compound label matcher and self_information, against hand-computed cases and the
// closed form of a two-state Markov chain.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "skillab/pipeline/evaluation.hpp"
#include "skillab/pipeline/misfa.hpp"

using namespace skillab;
using namespace skillab::pipeline;

namespace {

double h2(double p) { return -(p * std::log2(p) + (1 - p) * std::log2(1 - p)); }

// A random walk of the robot over `states` self-states (uniform moves), its hand command the
// state's low bit.
std::vector<int> walk(int n, int states, std::mt19937& rng) {
  std::vector<int> s(static_cast<std::size_t>(n));
  std::uniform_int_distribution<int> pick(0, states - 1);
  for (auto& v : s) v = pick(rng);
  return s;
}

}  // namespace

// Four steps worked by hand: pairs (0,0), (0,1), (1,1) in one state; H(q_t) = h2(2/3),
// H(q_t | q_t-1) = 2/3 h2(1/2) + 1/3 * 0, less the first-order bias 1 / (2 * 3 ln 2) of the one
// state in which both vary, all over h2(2/3).
TEST(SelfInformation, HandComputedCase) {
  const double bias3 = 1.0 / (2.0 * 3.0 * std::log(2.0));
  const double got = self_information({0, 0, 1, 1}, {0, 0, 0, 0}, {0, 1, 1, 1}, 1);
  EXPECT_NEAR(got, (h2(2.0 / 3) - 2.0 / 3 - bias3) / h2(2.0 / 3), 1e-12);
  // A pair that does not follow its step is not counted: only (0,0) and (1,1) remain, and q_t is
  // then fully told by q_t-1: 1 bit, less the bias 1 / (2 * 2 ln 2).
  EXPECT_NEAR(self_information({0, 0, 1, 1}, {0, 0, 0, 0}, {0, 1, 0, 1}, 1),
              1.0 - 1.0 / (4.0 * std::log(2.0)), 1e-12);
  // Too few pairs, or a constant feature: no verdict.
  EXPECT_TRUE(std::isnan(self_information({0, 1}, {0, 0}, {0, 1}, 100)));
  EXPECT_TRUE(std::isnan(self_information({1, 1, 1}, {0, 1, 0}, {0, 1, 1}, 1)));
}

// A copy of the robot's own hand command, exact or with 10 % random flips, adds nothing to the
// robot's state (about 0), while a world feature that persists (a two-state Markov chain with
// switch probability p, independent of the robot) scores its mutual information with its own
// past, 1 - h2(p) of its 1 bit.
TEST(SelfInformation, RefusesSelfStateCopiesAndKeepsWorldFeatures) {
  std::mt19937 rng(7);
  const int n = 5000, states = 100;
  const std::vector<int> s = walk(n, states, rng);
  std::vector<char> follows(static_cast<std::size_t>(n), 1);
  follows[0] = 0;
  std::vector<int> hand(s.size()), noisy(s.size()), world(s.size());
  std::bernoulli_distribution flip(0.1), change(0.02);
  int w = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    hand[i] = s[i] & 1;
    noisy[i] = hand[i] ^ static_cast<int>(flip(rng));
    if (change(rng)) w = 1 - w;
    world[i] = w;
  }
  EXPECT_NEAR(self_information(hand, s, follows), 0.0, 1e-12);
  EXPECT_LT(self_information(noisy, s, follows), 0.05);
  const double got = self_information(world, s, follows);
  EXPECT_NEAR(got, 1.0 - h2(0.02), 0.03);  // 100 states of about 50 pairs each
  EXPECT_GT(got, 0.1);
}

// A feature that is "grasped or toppled" is named by the OR of the two labels, in the words a
// person uses ("cup away from home"), because it agrees clearly better than either label alone;
// a compound that agrees only a little better does not replace the single label.
TEST(Evaluation, CompoundLabelNamedOnlyWhenClearlyBetter) {
  std::vector<EvalStep> steps;
  for (int i = 0; i < 100; ++i) {
    EvalStep s;
    s.labels[0] = i >= 70;            // cup_toppled on 30 steps
    s.labels[1] = i >= 40 && i < 70;  // cup_grasped on 30 others
    s.labels[2] = i % 3 == 0;         // hand_closed, unrelated
    s.feature_state = i >= 40 ? 1 : 0;
    s.cell = i % 10;
    steps.push_back(s);
  }
  const LabelMatch m = match_label(steps, 10, 0.005);
  EXPECT_EQ(m.name(), "cup_toppled|cup_grasped");
  EXPECT_EQ(m.expr.words(), "cup away from home");
  EXPECT_DOUBLE_EQ(m.score.agreement, 1.0);
  EXPECT_EQ(m.label, 0);  // the best single label is kept beside it
  EXPECT_DOUBLE_EQ(m.all[0].agreement, 0.7);
  // Four grasped steps only: toppled alone agrees 0.96, the OR 1.00 (less than 0.05 better).
  for (int i = 0; i < 100; ++i) steps[static_cast<std::size_t>(i)].labels[1] = i >= 66 && i < 70;
  for (int i = 0; i < 100; ++i) steps[static_cast<std::size_t>(i)].feature_state = i >= 66 ? 1 : 0;
  const LabelMatch single = match_label(steps, 10, 0.005);
  EXPECT_EQ(single.name(), "cup_toppled");
  EXPECT_EQ(single.expr.words(), "cup toppled");
  EXPECT_NEAR(single.score.agreement, 0.96, 1e-12);
}

// The order reward: a slow step (one change in 20 outputs) scores as worked by hand, a constant
// output scores 0, and outputs drawn independently score about -1/(n-1) on average whatever their
// distribution (here a skewed two-valued one), against near 1 for the slow step.
TEST(WindowOrder, SlowStepsScoreNearOneAndRandomOrderAboutZero) {
  auto y = [](double v) { return Eigen::VectorXd::Constant(1, v); };
  std::vector<Eigen::VectorXd> step;
  for (int i = 0; i < 20; ++i) step.push_back(y(i < 10 ? 0.0 : 1.0));
  // v = 0.25, Δ = 1 / 19: 1 - (1/19) / 0.5.
  EXPECT_NEAR(window_order(step), 1.0 - 2.0 / 19.0, 1e-12);
  EXPECT_EQ(window_order(std::vector<Eigen::VectorXd>(20, y(3.0))), 0.0);
  std::mt19937 rng(3);
  std::bernoulli_distribution rare(0.2);
  double sum = 0.0;
  const int windows = 20000;
  for (int w = 0; w < windows; ++w) {
    std::vector<Eigen::VectorXd> draws;
    for (int i = 0; i < 20; ++i) draws.push_back(y(rare(rng) ? 5.0 : 0.0));
    sum += window_order(draws);
  }
  EXPECT_NEAR(sum / windows, -1.0 / 19.0, 0.02);
}
