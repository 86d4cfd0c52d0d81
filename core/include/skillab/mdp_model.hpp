// Shared by the learner plugins (lspi, value_iteration): validation of a FiniteMdp, the rule for
// (s, a) pairs without data, and deterministic greedy action selection.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skillab/config.hpp"
#include "skillab/learner.hpp"

namespace skillab::mdp {

/// What a (s, a) pair whose row of P sums to 0 (no data) means.
enum class Unvisited {
  SelfLoop,  ///< stays in s with zero reward (and may be chosen like any other action)
  Exclude,   ///< as SelfLoop for the values, but never the greedy action while s has an action with
             ///< data
};

inline Unvisited read_unvisited(ConfigReader& r) {
  return r.text("unvisited", "self_loop", {"self_loop", "exclude"}) == "exclude"
             ? Unvisited::Exclude
             : Unvisited::SelfLoop;
}

/// A validated model with the no-data rule applied: every row of `p` sums to exactly 1.
struct Model {
  int states = 0;
  int actions = 0;
  double gamma = 0.0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> p;  ///< (S·A) x S
  Eigen::VectorXd r;                                                         ///< S·A
  std::vector<char> has_data;                                                ///< S·A
};

inline std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

/// Checks sizes, γ ∈ [0, 1), finite non-negative probabilities, rows summing to 0 or 1 (within
/// 1e-6), finite rewards and features. Throws std::invalid_argument naming the state and action.
inline Model prepare(const FiniteMdp& m, const std::string& who) {
  const std::string pre = who + ": ";
  if (m.states < 1 || m.actions < 1)
    throw std::invalid_argument(pre + "the MDP needs at least one state and one action (got " +
                                std::to_string(m.states) + " states, " + std::to_string(m.actions) +
                                " actions)");
  if (!(m.gamma >= 0.0 && m.gamma < 1.0))
    throw std::invalid_argument(pre + "gamma must be in [0, 1), got " + num(m.gamma));
  const std::size_t S = static_cast<std::size_t>(m.states), A = static_cast<std::size_t>(m.actions);
  if (m.transitions.size() != S * A * S)
    throw std::invalid_argument(
        pre + "transitions has " + std::to_string(m.transitions.size()) +
        " values, expected states * actions * states = " + std::to_string(S * A * S));
  if (m.rewards.size() != S * A)
    throw std::invalid_argument(pre + "rewards has " + std::to_string(m.rewards.size()) +
                                " values, expected states * actions = " + std::to_string(S * A));
  if (m.features.size() > 0) {
    if (m.features.rows() != static_cast<Eigen::Index>(S * A) || m.features.cols() < 1)
      throw std::invalid_argument(
          pre + "features must have states * actions = " + std::to_string(S * A) + " rows, got " +
          std::to_string(m.features.rows()) + " x " + std::to_string(m.features.cols()));
    if (!m.features.allFinite())
      throw std::invalid_argument(pre + "features has NaN or infinite values");
  }
  Model out;
  out.states = m.states;
  out.actions = m.actions;
  out.gamma = m.gamma;
  out.p.resize(static_cast<Eigen::Index>(S * A), static_cast<Eigen::Index>(S));
  out.r.resize(static_cast<Eigen::Index>(S * A));
  out.has_data.assign(S * A, 1);
  for (int s = 0; s < m.states; ++s)
    for (int a = 0; a < m.actions; ++a) {
      const auto row = static_cast<Eigen::Index>(static_cast<std::size_t>(s) * A + a);
      const std::string where = "state " + std::to_string(s) + ", action " + std::to_string(a);
      double sum = 0.0;
      for (int s2 = 0; s2 < m.states; ++s2) {
        const double v = m.p(s, a, s2);
        if (!std::isfinite(v) || v < 0.0)
          throw std::invalid_argument(pre + "P(" + std::to_string(s2) + " | " + where +
                                      ") = " + num(v) + " is not a probability");
        sum += v;
      }
      const double rew = m.r(s, a);
      if (!std::isfinite(rew))
        throw std::invalid_argument(pre + "reward of " + where + " is " + num(rew));
      if (std::abs(sum) <= 1e-6) {
        // No data: a self-loop with zero reward.
        out.has_data[static_cast<std::size_t>(row)] = 0;
        out.p.row(row).setZero();
        out.p(row, s) = 1.0;
        out.r(row) = 0.0;
      } else if (std::abs(sum - 1.0) <= 1e-6) {
        for (int s2 = 0; s2 < m.states; ++s2) out.p(row, s2) = m.p(s, a, s2) / sum;
        out.r(row) = rew;
      } else {
        throw std::invalid_argument(pre + "the transition probabilities of " + where + " sum to " +
                                    num(sum) + "; a row must sum to 1 (or to 0 for no data)");
      }
    }
  return out;
}

/// The greedy action in state s for Q values q[0..A): the highest value, and among values within
/// `tol` · max(1, |best|) of it the lowest action index. With Unvisited::Exclude, actions without
/// data are skipped unless no action of s has data.
inline int greedy(const double* q, int s, const Model& m, Unvisited rule, double tol) {
  const int A = m.actions;
  const char* data = m.has_data.data() + static_cast<std::size_t>(s) * A;
  bool any = false;
  for (int a = 0; a < A; ++a) any = any || data[a];
  const bool skip = rule == Unvisited::Exclude && any;
  double best = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < A; ++a)
    if (!(skip && !data[a]) && q[a] > best) best = q[a];
  const double margin = tol * std::max(1.0, std::abs(best));
  for (int a = 0; a < A; ++a)
    if (!(skip && !data[a]) && q[a] >= best - margin) return a;
  return 0;  // unreachable: some action attains the best
}

}  // namespace skillab::mdp
