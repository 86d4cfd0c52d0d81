// Curious Dr. MISFA's parts: internal agent, gating, training windows, freezing rule.
#include "skillab/pipeline/misfa.hpp"
#include "skillab/pipeline/skill.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace skillab::pipeline {

InternalAgent::InternalAgent(int states, double eta, double gamma)
    : n_(states), eta_(eta), gamma_(gamma) {
  if (states < 1) throw std::invalid_argument("the internal agent needs at least one state");
  r_.assign(static_cast<std::size_t>(n_) * 2 * n_, 0.0);
  policy_.assign(static_cast<std::size_t>(n_), kStay);
}

void InternalAgent::add_state() {
  const int m = n_ + 1;
  std::vector<double> r(static_cast<std::size_t>(m) * 2 * m, 0.0);
  for (int p = 0; p < n_; ++p)
    for (int a = 0; a < 2; ++a)
      for (int c = 0; c < n_; ++c)
        r[(static_cast<std::size_t>(p) * 2 + a) * m + c] = r_[index(p, a, c)];
  n_ = m;
  r_ = std::move(r);
  policy_.push_back(kStay);
}

std::size_t InternalAgent::index(int prev, int action, int cur) const {
  assert(prev >= 0 && prev < n_ && cur >= 0 && cur < n_ && (action == kStay || action == kSwitch));
  return (static_cast<std::size_t>(prev) * 2 + action) * n_ + cur;
}

double InternalAgent::transition(int from, int action, int to) const {
  if (action == kStay || n_ == 1) return from == to ? 1.0 : 0.0;
  return from == to ? 0.0 : 1.0 / (n_ - 1);
}

void InternalAgent::update_reward(int prev, int action, int cur, double reward) {
  double& r = r_[index(prev, action, cur)];
  r = (1.0 - eta_) * r + eta_ * reward;
}

double InternalAgent::reward(int prev, int action, int cur) const {
  return r_[index(prev, action, cur)];
}

FiniteMdp InternalAgent::model() const {
  FiniteMdp m = FiniteMdp::zeros(n_, 2, gamma_);
  for (int s = 0; s < n_; ++s)
    for (int a = 0; a < 2; ++a) {
      double r = 0.0;
      for (int s2 = 0; s2 < n_; ++s2) {
        const double p = transition(s, a, s2);
        m.p(s, a, s2) = p;
        r += p * reward(s, a, s2);
      }
      m.r(s, a) = r;
    }
  return m;
}

void InternalAgent::solve(Learner& learner) {
  const Solution sol = learner.solve(model());
  if (static_cast<int>(sol.policy.size()) != n_)
    throw std::runtime_error("the learner returned a policy of " +
                             std::to_string(sol.policy.size()) + " states for the " +
                             std::to_string(n_) + "-state internal MDP");
  policy_ = sol.policy;
  for (int& a : policy_)
    if (a != kStay && a != kSwitch) a = kStay;
}

int InternalAgent::choose(int state, double epsilon, Rng& rng) const {
  if (rng.uniform() < epsilon) return static_cast<int>(rng.below(2));
  return policy_.at(static_cast<std::size_t>(state));
}

int InternalAgent::next_state(int state, int action, Rng& rng) const {
  if (action == kStay || n_ == 1) return state;
  int k = static_cast<int>(rng.below(static_cast<std::uint64_t>(n_ - 1)));
  return k >= state ? k + 1 : k;
}

// Mean of module.clusterer.distance(module.encoder.encode(x)) over `window`; fills `outputs` when
// non-null.
static double mean_error(const Module& module, const std::vector<Eigen::VectorXf>& window,
                         std::vector<Eigen::VectorXd>* outputs) {
  if (outputs) outputs->clear();
  if (window.empty()) return std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const auto& x : window) {
    Eigen::VectorXd y = module.encoder->encode(x);
    const double d = module.clusterer->distance(y);
    sum += std::isfinite(d) ? d : std::numeric_limits<double>::max() / 1e6;
    if (outputs) outputs->push_back(std::move(y));
  }
  return sum / static_cast<double>(window.size());
}

GateResult gate_window(const std::vector<const Module*>& frozen,
                       const std::vector<Eigen::VectorXf>& window, double delta,
                       std::vector<std::vector<Eigen::VectorXd>>* outputs) {
  GateResult g;
  if (outputs) outputs->assign(frozen.size(), {});
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; m < frozen.size(); ++m) {
    const double e = mean_error(*frozen[m], window, outputs ? &(*outputs)[m] : nullptr);
    g.mean_errors.push_back(e);
    if (!(e >= g.lowest_error)) g.lowest_error = e;
    if (e < delta && e < best) {
      best = e;
      g.module = static_cast<int>(m);
    }
  }
  return g;
}

double absolute_progress(const std::deque<double>& window_errors, int k) {
  if (k < 1 || window_errors.size() < 2 * static_cast<std::size_t>(k)) return 0.0;
  const std::size_t n = window_errors.size(), kk = static_cast<std::size_t>(k);
  double older = 0.0, newer = 0.0;
  for (std::size_t i = 0; i < kk; ++i) {
    older += window_errors[n - 2 * kk + i];
    newer += window_errors[n - kk + i];
  }
  return std::abs(older - newer) / static_cast<double>(k);
}

double window_order(const std::vector<Eigen::VectorXd>& outputs) {
  const std::size_t n = outputs.size();
  if (n < 3) return 0.0;
  const Eigen::Index d = outputs.front().size();
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  for (const auto& y : outputs) {
    if (y.size() != d) return 0.0;
    mean += y;
  }
  mean /= static_cast<double>(n);
  double v = 0.0, step = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    v += (outputs[i] - mean).squaredNorm();
    if (i > 0) step += (outputs[i] - outputs[i - 1]).squaredNorm();
  }
  v /= static_cast<double>(n);
  step /= static_cast<double>(n - 1);
  if (!(v > 0.0) || !std::isfinite(v) || !std::isfinite(step)) return 0.0;
  // Not clipped at 0: for independent draws E[Δ] = 2 v (up to a factor n / (n - 1)), so a stream
  // in random order scores about 0 on average however its values are distributed.
  return 1.0 - step / (2.0 * v);
}

double self_information(const std::vector<int>& q, const std::vector<int>& state,
                        const std::vector<char>& follows, std::size_t min_pairs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (q.size() != state.size() || q.size() != follows.size()) return nan;
  // Counts of (S_t, q_t−1, q_t) over the pairs of consecutive steps.
  std::map<int, std::array<std::int64_t, 4>> by_state;
  std::int64_t pairs = 0, ones = 0;
  for (std::size_t i = 1; i < q.size(); ++i) {
    if (!follows[i]) continue;
    const int a = q[i - 1] ? 1 : 0, b = q[i] ? 1 : 0;
    ++by_state[state[i]][static_cast<std::size_t>(2 * a + b)];
    ++pairs;
    ones += b;
  }
  if (pairs < static_cast<std::int64_t>(min_pairs) || ones == 0 || ones == pairs) return nan;
  auto h2 = [](double p) {
    return p <= 0.0 || p >= 1.0 ? 0.0 : -(p * std::log2(p) + (1.0 - p) * std::log2(1.0 - p));
  };
  const double n = static_cast<double>(pairs);
  double cmi = 0.0;
  // First-order bias of the plug-in estimate (Miller-Madow): each state in which both q_t−1 and
  // q_t vary adds about 1 / (2 n ln 2) bits of spurious information; it is taken off.
  int varying = 0;
  for (const auto& [s, c] : by_state) {
    const bool prev_varies = (c[0] + c[1]) > 0 && (c[2] + c[3]) > 0;
    const bool cur_varies = (c[0] + c[2]) > 0 && (c[1] + c[3]) > 0;
    varying += prev_varies && cur_varies;
  }
  cmi -= static_cast<double>(varying) / (2.0 * n * std::log(2.0));
  for (const auto& [s, c] : by_state) {
    const double ns = static_cast<double>(c[0] + c[1] + c[2] + c[3]);
    const double prev0 = static_cast<double>(c[0] + c[1]), prev1 = static_cast<double>(c[2] + c[3]);
    // I(q_t ; q_t−1 | S = s) = H(q_t | s) − H(q_t | q_t−1, s).
    double cond = 0.0;
    if (prev0 > 0) cond += prev0 / ns * h2(static_cast<double>(c[1]) / prev0);
    if (prev1 > 0) cond += prev1 / ns * h2(static_cast<double>(c[3]) / prev1);
    cmi += ns / n * (h2(static_cast<double>(c[1] + c[3]) / ns) - cond);
  }
  return cmi / h2(static_cast<double>(ones) / n);
}

TrainResult train_window(Module& m, const std::vector<Eigen::VectorXf>& window, bool continues,
                         double smoothing, int recent_capacity) {
  TrainResult t;
  t.error_before = m.clusterer->total_error();
  t.error_after = t.error_before;
  for (std::size_t i = 0; i < window.size(); ++i) {
    Eigen::VectorXd y = m.encoder->update(window[i], i > 0 || continues);
    const ClusterStep step = m.clusterer->update(y);
    t.error_after = step.total_error;
    if (!m.smoothed_started) {
      m.smoothed_error = step.total_error;
      m.smoothed_started = true;
    } else {
      m.smoothed_error = (1.0 - smoothing) * m.smoothed_error + smoothing * step.total_error;
    }
    ++m.trained;
    m.recent.push_back(y);
    while (static_cast<int>(m.recent.size()) > recent_capacity) m.recent.pop_front();

    t.smoothed.push_back(m.smoothed_error);
    t.steps.push_back(step);
    t.outputs.push_back(std::move(y));
  }
  t.reward = t.error_before - t.error_after;
  return t;
}

void refine_two_means(const std::deque<Eigen::VectorXd>& recent, Eigen::VectorXd& low,
                      Eigen::VectorXd& high, int iterations) {
  if (recent.empty() || low.size() != high.size()) return;
  std::vector<char> side(recent.size(), -1);
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    Eigen::VectorXd sum[2] = {Eigen::VectorXd::Zero(low.size()), Eigen::VectorXd::Zero(low.size())};
    std::int64_t n[2] = {0, 0};
    for (std::size_t i = 0; i < recent.size(); ++i) {
      const Eigen::VectorXd& y = recent[i];
      if (y.size() != low.size()) continue;
      const char s = squared_distance(y, low) <= squared_distance(y, high) ? 0 : 1;
      if (s != side[i]) changed = true;
      side[i] = s;
      sum[static_cast<int>(s)] += y;
      ++n[static_cast<int>(s)];
    }
    if (!changed) break;
    if (n[0] > 0) low = sum[0] / static_cast<double>(n[0]);
    if (n[1] > 0) high = sum[1] / static_cast<double>(n[1]);
  }
}

FreezeCheck two_cluster_structure(const Clusterer& clusterer,
                                  const std::deque<Eigen::VectorXd>& recent) {
  FreezeCheck c;
  const std::vector<Eigen::VectorXd> centers = clusterer.centers();
  if (centers.size() < 2) {
    c.reason = "fewer than two cluster centres";
    return c;
  }
  if (recent.empty()) {
    c.reason = "no recent outputs";
    return c;
  }
  std::vector<std::int64_t> count(centers.size(), 0);
  std::vector<double> dist(centers.size(), 0.0);
  for (const auto& y : recent) {
    int best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < centers.size(); ++k) {
      const double d = squared_distance(y, centers[k]);
      if (d < bd) {
        bd = d;
        best = static_cast<int>(k);
      }
    }
    ++count[static_cast<std::size_t>(best)];
    dist[static_cast<std::size_t>(best)] += std::sqrt(bd);
  }
  std::vector<int> order(centers.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return count[static_cast<std::size_t>(a)] > count[static_cast<std::size_t>(b)];
  });
  int a = order[0], b = order[1];
  if (centers[static_cast<std::size_t>(a)](0) > centers[static_cast<std::size_t>(b)](0))
    std::swap(a, b);
  c.low = a;
  c.high = b;
  const double n = static_cast<double>(recent.size());
  c.low_share = static_cast<double>(count[static_cast<std::size_t>(a)]) / n;
  c.high_share = static_cast<double>(count[static_cast<std::size_t>(b)]) / n;
  c.separation = std::sqrt(
      squared_distance(centers[static_cast<std::size_t>(a)], centers[static_cast<std::size_t>(b)]));
  const double in_two =
      static_cast<double>(count[static_cast<std::size_t>(a)] + count[static_cast<std::size_t>(b)]);
  c.spread = in_two > 0
                 ? (dist[static_cast<std::size_t>(a)] + dist[static_cast<std::size_t>(b)]) / in_two
                 : 0.0;
  c.contrast = c.spread > 0 ? c.separation / c.spread : std::numeric_limits<double>::infinity();
  // Slowness: how often consecutive outputs in the two main clusters switch between them.
  std::int64_t pairs = 0, flips = 0;
  int prev = -1;
  for (const auto& y : recent) {
    const double da = squared_distance(y, centers[static_cast<std::size_t>(a)]);
    const double db = squared_distance(y, centers[static_cast<std::size_t>(b)]);
    const int k = da <= db ? 0 : 1;
    if (prev >= 0) {
      ++pairs;
      flips += k != prev;
    }
    prev = k;
  }
  c.flip_rate = pairs ? static_cast<double>(flips) / static_cast<double>(pairs) : 0.0;
  c.ok = true;
  return c;
}

bool split_two_groups(const std::deque<Eigen::VectorXd>& recent, Eigen::VectorXd& low,
                      Eigen::VectorXd& high) {
  if (recent.size() < 2) return false;
  const Eigen::Index d = recent.front().size();
  if (d < 1) return false;
  for (const auto& y : recent)
    if (y.size() != d) return false;
  const double n = static_cast<double>(recent.size());
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  for (const auto& y : recent) mean += y;
  mean /= n;
  // The axis to split along: the first coordinate, or the principal axis (power iteration on the
  // covariance) for more dimensions.
  Eigen::VectorXd axis = Eigen::VectorXd::Unit(d, 0);
  if (d > 1) {
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(d, d);
    for (const auto& y : recent) cov += (y - mean) * (y - mean).transpose();
    axis = Eigen::VectorXd::Ones(d).normalized();
    for (int it = 0; it < 100; ++it) {
      Eigen::VectorXd next = cov * axis;
      const double norm = next.norm();
      if (!(norm > 0.0)) break;
      axis = next / norm;
    }
  }
  std::vector<std::pair<double, std::size_t>> proj;
  proj.reserve(recent.size());
  for (std::size_t i = 0; i < recent.size(); ++i) proj.push_back({recent[i].dot(axis), i});
  std::sort(proj.begin(), proj.end());
  if (!(proj.back().first > proj.front().first)) return false;
  // Otsu: the threshold between sorted positions k-1 and k that maximises n1 n2 (m1 - m2)^2.
  double total = 0.0;
  for (const auto& p : proj) total += p.first;
  double left = 0.0, best = -1.0;
  std::size_t best_k = 1;
  for (std::size_t k = 1; k < proj.size(); ++k) {
    left += proj[k - 1].first;
    if (proj[k].first == proj[k - 1].first) continue;  // not a threshold between two values
    const double n1 = static_cast<double>(k), n2 = n - n1;
    const double m1 = left / n1, m2 = (total - left) / n2;
    const double between = n1 * n2 * (m1 - m2) * (m1 - m2);
    if (between > best) {
      best = between;
      best_k = k;
    }
  }
  low = Eigen::VectorXd::Zero(d);
  high = Eigen::VectorXd::Zero(d);
  for (std::size_t k = 0; k < proj.size(); ++k) (k < best_k ? low : high) += recent[proj[k].second];
  low /= static_cast<double>(best_k);
  high /= n - static_cast<double>(best_k);
  if (d > 1) refine_two_means(recent, low, high);
  if (low(0) > high(0)) std::swap(low, high);
  return true;
}

FreezeCheck level_structure(const std::deque<Eigen::VectorXd>& recent, const Eigen::VectorXd& low,
                            const Eigen::VectorXd& high) {
  FreezeCheck c;
  if (recent.empty()) {
    c.reason = "no recent outputs";
    return c;
  }
  std::int64_t count[2] = {0, 0};
  double dist[2] = {0.0, 0.0};
  std::int64_t pairs = 0, flips = 0;
  int prev = -1;
  for (const auto& y : recent) {
    const double dl = squared_distance(y, low), dh = squared_distance(y, high);
    const int k = dl <= dh ? 0 : 1;
    ++count[k];
    dist[k] += std::sqrt(k == 0 ? dl : dh);
    if (prev >= 0) {
      ++pairs;
      flips += k != prev;
    }
    prev = k;
  }
  const double n = static_cast<double>(recent.size());
  c.low = 0;
  c.high = 1;
  c.low_share = static_cast<double>(count[0]) / n;
  c.high_share = static_cast<double>(count[1]) / n;
  c.separation = std::sqrt(squared_distance(low, high));
  c.spread = (dist[0] + dist[1]) / n;
  c.contrast = c.spread > 0 ? c.separation / c.spread : std::numeric_limits<double>::infinity();
  c.flip_rate = pairs ? static_cast<double>(flips) / static_cast<double>(pairs) : 0.0;
  c.ok = true;
  return c;
}

FreezeCheck feature_levels(const Module& m, LevelSource source, Eigen::VectorXd& low,
                           Eigen::VectorXd& high) {
  if (source == LevelSource::Clusters) {
    FreezeCheck c = two_cluster_structure(*m.clusterer, m.recent);
    if (c.ok) {
      const auto centers = m.clusterer->centers();
      low = centers[static_cast<std::size_t>(c.low)];
      high = centers[static_cast<std::size_t>(c.high)];
    }
    return c;
  }
  if (!split_two_groups(m.recent, low, high)) {
    FreezeCheck c;
    c.reason = "the recent outputs do not split into two groups (constant output)";
    return c;
  }
  return level_structure(m.recent, low, high);
}

}  // namespace skillab::pipeline
