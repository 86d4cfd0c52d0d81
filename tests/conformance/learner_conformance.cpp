// The learner contract, run on one learner plugin: its group file, unknown keys, a hand-solved MDP,
// determinism by seed and the rejection of malformed models.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "conformance.hpp"
#include "skillab/learner.hpp"

namespace skillab::conformance {
namespace {

std::shared_ptr<Learner> make_learner(const Subject& s, std::uint64_t seed) {
  return make<Learner>(s.name, section_for(s), seed, "learner");
}

/// Three states in a row, two actions, γ = 0.9, deterministic. Action 0 ("stay/collect"), action 1
/// ("advance"): 0 -a1-> 1 -a1-> 2; a0 in states 0 and 1 goes back to 0. In state 2, a0 stays and
/// earns 1 per step, a1 earns 2 once and goes back to 0. The greedy-by-reward choice in state 2
/// (a1) is wrong: staying is worth 1 / (1 − 0.9) = 10, leaving 2 + 0.9 · 8.1 = 9.29.
/// So π* = (1, 1, 0), V* = (8.1, 9, 10) and
///   Q*(0, ·) = (0.9 · 8.1, 0.9 · 9) = (7.29, 8.1)
///   Q*(1, ·) = (0.9 · 8.1, 0.9 · 10) = (7.29, 9)
///   Q*(2, ·) = (1 + 0.9 · 10, 2 + 0.9 · 8.1) = (10, 9.29)
FiniteMdp three_state_mdp() {
  FiniteMdp m = FiniteMdp::zeros(3, 2, 0.9);
  m.p(0, 0, 0) = 1.0;
  m.p(0, 1, 1) = 1.0;
  m.p(1, 0, 0) = 1.0;
  m.p(1, 1, 2) = 1.0;
  m.p(2, 0, 2) = 1.0;
  m.r(2, 0) = 1.0;
  m.p(2, 1, 0) = 1.0;
  m.r(2, 1) = 2.0;
  return m;
}

/// Two states, two actions, a noisy move: from 0, a1 reaches 1 with probability 0.8
/// (else stays), reward 0; in 1, a0 stays and earns 1, a1 goes back to 0 earning 0.5. γ = 0.5.
/// V(1) under a0 = 1 / (1 − 0.5) = 2; Q(1, 1) = 0.5 + 0.5 V(0).
/// With π(0) = 1: V(0) = 0.5 (0.8 · 2 + 0.2 V(0)) → V(0) = 0.8 / 0.9 = 0.888…; Q(0, 0) = 0.5 V(0).
/// So π* = (1, 0), Q*(0, ·) = (4/9, 8/9), Q*(1, ·) = (2, 0.5 + 4/9).
FiniteMdp noisy_two_state_mdp() {
  FiniteMdp m = FiniteMdp::zeros(2, 2, 0.5);
  m.p(0, 0, 0) = 1.0;
  m.p(0, 1, 1) = 0.8;
  m.p(0, 1, 0) = 0.2;
  m.p(1, 0, 1) = 1.0;
  m.r(1, 0) = 1.0;
  m.p(1, 1, 0) = 1.0;
  m.r(1, 1) = 0.5;
  return m;
}

class LearnerConformance : public ::testing::TestWithParam<Subject> {};

// The shipped group file names this plugin and creates it, and each of its keys is accepted alone.
TEST_P(LearnerConformance, GroupFileCreatesThePlugin) {
  expect_group_file_valid<Learner>(GetParam(), "learner");
}

// An unknown or misspelt key is a ConfigError whose message names the key.
TEST_P(LearnerConformance, UnknownKeyIsAConfigErrorNamingIt) {
  expect_unknown_keys_rejected<Learner>(GetParam(), "learner");
}

// The three-state MDP is solved to its hand-computed optimal policy (1, 1, 0) and Q*.
TEST_P(LearnerConformance, SolvesTheThreeStateMdp) {
  const Solution sol = make_learner(GetParam(), 1)->solve(three_state_mdp());
  EXPECT_EQ(sol.policy, (std::vector<int>{1, 1, 0}));
  EXPECT_TRUE(sol.converged);
  ASSERT_EQ(sol.q.rows(), 3);
  ASSERT_EQ(sol.q.cols(), 2);
  const double want[3][2] = {{7.29, 8.1}, {7.29, 9.0}, {10.0, 9.29}};
  for (int s = 0; s < 3; ++s)
    for (int a = 0; a < 2; ++a) EXPECT_NEAR(sol.q(s, a), want[s][a], 1e-6) << s << "," << a;
}

// The two-state MDP with a noisy move is solved to its hand-computed policy (1, 0) and Q*.
TEST_P(LearnerConformance, SolvesTheNoisyTwoStateMdp) {
  const Solution sol = make_learner(GetParam(), 1)->solve(noisy_two_state_mdp());
  EXPECT_EQ(sol.policy, (std::vector<int>{1, 0}));
  ASSERT_EQ(sol.q.rows(), 2);
  ASSERT_EQ(sol.q.cols(), 2);
  const double want[2][2] = {{4.0 / 9.0, 8.0 / 9.0}, {2.0, 0.5 + 4.0 / 9.0}};
  for (int s = 0; s < 2; ++s)
    for (int a = 0; a < 2; ++a) EXPECT_NEAR(sol.q(s, a), want[s][a], 1e-6) << s << "," << a;
}

// Two instances with the same seed give bitwise identical solutions of the same model.
TEST_P(LearnerConformance, SameSeedSameSolution) {
  for (const FiniteMdp& m : {three_state_mdp(), noisy_two_state_mdp()}) {
    const Solution a = make_learner(GetParam(), 7)->solve(m);
    const Solution b = make_learner(GetParam(), 7)->solve(m);
    EXPECT_EQ(a.policy, b.policy);
    EXPECT_EQ(a.q, b.q);
    EXPECT_EQ(a.iterations, b.iterations);
  }
}

// A model with a row of P summing to neither 0 nor 1, γ outside [0, 1), or wrong sizes is
// std::invalid_argument.
TEST_P(LearnerConformance, MalformedModelIsInvalidArgument) {
  auto learner = make_learner(GetParam(), 1);
  FiniteMdp half = three_state_mdp();
  half.p(1, 1, 2) = 0.5;
  EXPECT_THROW(learner->solve(half), std::invalid_argument);
  FiniteMdp gamma_one = three_state_mdp();
  gamma_one.gamma = 1.0;
  EXPECT_THROW(learner->solve(gamma_one), std::invalid_argument);
  FiniteMdp short_rewards = three_state_mdp();
  short_rewards.rewards.pop_back();
  EXPECT_THROW(learner->solve(short_rewards), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(SKILLAB_CONFORMANCE_ID, LearnerConformance, ::testing::Values(subject()));

}  // namespace
}  // namespace skillab::conformance
