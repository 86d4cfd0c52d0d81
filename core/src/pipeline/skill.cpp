// Skills: quantizer, the augmented-space models of eq. (6), and the policy from the learner.
#include "skillab/pipeline/skill.hpp"

#include <stdexcept>

namespace skillab::pipeline {

int Quantizer::state(const Eigen::VectorXd& y) const { return state(y, -1); }

int Quantizer::state(const Eigen::VectorXd& y, int previous) const {
  if (kind == Kind::Sign || low.size() != y.size() || high.size() != y.size())
    return y.size() > 0 && y(0) >= 0.0 ? 1 : 0;
  // Position along the line between the centres: 0 at `low`, 1 at `high`.
  const double d2 = squared_distance(high, low);
  if (!(d2 > 0.0)) return 0;
  double u = 0.0;
  for (Eigen::Index i = 0; i < y.size(); ++i) u += (y(i) - low(i)) * (high(i) - low(i));
  u /= d2;
  const double band = previous < 0 ? 0.0 : 0.5 * hysteresis;
  if (previous == 1) return u < 0.5 - band ? 0 : 1;
  if (previous == 0) return u > 0.5 + band ? 1 : 0;
  return u >= 0.5 ? 1 : 0;
}

SkillModel::SkillModel(AugmentedSpace space, Quantizer quantizer, SkillReward reward,
                       int persistence)
    : space_(space),
      quantizer_(std::move(quantizer)),
      reward_(reward),
      persistence_(std::max(persistence, 1)) {
  const std::size_t sa = static_cast<std::size_t>(space_.states()) * kNumActions;
  counts_.assign(sa * static_cast<std::size_t>(space_.states()), 0.0);
  reward_sum_.assign(sa, 0.0);
  visits_.assign(sa, 0);
}

int SkillModel::add(const Transition& t) {
  if (!t.chained || committed_ < 0) {
    commit_ready(true);
    committed_ = quantizer_.state(t.y_from);
    raw_last_ = committed_;
  }
  raw_last_ = quantizer_.state(t.y_to, raw_last_);
  pending_.push_back({t, raw_last_});
  commit_ready(false);
  return raw_last_;
}

void SkillModel::finish() { commit_ready(true); }

// Decides pending transitions from the front: one whose quantized state differs from the committed
// state is a change when that state holds for `persistence_` transitions from it on, a blip (no
// change) when the state returns sooner; undecided while the run is still shorter than
// persistence and not flushed.
void SkillModel::commit_ready(bool flush) {
  const std::size_t k = static_cast<std::size_t>(persistence_);
  while (!pending_.empty()) {
    const int cur = committed_;
    const Pending& p = pending_.front();
    int next = cur;
    if (p.raw_to != cur) {
      std::size_t run = 0;
      while (run < pending_.size() && run < k && pending_[run].raw_to != cur) ++run;
      if (run >= k)
        next = p.raw_to;
      else if (run == pending_.size() && !flush)
        return;
    }
    record(p.t, cur, next);
    committed_ = next;
    pending_.pop_front();
  }
}

void SkillModel::record(const Transition& t, int f1, int f2) {
  auto inside = [&](GridCell c) {
    return c.x >= 0 && c.y >= 0 && c.x < space_.cols && c.y < space_.rows;
  };
  if (!inside(t.from) || !inside(t.to)) return;
  const int s = space_.index(t.from, t.hand_from, f1, t.moved_from);
  const int s2 = space_.index(t.to, t.hand_to, f2, t.moved_to);
  const int a = static_cast<int>(t.action);
  const std::size_t sa = static_cast<std::size_t>(s) * kNumActions + a;
  counts_[sa * static_cast<std::size_t>(space_.states()) + s2] += 1.0;
  double r = 0.0;
  switch (reward_) {
    case SkillReward::Quantized:
      r = 2.0 * std::abs(f2 - f1);
      break;
    case SkillReward::Raw:
      r = std::sqrt(squared_distance(t.y_to, t.y_from));
      break;
    case SkillReward::Change:
      r = f1 != f2 ? std::sqrt(squared_distance(t.y_to, t.y_from)) : 0.0;
      break;
  }
  reward_sum_[sa] += r;
  ++visits_[sa];
  ++samples_;
}

double SkillModel::mean_reward(int s, int a) const {
  const std::size_t sa = static_cast<std::size_t>(s) * kNumActions + a;
  return visits_[sa] ? reward_sum_[sa] / (static_cast<double>(visits_[sa]) + reward_prior_) : 0.0;
}

FiniteMdp SkillModel::mdp(double gamma, bool terminal) const {
  if (!pending_.empty())
    throw std::logic_error("SkillModel::mdp() with undecided transitions: call finish() first");
  const int n = space_.states();
  const int total = terminal ? n + 1 : n;
  FiniteMdp m = FiniteMdp::zeros(total, kNumActions, gamma);
  for (int s = 0; s < n; ++s)
    for (int a = 0; a < kNumActions; ++a) {
      const std::size_t sa = static_cast<std::size_t>(s) * kNumActions + a;
      if (!visits_[sa]) continue;
      const double v = static_cast<double>(visits_[sa]);
      for (int s2 = 0; s2 < n; ++s2) {
        const double p = counts_[sa * static_cast<std::size_t>(n) + s2] / v;
        if (terminal && space_.feature_state(s2) != space_.feature_state(s))
          m.p(s, a, n) += p;
        else
          m.p(s, a, s2) = p;
      }
      m.r(s, a) = reward_sum_[sa] / (v + reward_prior_);
    }
  if (terminal)
    for (int a = 0; a < kNumActions; ++a) m.p(n, a, n) = 1.0;
  return m;
}

Skill build_skill(const SkillModel& model, Learner& learner, double gamma,
                  const std::vector<char>& initiation_cells, int timeout, bool terminal) {
  Skill k;
  k.persistence = model.persistence();
  k.space = model.space();
  k.quantizer = model.quantizer();
  k.timeout = timeout;
  k.model_samples = model.samples();
  const FiniteMdp mdp = model.mdp(gamma, terminal);
  const Solution sol = learner.solve(mdp);
  const int n = k.space.states();
  if (static_cast<int>(sol.policy.size()) != mdp.states)
    throw std::runtime_error("the learner returned a policy of " +
                             std::to_string(sol.policy.size()) + " states for the " +
                             std::to_string(n) + "-state skill MDP");
  k.policy.assign(sol.policy.begin(), sol.policy.begin() + n);
  for (int& a : k.policy)
    if (a < 0 || a >= kNumActions) a = 0;
  k.q = sol.q.topRows(std::min<Eigen::Index>(n, sol.q.rows()));
  k.rewards.assign(static_cast<std::size_t>(n) * kNumActions, 0.0);
  k.visits.assign(static_cast<std::size_t>(n) * kNumActions, 0);
  for (int s = 0; s < n; ++s)
    for (int a = 0; a < kNumActions; ++a) {
      k.rewards[static_cast<std::size_t>(s) * kNumActions + a] = model.mean_reward(s, a);
      k.visits[static_cast<std::size_t>(s) * kNumActions + a] = model.visits(s, a);
    }
  k.initiation.assign(static_cast<std::size_t>(n), 0);
  for (int s = 0; s < n; ++s) {
    const GridCell c = k.space.cell(s);
    const std::size_t ci = static_cast<std::size_t>(c.y * k.space.cols + c.x);
    k.initiation[static_cast<std::size_t>(s)] =
        ci < initiation_cells.size() ? initiation_cells[ci] : 1;
  }
  return k;
}

}  // namespace skillab::pipeline
