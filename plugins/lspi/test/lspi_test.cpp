// Tests of the `lspi` learner (and `value_iteration` beside it) through their shared objects,
// against an independent value iteration written here, hand-derived solutions and the paper's
// internal MDP.
#include <gtest/gtest.h>

#include <cmath>

#include "skillab/config.hpp"
#include "skillab/learner.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace {

std::shared_ptr<skillab::Learner> make(const std::string& name, const std::string& yaml = "{}") {
  static skillab::PluginLoader loader;
  const skillab::ConfigNode section = skillab::ConfigNode::parse(yaml, "<test>");
  skillab::PluginArgs args;
  args.config = &section;
  args.section = "learner";
  return loader.create<skillab::Learner>(name, args);
}

// A random MDP: each (s, a) reaches 1 to 5 random successors with random probabilities; rewards are
// uniform in [-1, 1].
skillab::FiniteMdp random_mdp(std::uint64_t seed, int S, int A, double gamma) {
  skillab::Rng rng(seed);
  auto m = skillab::FiniteMdp::zeros(S, A, gamma);
  for (int s = 0; s < S; ++s)
    for (int a = 0; a < A; ++a) {
      const int k = rng.integer(1, 5);
      double sum = 0.0;
      std::vector<std::pair<int, double>> succ;
      for (int i = 0; i < k; ++i) {
        const double w = rng.uniform(0.05, 1.0);
        succ.emplace_back(rng.integer(0, S - 1), w);
        sum += w;
      }
      for (const auto& [s2, w] : succ) m.p(s, a, s2) += w / sum;
      m.r(s, a) = rng.uniform(-1.0, 1.0);
    }
  return m;
}

struct Reference {
  std::vector<std::vector<double>> q;  // q[s][a]
  std::vector<int> policy;             // argmax, lowest index on exact ties
  std::vector<double> gap;             // best minus second best per state
};

// Plain value iteration to machine precision, written independently of the plugins: Q ← R + γ P max
// Q.
Reference reference_vi(const skillab::FiniteMdp& m) {
  const int S = m.states, A = m.actions;
  Reference ref;
  ref.q.assign(static_cast<std::size_t>(S), std::vector<double>(static_cast<std::size_t>(A), 0.0));
  std::vector<double> v(static_cast<std::size_t>(S), 0.0);
  for (int it = 0; it < 100000; ++it) {
    for (int s = 0; s < S; ++s) {
      double best = -1e300;
      for (int a = 0; a < A; ++a) best = std::max(best, ref.q[s][a]);
      v[s] = best;
    }
    double change = 0.0, scale = 1.0;
    for (int s = 0; s < S; ++s)
      for (int a = 0; a < A; ++a) {
        double x = m.r(s, a);
        for (int s2 = 0; s2 < S; ++s2) x += m.gamma * m.p(s, a, s2) * v[s2];
        change = std::max(change, std::abs(x - ref.q[s][a]));
        scale = std::max(scale, std::abs(x));
        ref.q[s][a] = x;
      }
    if (change <= 1e-14 * scale) break;
  }
  for (int s = 0; s < S; ++s) {
    int best = 0;
    for (int a = 1; a < A; ++a)
      if (ref.q[s][a] > ref.q[s][best]) best = a;
    double second = -1e300;
    for (int a = 0; a < A; ++a)
      if (a != best) second = std::max(second, ref.q[s][a]);
    ref.policy.push_back(best);
    ref.gap.push_back(ref.q[s][best] - second);
  }
  return ref;
}

void expect_matches(const skillab::Solution& sol, const Reference& ref, const std::string& what) {
  const int S = static_cast<int>(ref.q.size());
  const int A = static_cast<int>(ref.q[0].size());
  ASSERT_EQ(sol.q.rows(), S) << what;
  ASSERT_EQ(sol.q.cols(), A) << what;
  ASSERT_EQ(sol.policy.size(), static_cast<std::size_t>(S)) << what;
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a)
      ASSERT_NEAR(sol.q(s, a), ref.q[s][a], 1e-6 * std::max(1.0, std::abs(ref.q[s][a])))
          << what << ", state " << s << ", action " << a;
    ASSERT_EQ(sol.policy[static_cast<std::size_t>(s)], ref.policy[static_cast<std::size_t>(s)])
        << what << ", state " << s << " (gap to the second best " << ref.gap[s] << ")";
  }
}

// The 3 x 3 grid with actions N, E, S, W (a wall keeps the agent in place) and one rewarding
// transition: E from the centre (cell 4) to cell 5, reward 1.
skillab::FiniteMdp grid_mdp(double gamma) {
  auto m = skillab::FiniteMdp::zeros(9, 4, gamma);
  const int dr[4] = {-1, 0, 1, 0}, dc[4] = {0, 1, 0, -1};
  for (int s = 0; s < 9; ++s)
    for (int a = 0; a < 4; ++a) {
      int r = s / 3 + dr[a], c = s % 3 + dc[a];
      if (r < 0 || r > 2 || c < 0 || c > 2) r = s / 3, c = s % 3;
      m.p(s, a, r * 3 + c) = 1.0;
    }
  m.r(4, 1) = 1.0;
  return m;
}

// The paper's internal MDP, eq. (5): N states (input streams), action 0 = stay, 1 = switch
// (uniformly to one of the other states).
skillab::FiniteMdp internal_mdp(int n, double gamma) {
  auto m = skillab::FiniteMdp::zeros(n, 2, gamma);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      m.p(i, 0, j) = i == j ? 1.0 : 0.0;
      m.p(i, 1, j) = i == j ? 0.0 : 1.0 / (n - 1);
    }
  return m;
}

}  // namespace

// On 50 seeded random MDPs of 100 states x 6 actions (the size of the 50 x 2 augmented pose grid),
// LSPI's and value_iteration's policies equal the reference value iteration's and their Q values
// agree within 1e-6 relative.
TEST(Lspi, RandomMdpsMatchReferenceValueIteration) {
  auto lspi = make("lspi");
  auto vi = make("value_iteration");
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const auto m = random_mdp(seed, 100, 6, 0.9);
    const Reference ref = reference_vi(m);
    const auto a = lspi->solve(m);
    EXPECT_TRUE(a.converged) << "seed " << seed;
    EXPECT_LE(a.iterations, 20) << "seed " << seed;
    expect_matches(a, ref, "lspi, seed " + std::to_string(seed));
    const auto b = vi->solve(m);
    EXPECT_TRUE(b.converged) << "seed " << seed;
    expect_matches(b, ref, "value_iteration, seed " + std::to_string(seed));
  }
}

// LSTD-Q with a caller-given basis: an invertible mix of the indicator features spans the same
// space and gives the exact Q; a rank-deficient basis (a duplicated column, so A is singular) is
// solved with the ridge and still gives Q within 1e-6.
TEST(Lspi, GivenBasisFullRankAndRankDeficient) {
  auto lspi = make("lspi");
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    auto m = random_mdp(100 + seed, 20, 3, 0.9);
    const Reference ref = reference_vi(m);
    skillab::Rng rng(seed);
    Eigen::MatrixXd mix(60, 60);
    for (Eigen::Index i = 0; i < mix.size(); ++i) mix.data()[i] = rng.uniform(-0.3, 0.3);
    mix += Eigen::MatrixXd::Identity(60, 60) * 2.0;
    m.features = mix;
    expect_matches(lspi->solve(m), ref, "mixed basis, seed " + std::to_string(seed));
    Eigen::MatrixXd dup(60, 61);
    dup << mix, mix.col(7);
    m.features = dup;
    expect_matches(lspi->solve(m), ref, "rank-deficient basis, seed " + std::to_string(seed));
  }
}

// On a 3 x 3 grid with one rewarding transition (E out of the centre) the policy is the
// hand-derived one: walk to the centre (ties between equally short paths go to the lowest action
// index), take E, come back W; Q of the rewarding pair is 1 / (1 − γ²) and of a cell two steps away
// γ² / (1 − γ²).
TEST(Lspi, GridWithOneRewardingTransition) {
  const double g = 0.9;
  const std::vector<int> expected = {1, 2, 2, 1, 1, 3, 0, 0, 0};  // N=0 E=1 S=2 W=3
  for (const std::string name : {"lspi", "value_iteration"}) {
    const auto sol = make(name)->solve(grid_mdp(g));
    EXPECT_EQ(sol.policy, expected) << name;
    const double v4 = 1.0 / (1.0 - g * g);
    EXPECT_NEAR(sol.q(4, 1), v4, 1e-9) << name;
    EXPECT_NEAR(sol.q(5, 3), g * v4, 1e-9) << name;
    EXPECT_NEAR(sol.q(0, 1), g * g * v4, 1e-9) << name;
    EXPECT_NEAR(sol.q(0, 2), g * g * v4, 1e-9) << name;
    EXPECT_NEAR(sol.q(0, 0), g * g * g * v4, 1e-9) << name;
  }
}

// The 2-state stay/switch internal MDP of eq. (5) with R(0, stay) = 1 and R(1, switch) = 0.5: stay
// in 0, switch from 1; Q(0, stay) = 1/(1 − γ), Q(1, switch) = 0.5 + γ/(1 − γ), the others γ Q(1,
// switch). The 3-state version matches the reference value iteration.
TEST(Lspi, InternalStaySwitchMdp) {
  const double g = 0.9;
  auto m = internal_mdp(2, g);
  m.r(0, 0) = 1.0;
  m.r(1, 1) = 0.5;
  for (const std::string name : {"lspi", "value_iteration"}) {
    const auto sol = make(name)->solve(m);
    EXPECT_EQ(sol.policy, (std::vector<int>{0, 1})) << name;
    const double v0 = 1.0 / (1.0 - g), v1 = 0.5 + g * v0;
    EXPECT_NEAR(sol.q(0, 0), v0, 1e-9) << name;
    EXPECT_NEAR(sol.q(1, 1), v1, 1e-9) << name;
    EXPECT_NEAR(sol.q(0, 1), g * v1, 1e-9) << name;
    EXPECT_NEAR(sol.q(1, 0), g * v1, 1e-9) << name;
  }
  auto m3 = internal_mdp(3, 0.95);
  m3.r(0, 1) = 0.2;
  m3.r(1, 0) = -0.1;
  m3.r(2, 0) = 0.3;
  m3.r(2, 1) = 0.1;
  expect_matches(make("lspi")->solve(m3), reference_vi(m3), "3-state internal MDP");
}

// A pair with no data (its row of P sums to 0) is a self-loop with zero reward: here state 1's only
// action with data costs 20, so staying forever (value 0) wins; with `unvisited: exclude` the pair
// is never chosen while the state has an action with data, and its Q is γ times the state's value.
TEST(Lspi, NoDataRule) {
  const double g = 0.9;
  auto m = skillab::FiniteMdp::zeros(2, 2, g);
  m.p(0, 0, 0) = 1.0;
  m.r(0, 0) = 1.0;
  m.p(0, 1, 1) = 1.0;
  m.p(1, 0, 0) = 1.0;
  m.r(1, 0) = -20.0;
  // (1, 1): no data.
  const double v0 = 1.0 / (1.0 - g);
  for (const std::string name : {"lspi", "value_iteration"}) {
    const auto loop = make(name)->solve(m);
    EXPECT_EQ(loop.policy[1], 1) << name;
    EXPECT_NEAR(loop.q(1, 1), 0.0, 1e-9) << name;
    EXPECT_NEAR(loop.q(1, 0), -20.0 + g * v0, 1e-9) << name;
    const auto excl = make(name, "{unvisited: exclude}")->solve(m);
    EXPECT_EQ(excl.policy[1], 0) << name;
    EXPECT_NEAR(excl.q(1, 1), g * (-20.0 + g * v0), 1e-9) << name;
  }
}

// Malformed models are rejected with std::invalid_argument naming the state and action (or the
// size, or γ).
TEST(Lspi, ValidatesTheModel) {
  auto check = [](const skillab::FiniteMdp& m, const std::string& part) {
    for (const std::string name : {"lspi", "value_iteration"}) {
      try {
        make(name)->solve(m);
        ADD_FAILURE() << name << ": expected an error containing '" << part << "'";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << name << ": " << e.what();
      }
    }
  };
  auto m = internal_mdp(3, 0.9);
  m.p(1, 0, 1) = 0.5;
  check(m, "state 1, action 0");
  m = internal_mdp(3, 0.9);
  m.p(2, 1, 0) = -0.5;
  m.p(2, 1, 1) = 1.5;
  check(m, "state 2, action 1");
  m = internal_mdp(3, 1.0);
  check(m, "gamma");
  m = internal_mdp(3, 0.9);
  m.rewards.pop_back();
  check(m, "rewards has 5 values");
  m = internal_mdp(3, 0.9);
  m.r(0, 1) = std::nan("");
  check(m, "state 0, action 1");
  m = internal_mdp(3, 0.9);
  m.features = Eigen::MatrixXd::Identity(5, 6);
  check(m, "features");
  // Within 1e-6 of 1 is accepted.
  m = internal_mdp(3, 0.9);
  m.p(0, 0, 0) = 1.0 + 5e-7;
  EXPECT_NO_THROW(make("lspi")->solve(m));
}

// The learners validate their sections: unknown keys and bad values are ConfigErrors.
TEST(Lspi, ConfigValidation) {
  EXPECT_THROW(make("lspi", "{max_iteration: 3}"), skillab::ConfigError);
  EXPECT_THROW(make("lspi", "{ridge: 0}"), skillab::ConfigError);
  EXPECT_THROW(make("lspi", "{unvisited: guess}"), skillab::ConfigError);
  EXPECT_THROW(make("value_iteration", "{tolerance: 1}"), skillab::ConfigError);
  EXPECT_NO_THROW(make("lspi", "{max_iterations: 5, epsilon: 1e-8}"));
}

// With max_iterations 1 on a problem that needs more, LSPI stops and says it did not converge.
TEST(Lspi, StopsAtMaxIterations) {
  const auto sol = make("lspi", "{max_iterations: 1}")->solve(grid_mdp(0.9));
  EXPECT_EQ(sol.iterations, 1);
  EXPECT_FALSE(sol.converged);
}
