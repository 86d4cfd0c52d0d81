// Learner `lspi`: model-based least-squares policy iteration (Lagoudakis & Parr 2003) on a finite
// MDP.
//
// Policy evaluation is LSTD-Q with the model, every (s, a) weighted equally:
//   A = Φᵀ (Φ − γ P Π_π Φ),  b = Φᵀ R,  w = A⁻¹ b,
// where row (s, a) of P Π_π Φ is Σ_s' P(s' | s, a) φ(s', π(s')). With a singular A (a
// rank-deficient basis) w is the ridge least-squares solution (AᵀA + λ I)⁻¹ Aᵀ b with a small
// relative λ. With the default tabular indicator basis (Φ = I) the system is solved exactly through
// its reduction to the state values, (I − γ P_π) V = R_π, Q = R + γ P V: the same solution at a
// fraction of the cost. Policy improvement is greedy with deterministic ties (lowest action index
// within a tolerance).
#include <algorithm>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "skillab/mdp_model.hpp"
#include "skillab/config.hpp"
#include "skillab/learner.hpp"

namespace {

using skillab::mdp::Model;
using skillab::mdp::Unvisited;

struct LspiConfig {
  int max_iterations = 100;
  double epsilon = 1e-10;
  double ridge = 1e-10;
  double tie_tolerance = 1e-9;
  Unvisited unvisited = Unvisited::SelfLoop;
};

LspiConfig read_config(const skillab::PluginArgs& args) {
  skillab::ConfigReader r(args.config, args.section);
  LspiConfig c;
  c.max_iterations =
      static_cast<int>(r.integer("max_iterations", 100, skillab::Bounds::range(1, 1000000)));
  c.epsilon = r.number("epsilon", 1e-10, skillab::Bounds::at_least(0.0));
  c.ridge = r.number("ridge", 1e-10, skillab::Bounds::positive());
  c.tie_tolerance = r.number("tie_tolerance", 1e-9, skillab::Bounds::range(0.0, 1e-3));
  c.unvisited = skillab::mdp::read_unvisited(r);
  r.finish();
  return c;
}

class Lspi final : public skillab::Learner {
 public:
  explicit Lspi(const skillab::PluginArgs& args) : cfg_(read_config(args)) {}

  skillab::Solution solve(const skillab::FiniteMdp& mdp) override {
    const Model m = skillab::mdp::prepare(mdp, "lspi");
    const int S = m.states, A = m.actions;
    const bool tabular = mdp.features.size() == 0;

    // π₀: greedy on the immediate reward.
    std::vector<int> policy = greedy_policy(m, m.r);
    Eigen::VectorXd w, q;
    skillab::Solution sol;
    for (int it = 1; it <= cfg_.max_iterations; ++it) {
      Eigen::VectorXd w_new;
      if (tabular) {
        w_new = evaluate_tabular(m, policy);
        q = w_new;
      } else {
        w_new = evaluate_basis(m, mdp.features, policy);
        q = mdp.features * w_new;
      }
      const std::vector<int> next = greedy_policy(m, q);
      const bool small_step = w.size() == w_new.size() && (w_new - w).norm() < cfg_.epsilon;
      w = std::move(w_new);
      sol.iterations = it;
      const bool same = next == policy;
      policy = next;
      if (same || small_step) {
        sol.converged = true;
        break;
      }
    }
    sol.policy = std::move(policy);
    sol.q =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            q.data(), S, A);
    return sol;
  }

 private:
  std::vector<int> greedy_policy(const Model& m, const Eigen::VectorXd& q) const {
    std::vector<int> pi(static_cast<std::size_t>(m.states));
    for (int s = 0; s < m.states; ++s)
      pi[static_cast<std::size_t>(s)] =
          skillab::mdp::greedy(q.data() + static_cast<std::ptrdiff_t>(s) * m.actions, s, m,
                               cfg_.unvisited, cfg_.tie_tolerance);
    return pi;
  }

  // Φ = I: V = (I − γ P_π)⁻¹ R_π, Q = R + γ P V (the exact solution of A w = b).
  static Eigen::VectorXd evaluate_tabular(const Model& m, const std::vector<int>& pi) {
    const int S = m.states, A = m.actions;
    Eigen::MatrixXd lhs(S, S);
    Eigen::VectorXd rhs(S);
    for (int s = 0; s < S; ++s) {
      const Eigen::Index row = static_cast<Eigen::Index>(s) * A + pi[static_cast<std::size_t>(s)];
      lhs.row(s) = -m.gamma * m.p.row(row);
      lhs(s, s) += 1.0;
      rhs(s) = m.r(row);
    }
    const Eigen::VectorXd v = lhs.partialPivLu().solve(rhs);
    return m.r + m.gamma * (m.p * v);
  }

  Eigen::VectorXd evaluate_basis(const Model& m, const Eigen::MatrixXd& phi,
                                 const std::vector<int>& pi) const {
    const int S = m.states, A = m.actions;
    const Eigen::Index k = phi.cols();
    Eigen::MatrixXd phi_pi(S, k);  // row s': φ(s', π(s'))
    for (int s = 0; s < S; ++s)
      phi_pi.row(s) = phi.row(static_cast<Eigen::Index>(s) * A + pi[static_cast<std::size_t>(s)]);
    const Eigen::MatrixXd next = m.p * phi_pi;  // (S·A) x k
    const Eigen::MatrixXd a = phi.transpose() * (phi - m.gamma * next);
    const Eigen::VectorXd b = phi.transpose() * m.r;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(a);
    if (lu.rcond() > 1e-12) {
      Eigen::VectorXd w = lu.solve(b);
      if (w.allFinite()) return w;
    }
    // Singular: ridge-regularised least squares, refined by iterated Tikhonov steps
    // w ← w + (AᵀA + λI)⁻¹ Aᵀ (b − A w), which remove the ridge's bias on the range of A (each step
    // shrinks it by λ / (σ² + λ)) while the null-space part stays zero.
    const Eigen::MatrixXd ata = a.transpose() * a;
    const double scale = std::max(ata.trace() / static_cast<double>(k), 1e-300);
    Eigen::MatrixXd reg = ata;
    reg.diagonal().array() += cfg_.ridge * scale;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(reg);
    Eigen::VectorXd w = ldlt.solve(a.transpose() * b);
    for (int i = 0; i < 20; ++i) {
      const Eigen::VectorXd dw = ldlt.solve(a.transpose() * (b - a * w));
      w += dw;
      if (dw.norm() <= 1e-14 * std::max(1.0, w.norm())) break;
    }
    return w;
  }

  const LspiConfig cfg_;
};

}  // namespace

SKILLAB_PLUGIN(skillab::Learner, "lspi", "0.1.0", Lspi)
