// Tests of the `value_iteration` learner through its shared object (its agreement with LSPI and
// with an independent reference on random MDPs is in plugins/lspi/test/lspi_test.cpp).
#include <gtest/gtest.h>

#include "skillab/config.hpp"
#include "skillab/learner.hpp"
#include "skillab/loader.hpp"

namespace {
std::shared_ptr<skillab::Learner> make(const std::string& yaml = "{}") {
  static skillab::PluginLoader loader;
  const skillab::ConfigNode section = skillab::ConfigNode::parse(yaml, "<test>");
  skillab::PluginArgs args;
  args.config = &section;
  args.section = "learner";
  return loader.create<skillab::Learner>("value_iteration", args);
}

// A chain 0 → 1 → ... → n−1 (absorbing) with reward 1 on the last step: V(s) = γ^(n−2−s).
skillab::FiniteMdp chain(int n, double gamma) {
  auto m = skillab::FiniteMdp::zeros(n, 1, gamma);
  for (int s = 0; s < n - 1; ++s) m.p(s, 0, s + 1) = 1.0;
  m.p(n - 1, 0, n - 1) = 1.0;
  m.r(n - 2, 0) = 1.0;
  return m;
}
}  // namespace

// On a deterministic chain the values are the hand-computed powers of γ, to 1e-12.
TEST(ValueIteration, ChainValues) {
  const double g = 0.95;
  const auto sol = make()->solve(chain(10, g));
  EXPECT_TRUE(sol.converged);
  for (int s = 0; s < 9; ++s) EXPECT_NEAR(sol.q(s, 0), std::pow(g, 8 - s), 1e-12) << s;
  EXPECT_NEAR(sol.q(9, 0), 0.0, 1e-12);
}

// With γ = 0.999 value iteration still reaches the exact geometric value 1 / (1 − γ) of a rewarding
// self-loop within 1e-8 relative.
TEST(ValueIteration, HighDiscount) {
  auto m = skillab::FiniteMdp::zeros(1, 1, 0.999);
  m.p(0, 0, 0) = 1.0;
  m.r(0, 0) = 1.0;
  const auto sol = make()->solve(m);
  EXPECT_TRUE(sol.converged);
  EXPECT_NEAR(sol.q(0, 0), 1000.0, 1000.0 * 1e-8);
}

// A cap on the iterations that is too small is reported as not converged.
TEST(ValueIteration, ReportsNonConvergence) {
  const auto sol = make("{max_iterations: 3}")->solve(chain(10, 0.9));
  EXPECT_EQ(sol.iterations, 3);
  EXPECT_FALSE(sol.converged);
}
