// Learner `value_iteration`: Q_{k+1} = R + γ P max_a Q_k until the largest change is below a
// relative tolerance (1e-12 by default), then the greedy policy with deterministic ties, and
// (`polish`) an exact evaluation of that policy by one linear solve so that Q carries no residual
// iteration error. The same model rules as `lspi` (validation, the no-data rule, tie-breaking), so
// the two are interchangeable.
#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "skillab/mdp_model.hpp"
#include "skillab/config.hpp"
#include "skillab/learner.hpp"

namespace {

using skillab::mdp::Model;
using skillab::mdp::Unvisited;

struct ViConfig {
  double tolerance = 1e-12;
  std::int64_t max_iterations = 1000000;
  double tie_tolerance = 1e-9;
  Unvisited unvisited = Unvisited::SelfLoop;
  bool polish = true;
};

ViConfig read_config(const skillab::PluginArgs& args) {
  skillab::ConfigReader r(args.config, args.section);
  ViConfig c;
  c.tolerance = r.number("tolerance", 1e-12, skillab::Bounds::range(1e-15, 1e-2));
  c.max_iterations = r.integer("max_iterations", 1000000, skillab::Bounds::range(1, 1e9));
  c.tie_tolerance = r.number("tie_tolerance", 1e-9, skillab::Bounds::range(0.0, 1e-3));
  c.unvisited = skillab::mdp::read_unvisited(r);
  c.polish = r.flag("polish", true);
  r.finish();
  return c;
}

class ValueIteration final : public skillab::Learner {
 public:
  explicit ValueIteration(const skillab::PluginArgs& args) : cfg_(read_config(args)) {}

  skillab::Solution solve(const skillab::FiniteMdp& mdp) override {
    const Model m = skillab::mdp::prepare(mdp, "value_iteration");
    const int S = m.states, A = m.actions;
    // Which actions count for the max (all, or those with data under Unvisited::Exclude).
    std::vector<char> allowed(m.has_data.size(), 1);
    if (cfg_.unvisited == Unvisited::Exclude)
      for (int s = 0; s < S; ++s) {
        bool any = false;
        for (int a = 0; a < A; ++a) any = any || m.has_data[static_cast<std::size_t>(s * A + a)];
        if (any)
          for (int a = 0; a < A; ++a)
            allowed[static_cast<std::size_t>(s * A + a)] =
                m.has_data[static_cast<std::size_t>(s * A + a)];
      }
    Eigen::VectorXd q = m.r, v(S);
    skillab::Solution sol;
    for (std::int64_t it = 1; it <= cfg_.max_iterations; ++it) {
      for (int s = 0; s < S; ++s) {
        double best = -std::numeric_limits<double>::infinity();
        for (int a = 0; a < A; ++a)
          if (allowed[static_cast<std::size_t>(s * A + a)]) best = std::max(best, q(s * A + a));
        v(s) = best;
      }
      Eigen::VectorXd next = m.r + m.gamma * (m.p * v);
      const double change = (next - q).cwiseAbs().maxCoeff();
      const double scale = std::max(1.0, next.cwiseAbs().maxCoeff());
      q = std::move(next);
      sol.iterations = static_cast<int>(std::min<std::int64_t>(it, INT32_MAX));
      if (change <= cfg_.tolerance * scale) {
        sol.converged = true;
        break;
      }
    }
    sol.policy.resize(static_cast<std::size_t>(S));
    for (int s = 0; s < S; ++s)
      sol.policy[static_cast<std::size_t>(s)] = skillab::mdp::greedy(
          q.data() + static_cast<std::ptrdiff_t>(s) * A, s, m, cfg_.unvisited, cfg_.tie_tolerance);
    if (sol.converged && cfg_.polish && S <= 5000) {
      // Exact evaluation of the greedy policy, (I − γ P_π) V = R_π, Q = R + γ P V: removes the
      // tolerance's residual error from Q. Kept only if that policy is greedy for its own Q (it is
      // whenever the iteration has converged past the gaps between action values).
      Eigen::MatrixXd lhs(S, S);
      Eigen::VectorXd rhs(S);
      for (int s = 0; s < S; ++s) {
        const Eigen::Index row =
            static_cast<Eigen::Index>(s) * A + sol.policy[static_cast<std::size_t>(s)];
        lhs.row(s) = -m.gamma * m.p.row(row);
        lhs(s, s) += 1.0;
        rhs(s) = m.r(row);
      }
      const Eigen::VectorXd exact_v = lhs.partialPivLu().solve(rhs);
      const Eigen::VectorXd exact_q = m.r + m.gamma * (m.p * exact_v);
      bool stable = exact_q.allFinite();
      for (int s = 0; s < S && stable; ++s)
        stable = skillab::mdp::greedy(exact_q.data() + static_cast<std::ptrdiff_t>(s) * A, s, m,
                                      cfg_.unvisited, cfg_.tie_tolerance) ==
                 sol.policy[static_cast<std::size_t>(s)];
      if (stable) q = exact_q;
    }
    sol.q =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            q.data(), S, A);
    return sol;
  }

 private:
  const ViConfig cfg_;
};

}  // namespace

SKILLAB_PLUGIN(skillab::Learner, "value_iteration", "0.1.0", ValueIteration)
