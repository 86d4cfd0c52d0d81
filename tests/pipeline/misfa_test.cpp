// Unit tests of the pipeline's internals (Curious Dr. MISFA, skills, evaluation, storage), driven
// by small fakes of the plugin interfaces written here, against hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "skillab/config.hpp"
#include "skillab/io.hpp"
#include "skillab/pipeline/curiosity_rules.hpp"
#include "skillab/pipeline/evaluation.hpp"
#include "skillab/pipeline/misfa.hpp"
#include "skillab/pipeline/settings.hpp"
#include "skillab/pipeline/skill.hpp"
#include "skillab/pipeline/store.hpp"
#include "skillab/pipeline/world.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using namespace skillab;
using namespace skillab::pipeline;

namespace {

// y = x[0] * scale (J = 1); learning only counts updates.
class FakeEncoder final : public Encoder {
 public:
  explicit FakeEncoder(double scale = 1.0) : scale_(scale) {}
  void initialize(int d) override { dim_ = d; }
  int input_dim() const override { return dim_; }
  int output_dim() const override { return 1; }
  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool continues) override {
    ++updates;
    if (!continues) ++breaks;
    return encode(x);
  }
  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    return Eigen::VectorXd::Constant(1, scale_ * x(0));
  }
  double progress() const override { return 0.0; }
  void save(std::ostream& out) const override { write_f64(out, scale_); }
  void load(std::istream& in) override { scale_ = read_f64(in); }
  int updates = 0, breaks = 0;

 private:
  double scale_;
  int dim_ = 1;
};

// Fixed centres; the error of an update is the distance to the nearest; total error = the last
// error times a constant factor (enough to check the pipeline's bookkeeping).
class FakeClusterer final : public Clusterer {
 public:
  explicit FakeClusterer(std::vector<double> centers) {
    for (double c : centers) centers_.push_back(Eigen::VectorXd::Constant(1, c));
  }
  void initialize(int) override {}
  ClusterStep update(const Eigen::VectorXd& y) override {
    ClusterStep s;
    s.winner = assign(y);
    s.error = distance(y);
    total_ = s.error;
    s.total_error = total_;
    return s;
  }
  int assign(const Eigen::VectorXd& y) const override {
    int best = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < centers_.size(); ++k) {
      const double d = std::abs(y(0) - centers_[k](0));
      if (d < bd) {
        bd = d;
        best = static_cast<int>(k);
      }
    }
    return best;
  }
  double distance(const Eigen::VectorXd& y) const override {
    const int k = assign(y);
    return k < 0 ? std::numeric_limits<double>::infinity()
                 : std::abs(y(0) - centers_[static_cast<std::size_t>(k)](0));
  }
  double total_error() const override { return total_; }
  std::vector<Eigen::VectorXd> centers() const override { return centers_; }
  void save(std::ostream& out) const override { write_f64(out, total_); }
  void load(std::istream& in) override { total_ = read_f64(in); }
  double total_ = 0.0;

 private:
  std::vector<Eigen::VectorXd> centers_;
};

// Exact value iteration, an independent solver for the tests' small MDPs.
class TestValueIteration final : public Learner {
 public:
  Solution solve(const FiniteMdp& m) override {
    Solution s;
    s.q = Eigen::MatrixXd::Zero(m.states, m.actions);
    Eigen::VectorXd v = Eigen::VectorXd::Zero(m.states);
    for (int it = 0; it < 2000; ++it) {
      for (int st = 0; st < m.states; ++st)
        for (int a = 0; a < m.actions; ++a) {
          double row = 0.0, ev = 0.0;
          for (int s2 = 0; s2 < m.states; ++s2) {
            row += m.p(st, a, s2);
            ev += m.p(st, a, s2) * v(s2);
          }
          s.q(st, a) = row > 0 ? m.r(st, a) + m.gamma * ev : 0.0;
        }
      v = s.q.rowwise().maxCoeff();
    }
    s.policy.resize(static_cast<std::size_t>(m.states));
    for (int st = 0; st < m.states; ++st) {
      Eigen::Index a;
      s.q.row(st).maxCoeff(&a);
      s.policy[static_cast<std::size_t>(st)] = static_cast<int>(a);
    }
    s.converged = true;
    return s;
  }
};

Module fake_module(std::vector<double> centers, int id = 1) {
  Module m;
  m.id = id;
  m.encoder = std::make_shared<FakeEncoder>();
  m.clusterer = std::make_shared<FakeClusterer>(std::move(centers));
  return m;
}

std::vector<Eigen::VectorXf> window_of(const std::vector<float>& values) {
  std::vector<Eigen::VectorXf> w;
  for (float v : values) w.push_back(Eigen::VectorXf::Constant(3, v));
  return w;
}

using skillab::test::TempDir;

// The curiosity settings of a freezing rule without the option and information tests (the modules
// here have no recent options, so only the paper's rule and the level guards apply).
CuriositySettings freeze_rule(double delta, std::int64_t min_samples, double min_share,
                              double min_separation, double min_contrast, double max_flip_rate,
                              LevelSource levels) {
  CuriositySettings cs;
  cs.delta = delta;
  cs.min_samples = min_samples;
  cs.min_share = min_share;
  cs.min_separation = min_separation;
  cs.min_contrast = min_contrast;
  cs.max_flip_rate = max_flip_rate;
  cs.levels = levels;
  cs.min_information = 0.0;
  return cs;
}

FreezeCheck may_freeze(const Module& m, const CuriositySettings& cs) {
  return freeze_decision(m, {}, 0, cs, false, false);
}

}  // namespace

// Eq. (5): stay keeps the internal state; switch moves to each other state with probability 1 / (N
// − 1).
TEST(InternalAgent, TransitionsFollowEquationFive) {
  InternalAgent a(3, 0.2, 0.9);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_DOUBLE_EQ(a.transition(i, kStay, j), i == j ? 1.0 : 0.0);
      EXPECT_DOUBLE_EQ(a.transition(i, kSwitch, j), i == j ? 0.0 : 0.5);
    }
  const FiniteMdp m = a.model();
  EXPECT_EQ(m.states, 3);
  EXPECT_EQ(m.actions, 2);
  for (int s = 0; s < 3; ++s)
    for (int act = 0; act < 2; ++act) {
      double row = 0;
      for (int s2 = 0; s2 < 3; ++s2) row += m.p(s, act, s2);
      EXPECT_DOUBLE_EQ(row, 1.0);
    }
}

// With a single option, switching has nowhere to go: both actions keep the state.
TEST(InternalAgent, OneStateSwitchStays) {
  InternalAgent a(1, 0.2, 0.9);
  EXPECT_DOUBLE_EQ(a.transition(0, kSwitch, 0), 1.0);
  Rng rng(1);
  EXPECT_EQ(a.next_state(0, kSwitch, rng), 0);
}

// A switch never stays and reaches the other states uniformly.
TEST(InternalAgent, SwitchSamplesOtherStatesUniformly) {
  InternalAgent a(4, 0.2, 0.9);
  Rng rng(7);
  std::vector<int> count(4, 0);
  for (int i = 0; i < 30000; ++i) ++count[static_cast<std::size_t>(a.next_state(1, kSwitch, rng))];
  EXPECT_EQ(count[1], 0);
  for (int s : {0, 2, 3}) EXPECT_NEAR(count[static_cast<std::size_t>(s)] / 30000.0, 1.0 / 3, 0.015);
}

// R^I ← (1 − η) R^I + η · reward, and the MDP reward is R(s, a) = Σ_s' P(s' | s, a) R^I(s', s, a).
TEST(InternalAgent, RewardUpdateAndModelReward) {
  const double eta = 0.25;
  InternalAgent a(3, eta, 0.9);
  a.update_reward(0, kStay, 0, 2.0);
  EXPECT_DOUBLE_EQ(a.reward(0, kStay, 0), 0.5);
  a.update_reward(0, kStay, 0, 4.0);
  EXPECT_DOUBLE_EQ(a.reward(0, kStay, 0), 0.75 * 0.5 + 0.25 * 4.0);
  a.update_reward(0, kSwitch, 1, 8.0);   // 2.0
  a.update_reward(0, kSwitch, 2, -4.0);  // -1.0
  const FiniteMdp m = a.model();
  EXPECT_DOUBLE_EQ(m.r(0, kStay), 1.375);
  EXPECT_DOUBLE_EQ(m.r(0, kSwitch), 0.5 * 2.0 + 0.5 * -1.0);
  EXPECT_DOUBLE_EQ(m.r(1, kStay), 0.0);
}

// The internal policy stays on the state whose stream pays and switches away from one that does
// not.
TEST(InternalAgent, PolicyPrefersTheRewardingStream) {
  InternalAgent a(2, 0.5, 0.9);
  for (int i = 0; i < 10; ++i) {
    a.update_reward(0, kStay, 0, 1.0);   // staying on stream 0 pays
    a.update_reward(1, kStay, 1, -1.0);  // staying on stream 1 costs
    a.update_reward(1, kSwitch, 0, 1.0);
  }
  TestValueIteration vi;
  a.solve(vi);
  EXPECT_EQ(a.policy()[0], kStay);
  EXPECT_EQ(a.policy()[1], kSwitch);
  // ε = 0: greedy; ε = 1: both actions.
  Rng rng(3);
  EXPECT_EQ(a.choose(1, 0.0, rng), kSwitch);
  int stays = 0;
  for (int i = 0; i < 2000; ++i) stays += a.choose(1, 1.0, rng) == kStay;
  EXPECT_NEAR(stays / 2000.0, 0.5, 0.05);
}

// A state added later starts with R^I = 0 and keeps the old states' rewards.
TEST(InternalAgent, AddStateKeepsRewards) {
  InternalAgent a(2, 0.5, 0.9);
  a.update_reward(1, kSwitch, 0, 2.0);
  a.add_state();
  EXPECT_EQ(a.states(), 3);
  EXPECT_DOUBLE_EQ(a.reward(1, kSwitch, 0), 1.0);
  EXPECT_DOUBLE_EQ(a.reward(2, kStay, 2), 0.0);
  EXPECT_DOUBLE_EQ(a.transition(0, kSwitch, 2), 0.5);
}

// Gating: the frozen module with the lowest mean error below δ takes the window; none when all are
// above.
TEST(Gating, LowestErrorBelowDeltaTakesTheWindow) {
  Module a = fake_module({-1.0, 1.0}, 1);
  Module b = fake_module({5.0}, 2);
  std::vector<const Module*> frozen{&a, &b};
  std::vector<std::vector<Eigen::VectorXd>> outs;
  // Values near ±1: module a explains them (mean error 0.1).
  GateResult g = gate_window(frozen, window_of({0.9f, 1.1f, -0.9f, -1.1f}), 0.3, &outs);
  EXPECT_EQ(g.module, 0);
  EXPECT_NEAR(g.mean_errors[0], 0.1, 1e-6);
  EXPECT_NEAR(g.mean_errors[1], (4.1 + 3.9 + 5.9 + 6.1) / 4, 1e-5);
  ASSERT_EQ(outs.size(), 2u);
  EXPECT_EQ(outs[0].size(), 4u);
  // Values near 5: module b.
  g = gate_window(frozen, window_of({5.1f, 4.9f}), 0.3);
  EXPECT_EQ(g.module, 1);
  // Values in between: nobody (mean error 2.0 > δ).
  g = gate_window(frozen, window_of({3.0f, 3.0f}), 0.3);
  EXPECT_EQ(g.module, -1);
  EXPECT_NEAR(g.lowest_error, 2.0, 1e-6);  // the nearer centre is 2 away, gated or not
  // No frozen modules: never gated.
  EXPECT_EQ(gate_window({}, window_of({1.0f}), 0.3).module, -1);
  EXPECT_TRUE(std::isnan(gate_window({}, window_of({1.0f}), 0.3).lowest_error));
}

// A trained window's reward is the window-summed decrease of ξ (ξ before − ξ after); the
// bookkeeping counts samples, breaks the time difference only where told, and smooths ξ.
TEST(Training, RewardIsTheDecreaseOfTheError) {
  Module m = fake_module({0.0});
  auto* clu = static_cast<FakeClusterer*>(m.clusterer.get());
  auto* enc = static_cast<FakeEncoder*>(m.encoder.get());
  clu->total_ = 2.0;
  TrainResult t = train_window(m, window_of({1.5f, 1.0f, 0.5f}), false, 0.5, 100);
  EXPECT_DOUBLE_EQ(t.error_before, 2.0);
  EXPECT_DOUBLE_EQ(t.error_after, 0.5);
  EXPECT_DOUBLE_EQ(t.reward, 1.5);
  EXPECT_EQ(m.trained, 3);
  EXPECT_EQ(enc->updates, 3);
  EXPECT_EQ(enc->breaks, 1);  // only the first sample of a non-continuing window
  // Smoothing: starts at the first ξ (1.5), then 0.5 · prev + 0.5 · ξ.
  EXPECT_DOUBLE_EQ(t.smoothed[0], 1.5);
  EXPECT_DOUBLE_EQ(t.smoothed[1], 1.25);
  EXPECT_DOUBLE_EQ(t.smoothed[2], 0.875);
  t = train_window(m, window_of({1.0f}), true, 0.5, 2);
  EXPECT_DOUBLE_EQ(t.reward, -0.5);  // the error rose
  EXPECT_EQ(enc->breaks, 1);
  EXPECT_EQ(m.recent.size(), 2u);  // capacity
}

// Freezing needs a low smoothed error, enough samples and two occupied, separated clusters; a
// module whose output sits in one cluster (it learned nothing) is never frozen.
TEST(Freezing, RequiresTwoClusterStructure) {
  const CuriositySettings rule = freeze_rule(0.3, 100, 0.05, 1.0, 0.0, 1.0, LevelSource::Clusters);
  Module m = fake_module({-1.0, 1.0});
  // Constant output at +1: error 0, but one cluster only.
  std::vector<float> ones(200, 1.0f);
  train_window(m, window_of(ones), false, 0.1, 1000);
  FreezeCheck c = may_freeze(m, rule);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.reason.find("too few"), std::string::npos) << c.reason;
  // 70 % at +1, 30 % at −1: two clusters, 2 apart.
  Module m2 = fake_module({-1.0, 1.0});
  std::vector<float> mix;
  for (int i = 0; i < 200; ++i) mix.push_back(i % 10 < 7 ? 1.0f : -1.0f);
  train_window(m2, window_of(mix), false, 0.1, 1000);
  c = may_freeze(m2, rule);
  EXPECT_TRUE(c.ok) << c.reason;
  EXPECT_EQ(m2.clusterer->centers()[static_cast<std::size_t>(c.low)](0), -1.0);
  EXPECT_NEAR(c.low_share, 0.3, 1e-9);
  EXPECT_NEAR(c.high_share, 0.7, 1e-9);
  EXPECT_NEAR(c.separation, 2.0, 1e-12);
  // The same stream with too few samples.
  CuriositySettings strict = rule;
  strict.min_samples = 1000;
  EXPECT_FALSE(may_freeze(m2, strict).ok);
  // Centres too close.
  CuriositySettings far = rule;
  far.min_separation = 3.0;
  EXPECT_FALSE(may_freeze(m2, far).ok);
  // Outputs that switch cluster at every step are not a slow feature (flip rate 1).
  Module fast = fake_module({-1.0, 1.0});
  std::vector<float> alternating;
  for (int i = 0; i < 200; ++i) alternating.push_back(i % 2 ? 1.0f : -1.0f);
  train_window(fast, window_of(alternating), false, 0.1, 1000);
  CuriositySettings slow = rule;
  slow.max_flip_rate = 0.05;
  c = may_freeze(fast, slow);
  EXPECT_FALSE(c.ok);
  EXPECT_NEAR(c.flip_rate, 1.0, 1e-12);
  EXPECT_TRUE(may_freeze(m2, rule).ok);
  // Error above δ.
  Module m3 = fake_module({-1.0, 1.0});
  std::vector<float> noisy;
  for (int i = 0; i < 200; ++i) noisy.push_back(i % 2 ? 0.5f : -0.5f);
  train_window(m3, window_of(noisy), false, 0.1, 1000);
  EXPECT_FALSE(may_freeze(m3, rule).ok);
}

// The two-group split of a hand-computed stream: Otsu's threshold falls in the widest gap, the
// means are the groups' means, and the structure around them counts shares, separation, spread
// and flips.
TEST(Freezing, SplitTwoGroupsHandComputed) {
  std::deque<Eigen::VectorXd> recent;
  for (double v : {0.0, 0.0, 0.0, 1.0, 1.0, 10.0, 10.0, 10.0, 11.0})
    recent.push_back(Eigen::VectorXd::Constant(1, v));
  Eigen::VectorXd low, high;
  ASSERT_TRUE(split_two_groups(recent, low, high));
  EXPECT_DOUBLE_EQ(low(0), 0.4);
  EXPECT_DOUBLE_EQ(high(0), 10.25);
  const FreezeCheck c = level_structure(recent, low, high);
  EXPECT_NEAR(c.low_share, 5.0 / 9, 1e-12);
  EXPECT_NEAR(c.separation, 9.85, 1e-12);
  // Mean distance to the own group's mean: (3 * 0.4 + 2 * 0.6 + 3 * 0.25 + 0.75) / 9.
  EXPECT_NEAR(c.spread, (1.2 + 1.2 + 0.75 + 0.75) / 9, 1e-12);
  EXPECT_NEAR(c.flip_rate, 1.0 / 8, 1e-12);
  // A constant stream does not split.
  std::deque<Eigen::VectorXd> flat(5, Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_FALSE(split_two_groups(flat, low, high));
  // In two dimensions the split runs along the principal axis: two blobs on the diagonal.
  std::deque<Eigen::VectorXd> diag;
  for (int i = 0; i < 20; ++i) {
    const double e = (i % 3 - 1) * 0.1;
    const double c0 = i < 12 ? -2.0 : 3.0;
    diag.push_back((Eigen::VectorXd(2) << c0 + e, c0 - e).finished());
  }
  ASSERT_TRUE(split_two_groups(diag, low, high));
  EXPECT_NEAR(low(0), -2.0, 0.05);
  EXPECT_NEAR(high(1), 3.0, 0.05);
}

// Levels from the split do not depend on where the clusterer's prototypes sit: with two of three
// prototypes on top of each other in the upper mode and the third in the lower mode's tail, the
// cluster-based levels are the two duplicates (and the module cannot freeze) while the split
// finds both modes (and it can).
TEST(Freezing, SplitLevelsIgnoreStalePrototypes) {
  const CuriositySettings rule = freeze_rule(0.3, 100, 0.1, 1.0, 0.0, 1.0, LevelSource::Split);
  // Lower mode around -1 (20 %), upper around +1.1 (80 %), each a few steps wide, slow.
  std::vector<float> stream;
  for (int i = 0; i < 300; ++i) {
    const bool upper = (i / 30) % 10 >= 2;
    stream.push_back(static_cast<float>((upper ? 1.1 : -1.0) + 0.05 * ((i % 5) - 2)));
  }
  Module m = fake_module({-1.0, 1.1, 1.09});
  train_window(m, window_of(stream), false, 0.1, 300);
  Eigen::VectorXd low, high;
  const FreezeCheck split = feature_levels(m, LevelSource::Split, low, high);
  ASSERT_TRUE(split.ok) << split.reason;
  EXPECT_NEAR(low(0), -1.0, 0.01);
  EXPECT_NEAR(high(0), 1.1, 0.01);
  EXPECT_NEAR(split.low_share, 0.2, 1e-9);
  Module stale = fake_module({-2.5, 1.1, 1.09});
  train_window(stale, window_of(stream), false, 0.1, 300);
  const FreezeCheck clusters = feature_levels(stale, LevelSource::Clusters, low, high);
  ASSERT_TRUE(clusters.ok);
  EXPECT_NEAR(low(0), 1.09, 1e-9);  // the duplicates hold 32 % and 48 %: the "two main clusters"
  EXPECT_LT(clusters.separation, 0.05);
  EXPECT_TRUE(feature_levels(stale, LevelSource::Split, low, high).ok);
  EXPECT_NEAR(low(0), -1.0, 0.01);
  EXPECT_TRUE(may_freeze(stale, rule).ok) << may_freeze(stale, rule).reason;
  CuriositySettings by_clusters = rule;
  by_clusters.levels = LevelSource::Clusters;
  EXPECT_FALSE(may_freeze(stale, by_clusters).ok);
}

// Absolute learning progress, hand-computed: the newer half's mean error against the older half's,
// in either direction, and nothing until both halves are full.
TEST(Training, AbsoluteProgressOfAStream) {
  EXPECT_EQ(absolute_progress({1.0, 0.8, 0.6}, 2), 0.0);                // 3 of 4 windows
  EXPECT_NEAR(absolute_progress({1.0, 0.8, 0.6, 0.4}, 2), 0.4, 1e-12);  // (0.9 - 0.5)
  EXPECT_NEAR(absolute_progress({0.4, 0.6, 0.8, 1.0}, 2), 0.4, 1e-12);  // forgetting counts too
  EXPECT_NEAR(absolute_progress({9.0, 0.5, 0.5, 0.5, 0.5}, 2), 0.0, 1e-12);  // the latest 4 only
}

// The quantizer: sign of y[0], or the nearer of the two main cluster centres.
TEST(Quantizer, SignAndThreshold) {
  Quantizer s;
  s.kind = Quantizer::Kind::Sign;
  EXPECT_EQ(s.state(Eigen::VectorXd::Constant(1, 0.2)), 1);
  EXPECT_EQ(s.state(Eigen::VectorXd::Constant(1, -0.2)), 0);
  Quantizer t;
  t.kind = Quantizer::Kind::Threshold;
  t.low = Eigen::VectorXd::Constant(1, -0.5);
  t.high = Eigen::VectorXd::Constant(1, 2.5);  // threshold at 1.0
  EXPECT_EQ(t.state(Eigen::VectorXd::Constant(1, 0.9)), 0);
  EXPECT_EQ(t.state(Eigen::VectorXd::Constant(1, 1.1)), 1);
  // Hysteresis 0.5: from state 0 the output must pass 1.75 (halfway from the midpoint to the high
  // centre) to switch; from state 1, fall below 0.25.
  t.hysteresis = 0.5;
  EXPECT_EQ(t.state(Eigen::VectorXd::Constant(1, 1.5), 0), 0);
  EXPECT_EQ(t.state(Eigen::VectorXd::Constant(1, 1.8), 0), 1);
  EXPECT_EQ(t.state(Eigen::VectorXd::Constant(1, 0.5), 1), 1);
  EXPECT_EQ(t.state(Eigen::VectorXd::Constant(1, 0.2), 1), 0);
  EXPECT_EQ(t.state(Eigen::VectorXd::Constant(1, 1.1), -1), 1);
}

// Two-means refinement moves anchors sitting in the tails to the means of the two groups of outputs
// (hand-computed: {-2, -1, 0} and {3, 4, 5} from anchors -10 and 12 give -1 and 4); an anchor
// nearer to no output stays where it is.
TEST(Quantizer, TwoMeansMovesTheAnchorsToTheGroupMeans) {
  std::deque<Eigen::VectorXd> recent;
  for (double v : {-2.0, 3.0, -1.0, 4.0, 0.0, 5.0})
    recent.push_back(Eigen::VectorXd::Constant(1, v));
  Eigen::VectorXd low = Eigen::VectorXd::Constant(1, -10.0);
  Eigen::VectorXd high = Eigen::VectorXd::Constant(1, 12.0);
  refine_two_means(recent, low, high);
  EXPECT_DOUBLE_EQ(low(0), -1.0);
  EXPECT_DOUBLE_EQ(high(0), 4.0);
  // One round moves the low anchor from -10 to the mean of all six (1.5) only if every output is
  // nearer to it; with the high anchor at 100 that happens, and the high anchor stays at 100 —
  // then the second round splits nothing new (every output is still nearer to 1.5).
  low = Eigen::VectorXd::Constant(1, -10.0);
  high = Eigen::VectorXd::Constant(1, 100.0);
  refine_two_means(recent, low, high);
  EXPECT_DOUBLE_EQ(low(0), 1.5);
  EXPECT_DOUBLE_EQ(high(0), 100.0);
}

// The skill MDP of a hand-computed case: a 2 x 1 grid, feature states by sign; counts become P, eq.
// (6) rewards average per (s, a), unvisited pairs have empty rows.
TEST(SkillModel, HandComputedCase) {
  AugmentedSpace sp{2, 1, 1};  // the cell alone (no hand state)
  Quantizer q;
  q.kind = Quantizer::Kind::Sign;
  SkillModel model(sp, q, SkillReward::Raw);
  SkillModel quantized(sp, q, SkillReward::Quantized);
  auto y = [](double v) { return Eigen::VectorXd::Constant(1, v); };
  // From cell 0 (feature −) east: twice to cell 1 with the feature stepping to + (reward 2), once
  // to cell 1 staying − (reward 0.2).
  model.add({{0, 0}, Action::East, {1, 0}, y(-1.0), y(1.0)});
  model.add({{0, 0}, Action::East, {1, 0}, y(-1.0), y(1.0)});
  model.add({{0, 0}, Action::East, {1, 0}, y(-1.0), y(-0.8)});
  // From cell 1 (feature +) west, back to cell 0, feature stays + (reward 0).
  model.add({{1, 0}, Action::West, {0, 0}, y(1.0), y(1.0)});
  quantized.add({{0, 0}, Action::East, {1, 0}, y(-1.0), y(1.0)});
  quantized.add({{0, 0}, Action::East, {1, 0}, y(-1.0), y(-0.8)});
  const FiniteMdp m = model.mdp(0.9);
  ASSERT_EQ(m.states, 4);
  ASSERT_EQ(m.actions, kNumActions);
  const int s0m = sp.index({0, 0}, 0), s1m = sp.index({1, 0}, 0), s1p = sp.index({1, 0}, 1),
            s0p = sp.index({0, 0}, 1);
  EXPECT_EQ(s0m, 0);
  EXPECT_EQ(s1p, 3);
  const int east = static_cast<int>(Action::East), west = static_cast<int>(Action::West);
  EXPECT_NEAR(m.p(s0m, east, s1p), 2.0 / 3, 1e-12);
  EXPECT_NEAR(m.p(s0m, east, s1m), 1.0 / 3, 1e-12);
  EXPECT_NEAR(m.r(s0m, east), (2.0 + 2.0 + 0.2) / 3, 1e-12);
  EXPECT_NEAR(m.p(s1p, west, s0p), 1.0, 1e-12);
  EXPECT_NEAR(m.r(s1p, west), 0.0, 1e-12);
  double row = 0;
  for (int s2 = 0; s2 < 4; ++s2) row += m.p(s0m, west, s2);
  EXPECT_EQ(row, 0.0);  // unvisited
  EXPECT_EQ(model.visits(s0m, east), 3);
  // On the quantized output (−1 / +1) a feature-state change earns 2, anything else 0.
  EXPECT_NEAR(quantized.mdp(0.9).r(s0m, east), (2.0 + 0.0) / 2, 1e-12);
  EXPECT_EQ(model.samples(), 4);
}

// The skill's policy walks to the bottleneck: on a 5 x 1 corridor where only stepping east out of
// cell 3 changes the feature, the policy in every feature-0 cell west of it is East.
TEST(SkillModel, PolicyWalksToTheBottleneck) {
  AugmentedSpace sp{5, 1, 1};
  Quantizer q;
  q.kind = Quantizer::Kind::Sign;
  SkillModel model(sp, q);
  auto y = [](double v) { return Eigen::VectorXd::Constant(1, v); };
  for (int rep = 0; rep < 5; ++rep)
    for (int x = 0; x < 5; ++x)
      for (int a = 0; a < kNumActions; ++a) {
        GridCell to = neighbour({x, 0}, static_cast<Action>(a));
        if (to.x < 0 || to.x >= 5 || to.y != 0) to = {x, 0};
        const bool event = x == 3 && to.x == 4;
        model.add({{x, 0}, static_cast<Action>(a), to, y(-1.0), y(event ? 1.0 : -1.0)});
      }
  TestValueIteration vi;
  const Skill k = build_skill(model, vi, 0.9, std::vector<char>(5, 1), 30);
  for (int x = 0; x <= 3; ++x) EXPECT_EQ(k.act({x, 0}, 0), Action::East) << "cell " << x;
  EXPECT_EQ(k.initiation.size(), 10u);
  EXPECT_TRUE(k.terminates(0, 1, 1));
  EXPECT_FALSE(k.terminates(0, 0, 29));
  EXPECT_TRUE(k.terminates(0, 0, 30));
}

// The hand command in the state: index layout feature state, then hand, then cell; a space with
// one hand state maps a closed hand to the open one.
TEST(SkillModel, HandStateIndexLayout) {
  const AugmentedSpace sp{3, 2};
  EXPECT_EQ(sp.hands, 2);
  EXPECT_EQ(sp.states(), 24);
  EXPECT_EQ(sp.index({2, 1}, false, 0), 5);
  EXPECT_EQ(sp.index({2, 1}, true, 0), 11);
  EXPECT_EQ(sp.index({2, 1}, true, 1), 23);
  for (int s = 0; s < sp.states(); ++s)
    EXPECT_EQ(sp.index(sp.cell(s), sp.hand_closed(s), sp.feature_state(s)), s);
  const AugmentedSpace one{3, 2, 1};
  EXPECT_EQ(one.states(), 12);
  EXPECT_EQ(one.index({2, 1}, true, 1), one.index({2, 1}, false, 1));
  EXPECT_FALSE(one.hand_closed(one.index({2, 1}, true, 1)));
}

// With the hand's motion (3 hand states) a closed hand that moved since it closed is a third block
// of cells: open 0-5, closed 6-11, closed and moved 12-17 per feature state; "moved" means nothing
// for an open hand or a space with fewer hand states.
TEST(SkillModel, HandMotionIndexLayout) {
  const AugmentedSpace sp{3, 2, 3};
  EXPECT_EQ(sp.states(), 36);
  EXPECT_EQ(sp.index({2, 1}, false, 0, true), 5);
  EXPECT_EQ(sp.index({2, 1}, true, 0, false), 11);
  EXPECT_EQ(sp.index({2, 1}, true, 0, true), 17);
  EXPECT_EQ(sp.index({2, 1}, true, 1, true), 35);
  for (int s = 0; s < sp.states(); ++s)
    EXPECT_EQ(sp.index(sp.cell(s), sp.hand_closed(s), sp.feature_state(s), sp.hand_moved(s)), s);
  const AugmentedSpace two{3, 2, 2};
  EXPECT_EQ(two.index({2, 1}, true, 0, true), two.index({2, 1}, true, 0, false));
  EXPECT_FALSE(two.hand_moved(two.index({2, 1}, true, 0, true)));
}

// "Close, then push": on a 5 x 1 corridor where only a closed hand moving east out of cell 3
// changes the feature, a skill with the hand in its state reaches the change from every open- and
// closed-hand start (rolled out in the corridor's exact dynamics within 5 steps); without the hand
// in its state the same samples give a skill that fails from the open starts.
TEST(SkillModel, HandInTheStateLearnsCloseThenPush) {
  Quantizer q;
  q.kind = Quantizer::Kind::Sign;
  auto y = [](double v) { return Eigen::VectorXd::Constant(1, v); };
  auto step = [](GridCell c, bool closed, Action a, GridCell& to, bool& closed_to) {
    to = neighbour(c, a);
    if (to.x < 0 || to.x >= 5 || to.y != 0) to = c;
    closed_to = a == Action::HandClose ? true : a == Action::HandOpen ? false : closed;
    return closed && c.x == 3 && to.x == 4;  // the event
  };
  auto build = [&](int hands) {
    SkillModel model(AugmentedSpace{5, 1, hands}, q);
    for (int rep = 0; rep < 5; ++rep)
      for (int x = 0; x < 5; ++x)
        for (int h = 0; h < 2; ++h)
          for (int a = 0; a < kNumActions; ++a) {
            GridCell to;
            bool closed_to = false;
            const bool event = step({x, 0}, h == 1, static_cast<Action>(a), to, closed_to);
            Transition t{{x, 0}, static_cast<Action>(a), to, y(-1.0), y(event ? 1.0 : -1.0)};
            t.hand_from = h == 1;
            t.hand_to = closed_to;
            model.add(t);
          }
    TestValueIteration vi;
    return build_skill(model, vi, 0.9, std::vector<char>(5, 1), 30);
  };
  auto reaches = [&](const Skill& k, GridCell c, bool closed) {
    for (int t = 0; t < 5; ++t) {
      GridCell to;
      bool closed_to = false;
      if (step(c, closed, k.act(c, closed, 0), to, closed_to)) return true;
      c = to;
      closed = closed_to;
    }
    return false;
  };
  const Skill with_hand = build(2);
  const Skill without = build(1);
  EXPECT_EQ(with_hand.initiation.size(), 20u);
  int open_without = 0;
  for (int x = 0; x <= 3; ++x) {
    EXPECT_TRUE(reaches(with_hand, {x, 0}, false)) << "open start in cell " << x;
    EXPECT_TRUE(reaches(with_hand, {x, 0}, true)) << "closed start in cell " << x;
    EXPECT_EQ(with_hand.act({x, 0}, true, 0), Action::East) << "closed, cell " << x;
    open_without += reaches(without, {x, 0}, false);
  }
  EXPECT_EQ(with_hand.act({3, 0}, false, 0), Action::HandClose);
  EXPECT_LT(open_without, 4);
}

// Persistence: on a chained stream whose feature blips to + for two steps and later steps to + for
// good, a persistence of 3 labels only the lasting step as a change (at the transition where it
// starts), and the causal tracker confirms it 3 steps later; with persistence 1 the blip counts
// too.
TEST(SkillModel, PersistenceIgnoresBlips) {
  AugmentedSpace sp{8, 1};
  Quantizer q;
  q.kind = Quantizer::Kind::Sign;
  const std::vector<double> ys = {-1, -1, 1, 1, -1, -1, 1, 1, 1, 1};  // outputs at cells 0..9
  auto y = [](double v) { return Eigen::VectorXd::Constant(1, v); };
  auto fill = [&](SkillModel& m) {
    // Transitions i -> i + 1 along a corridor (cells clamp to 0..7 so every step is inside).
    for (std::size_t i = 0; i + 1 < ys.size(); ++i)
      m.add({{static_cast<int>(std::min<std::size_t>(i, 7)), 0},
             Action::East,
             {static_cast<int>(std::min<std::size_t>(i + 1, 7)), 0},
             y(ys[i]),
             y(ys[i + 1]),
             i > 0});
    m.finish();
  };
  SkillModel slow(sp, q, SkillReward::Quantized, 3), quick(sp, q, SkillReward::Quantized, 1);
  fill(slow);
  fill(quick);
  const int east = static_cast<int>(Action::East);
  // Persistence 3: the blip at transitions 1->2, 2->3 stays in state 0; transition 5->6 changes.
  EXPECT_EQ(slow.mean_reward(sp.index({1, 0}, 0), east), 0.0);
  EXPECT_EQ(slow.visits(sp.index({2, 0}, 0), east), 1);
  EXPECT_EQ(slow.visits(sp.index({2, 0}, 1), east), 0);
  EXPECT_EQ(slow.mean_reward(sp.index({5, 0}, 0), east), 2.0);
  EXPECT_EQ(slow.visits(sp.index({6, 0}, 1), east), 1);
  EXPECT_EQ(slow.samples(), 9);
  // Persistence 1: the blip is a change up and a change down.
  EXPECT_EQ(quick.mean_reward(sp.index({1, 0}, 0), east), 2.0);
  EXPECT_EQ(quick.mean_reward(sp.index({3, 0}, 1), east), 2.0);
  // The causal tracker: state 0 through the blip; 1 from the third step of the lasting run on.
  FeatureTracker tr(q, 3);
  std::vector<int> states = {tr.reset(y(ys[0]))};
  for (std::size_t i = 1; i < ys.size(); ++i) states.push_back(tr.update(y(ys[i])));
  EXPECT_EQ(states, (std::vector<int>{0, 0, 0, 0, 0, 0, 0, 0, 1, 1}));
}

// A stream cut off before a new state held long enough is no change: finish() decides it; the skill
// keeps the model's persistence.
TEST(SkillModel, PersistenceRunCutShortIsNoChange) {
  AugmentedSpace sp{3, 1};
  Quantizer q;
  q.kind = Quantizer::Kind::Sign;
  auto y = [](double v) { return Eigen::VectorXd::Constant(1, v); };
  SkillModel m(sp, q, SkillReward::Quantized, 5);
  m.add({{0, 0}, Action::East, {1, 0}, y(-1), y(1)});
  m.add({{1, 0}, Action::East, {2, 0}, y(1), y(1), true});
  EXPECT_THROW(m.mdp(0.9), std::logic_error);
  m.finish();
  EXPECT_EQ(m.mean_reward(sp.index({0, 0}, 0), static_cast<int>(Action::East)), 0.0);
  EXPECT_EQ(m.visits(sp.index({1, 0}, 0), static_cast<int>(Action::East)), 1);
  // The skill built on the model confirms changes with the model's persistence.
  TestValueIteration vi;
  EXPECT_EQ(build_skill(m, vi, 0.9, std::vector<char>(3, 1), 30).persistence, 5);
}

// Label matching: agreement with the best sign, chance = majority share, pose-only = majority per
// cell.
TEST(Evaluation, AgreementAndBaselines) {
  std::vector<EvalStep> steps;
  // 10 steps; label 0 (cup_toppled) true on steps 6..9; the feature is the inverted label except on
  // step 0.
  for (int i = 0; i < 10; ++i) {
    EvalStep s;
    s.labels[0] = i >= 6;
    s.feature_state = i >= 6 ? 0 : 1;
    if (i == 0) s.feature_state = 0;
    s.cell = i < 5 ? 0 : 1;    // cell 0: all false; cell 1: 1 false, 4 true
    s.labels[2] = i % 2 == 0;  // hand_closed alternates
    s.hand_closed = i == 5;    // the hand command: closed only on step 5 (cell 1, label false)
    steps.push_back(s);
  }
  const LabelMatch m = match_label(steps, 2, 0.005);
  EXPECT_EQ(m.name(), "cup_toppled");
  EXPECT_TRUE(m.score.inverted);
  EXPECT_DOUBLE_EQ(m.score.agreement, 0.9);
  EXPECT_DOUBLE_EQ(m.score.chance, 0.6);
  EXPECT_DOUBLE_EQ(m.score.pose_only, 0.9);  // cell 0 → false (5/5), cell 1 → true (4/5)
  // Cell and hand: (1, closed) holds step 5 alone (false), (1, open) the four true steps: 10/10.
  EXPECT_DOUBLE_EQ(m.score.pose_hand, 1.0);
  // Labels that never vary (cup_grasped, interactor_active) are not candidates.
  EXPECT_DOUBLE_EQ(m.all[1].chance, 1.0);
}

// A biased-explore option around `center` with Chebyshev `radius`.
static OptionSpec biased(GridCell center, int radius) {
  OptionSpec o;
  o.kind = OptionKind::BiasedExplore;
  o.center = center;
  o.radius = radius;
  return o;
}

// Biased explore stays in its region and walks there first; random walk uses all six actions.
TEST(Options, BiasedExploreStaysInItsRegion) {
  OptionSpec o = biased({2, 2}, 1);
  Rng rng(5);
  GridCell c{2, 2};
  for (int i = 0; i < 2000; ++i) {
    const Action a = option_action(o, c, 10, 5, rng);
    GridCell to = neighbour(c, a);
    if (to.x < 0 || to.y < 0 || to.x >= 10 || to.y >= 5) to = c;
    ASSERT_TRUE(o.in_region(to));
    c = to;
  }
  const GridCell s = option_start(o, {9, 4}, 10, 5, rng);
  EXPECT_TRUE(o.in_region(s));
  GridCell w{9, 4};
  for (Action a : path_between(w, s)) w = neighbour(w, a);
  EXPECT_EQ(w, s);
  OptionSpec rw;
  std::vector<int> count(kNumActions, 0);
  for (int i = 0; i < 6000; ++i)
    ++count[static_cast<std::size_t>(option_action(rw, {5, 2}, 10, 5, rng))];
  for (int n : count) EXPECT_NEAR(n / 6000.0, 1.0 / 6, 0.02);
  const std::vector<char> cells = option_cells(o, 10, 5);
  EXPECT_EQ(std::count(cells.begin(), cells.end(), 1), 9);
}

// A biased option's approach opens the hand first (approach_hand: open, the default), then walks
// into its region; with approach_hand: keep it only walks; inside the region there is no approach.
TEST(Options, ApproachOpensTheHandThenWalksIn) {
  OptionSpec o = biased({2, 2}, 0);
  Rng rng(3);
  const std::vector<Action> open = approach_actions(o, {5, 4}, 10, 5, rng);
  const std::vector<Action> want{Action::HandOpen, Action::West,  Action::West,
                                 Action::West,     Action::South, Action::South};
  EXPECT_EQ(open, want);
  o.approach_hand_open = false;
  const std::vector<Action> keep = approach_actions(o, {5, 4}, 10, 5, rng);
  EXPECT_EQ(keep, std::vector<Action>(want.begin() + 1, want.end()));
  EXPECT_TRUE(approach_actions(o, {2, 2}, 10, 5, rng).empty());
  OptionSpec rw;
  EXPECT_TRUE(approach_actions(rw, {5, 4}, 10, 5, rng).empty());
}

// hand_rule: carry. A hand closed away from the centre only works its hand (no move); one closed in
// the centre moves but opens only back in the centre; an open hand draws from all allowed actions.
TEST(Options, CarryRuleHoldsStillOrCarriesBack) {
  OptionSpec o = biased({2, 2}, 1);
  o.carry = true;
  Rng rng(11);
  auto draw = [&](GridCell cell, const HandCommand& h) {
    std::vector<int> n(kNumActions, 0);
    for (int i = 0; i < 3000; ++i)
      ++n[static_cast<std::size_t>(option_action(o, cell, 10, 5, rng, &h))];
    return n;
  };
  const auto still = draw({1, 1}, HandCommand{true, {1, 1}});
  for (int a = 0; a < 4; ++a) EXPECT_EQ(still[static_cast<std::size_t>(a)], 0);
  EXPECT_GT(still[4], 1300);
  EXPECT_GT(still[5], 1300);
  const auto away = draw({1, 2}, HandCommand{true, {2, 2}});
  EXPECT_EQ(away[5], 0);
  EXPECT_EQ(away[3], 0);  // west of (1, 2) leaves the region
  for (int a : {0, 1, 2, 4}) EXPECT_GT(away[static_cast<std::size_t>(a)], 600);
  const auto home = draw({2, 2}, HandCommand{true, {2, 2}});
  for (int a = 0; a < kNumActions; ++a) EXPECT_GT(home[static_cast<std::size_t>(a)], 350);
  const auto open = draw({1, 1}, HandCommand{false, {-1, -1}});
  EXPECT_GT(open[0] + open[1], 1000);  // north and east stay in the region
  EXPECT_EQ(open[2] + open[3], 0);
  // Without the rule the closed hand moves as before.
  o.carry = false;
  const auto free = draw({1, 1}, HandCommand{true, {1, 1}});
  EXPECT_GT(free[0], 600);
}

// Action weights: the frequencies of the chosen actions follow the weights (hand-open at a tenth of
// the others: 1 / 51 of the draws), inside a biased option's region only over the allowed actions,
// and a config that gives the wrong count, a negative weight or all zeros is an error.
TEST(Options, ActionWeights) {
  OptionSpec rw;
  rw.action_weights = {1, 1, 1, 1, 1, 0.1};
  Rng rng(9);
  std::vector<int> count(kNumActions, 0);
  const int n = 51000;
  for (int i = 0; i < n; ++i)
    ++count[static_cast<std::size_t>(option_action(rw, {5, 2}, 10, 5, rng))];
  for (int a = 0; a < 5; ++a)
    EXPECT_NEAR(count[static_cast<std::size_t>(a)] / double(n), 10.0 / 51, 0.01);
  EXPECT_NEAR(count[5] / double(n), 1.0 / 51, 0.003);
  // In the corner cell (1, 1) of the region around (2, 2), west and south leave it: of the weights
  // {north 1, east 0, south 5, west 5, close 1, open 0} only north and close remain, equally
  // likely.
  OptionSpec b;
  b.kind = OptionKind::BiasedExplore;
  b.action_weights = {1, 0, 5, 5, 1, 0};
  std::fill(count.begin(), count.end(), 0);
  for (int i = 0; i < 4000; ++i)
    ++count[static_cast<std::size_t>(option_action(b, {1, 1}, 10, 5, rng))];
  EXPECT_EQ(count[1] + count[2] + count[3] + count[5], 0);
  EXPECT_NEAR(count[0] / 4000.0, 0.5, 0.03);
  for (const char* bad : {"[1, 1, 1, 1, 1]", "[1, 1, 1, 1, 1, -1]", "[0, 0, 0, 0, 0, 0]"}) {
    const ConfigNode root = ConfigNode::parse(
        std::string("options:\n  - {kind: random_walk, action_weights: ") + bad + "}\n", "t.yaml");
    EXPECT_THROW(read_settings(root), ConfigError) << bad;
  }
}

// Settings: defaults, and unknown keys or bad values are config errors that name the key.
TEST(Settings, DefaultsAndErrors) {
  const ConfigNode root = ConfigNode::parse(
      "options:\n  - {name: rw, kind: random_walk}\n  - {name: near, kind: biased_explore, center: "
      "[3, 1], "
      "radius: 2, after_modules: 1}\n  - {kind: noise}\ncuriosity: {delta: 0.25}\n",
      "test.yaml");
  const PipelineSettings s = read_settings(root);
  ASSERT_EQ(s.options.size(), 3u);
  EXPECT_EQ(s.options[1].center, (GridCell{3, 1}));
  EXPECT_EQ(s.options[1].after_modules, 1);
  EXPECT_EQ(s.options[2].name, "noise");
  EXPECT_EQ(s.options[0].timeout, 20);
  EXPECT_DOUBLE_EQ(s.curiosity.delta, 0.25);
  EXPECT_DOUBLE_EQ(s.curiosity.epsilon_decay, 0.995);
  EXPECT_THROW(read_settings(ConfigNode::parse("curiosity: {delt: 0.3}\n", "t.yaml")), ConfigError);
  EXPECT_THROW(read_settings(ConfigNode::parse("options:\n  - {kind: walk}\n", "t.yaml")),
               ConfigError);
  EXPECT_THROW(read_settings(ConfigNode::parse("curiosity: {eta: 1.5}\n", "t.yaml")), ConfigError);
  try {
    read_settings(ConfigNode::parse("skills:\n  timeot: 3\n", "t.yaml"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("t.yaml:2"), std::string::npos) << e.what();
  }
}

namespace {
// The metadata of a small saved abstraction (quantizer bounds `low` and `high`).
AbstractionMeta sample_meta(double low, double high) {
  AbstractionMeta m;
  m.id = 1;
  m.option = "random_walk";
  m.encoder_plugin = "incsfa";
  m.clusterer_plugin = "roc";
  m.input_dim = 300;
  m.output_dim = 1;
  m.image = ImageSpec{10, 15, 2};
  m.quantizer.low = Eigen::VectorXd::Constant(1, low);
  m.quantizer.high = Eigen::VectorXd::Constant(1, high);
  m.centers = {m.quantizer.low, m.quantizer.high};
  m.samples_until_frozen = 1234;
  return m;
}
}  // namespace

// An abstraction and a skill saved whole load back identically; a corrupted or missing file is a

// Skill 1 of abstraction 1 on the random walk over `space`: every state in the initiation set with
// policy `action`, every (s, a) with reward `reward` and `visits` visits.
Skill uniform_skill(const AbstractionMeta& m, AugmentedSpace space, int action, double reward,
                    std::int64_t visits) {
  Skill k;
  k.id = 1;
  k.abstraction = 1;
  k.option = "random_walk";
  k.space = space;
  k.quantizer = m.quantizer;
  const auto states = static_cast<std::size_t>(space.states());
  k.policy.assign(states, action);
  k.initiation.assign(states, 1);
  k.rewards.assign(states * kNumActions, reward);
  k.visits.assign(states * kNumActions, visits);
  return k;
}

// ConfigError, never a crash.
TEST(Store, RoundTripAndCorruption) {
  TempDir tmp;
  const AbstractionMeta m = sample_meta(-0.6, 1.7);
  const std::string enc = std::string("encoder\0state", 13), clu = "clusterer state";
  save_abstraction(tmp.path / "a", m, enc, clu);
  const StoredAbstraction r = read_abstraction(tmp.path / "a", {});
  EXPECT_EQ(r.meta.option, "random_walk");
  EXPECT_EQ(r.meta.image, m.image);
  EXPECT_EQ(r.meta.quantizer.high(0), 1.7);
  EXPECT_EQ(r.meta.samples_until_frozen, 1234);
  EXPECT_EQ(r.encoder_state, enc);

  Skill k = uniform_skill(m, {10, 5, 1}, 3, 0.25, 2);
  k.q = Eigen::MatrixXd::Constant(100, 6, 1.5);
  save_skill(tmp.path / "run" / "skills" / "skill_1", k, m, enc, clu);
  save_abstraction(tmp.path / "run" / "abstractions" / "abstraction_1", m, enc, clu);
  const StoredSkill rk = read_skill(tmp.path / "run" / "skills" / "skill_1", {});
  EXPECT_EQ(rk.skill.policy, k.policy);
  EXPECT_EQ(rk.skill.act({4, 2}, 1), Action::West);
  EXPECT_DOUBLE_EQ(rk.skill.q(7, 2), 1.5);
  EXPECT_EQ(rk.skill.space.hands, 1);
  // With the hand in the state (200 states) the layout survives the round trip.
  k.id = 2;
  k.space = {10, 5, 2};
  k.policy.assign(200, 3);
  k.policy[static_cast<std::size_t>(k.space.index({4, 2}, true, 1))] = 4;
  k.initiation.assign(200, 1);
  k.rewards.assign(1200, 0.25);
  k.visits.assign(1200, 2);
  k.q = Eigen::MatrixXd::Constant(200, 6, 1.5);
  save_skill(tmp.path / "hands" / "skill_2", k, m, enc, clu);
  const StoredSkill rh = read_skill(tmp.path / "hands" / "skill_2", {});
  EXPECT_EQ(rh.skill.space.hands, 2);
  EXPECT_EQ(rh.skill.act({4, 2}, true, 1), Action::HandClose);
  EXPECT_EQ(rh.skill.act({4, 2}, false, 1), Action::West);
  const LoadedSet set = load_path(tmp.path / "run", {});
  EXPECT_EQ(set.abstractions.size(), 1u);
  EXPECT_EQ(set.skills.size(), 1u);

  EXPECT_THROW(load_path(tmp.path / "nothing", {}), ConfigError);
  EXPECT_THROW(load_path(tmp.path, {}), ConfigError);  // no abstraction in it
  // Flip a byte of the encoder state: the hash check catches it.
  {
    std::fstream f(tmp.path / "a" / "encoder.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(2);
    f.put('X');
  }
  EXPECT_THROW(read_abstraction(tmp.path / "a", {}), ConfigError);
  // Truncated metadata.
  write_file_atomic(tmp.path / "run" / "abstractions" / "abstraction_1" / "abstraction.json",
                    "{\"format\": ");
  EXPECT_THROW(load_path(tmp.path / "run", {}), ConfigError);
  // The message names the file, line and column of the fault.
  try {
    load_path(tmp.path / "run", {});
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("abstraction.json:1:12: "), std::string::npos) << e.what();
  }
}

// A skill.json whose grid size overflows int or whose visit counts are null or beyond int64 (found
// by fuzz_store: undefined behaviour), or whose size does not fit an int, is a ConfigError naming
// the fault.
TEST(Store, OutOfRangeSkillFieldsAreErrors) {
  TempDir tmp;
  const AbstractionMeta m = sample_meta(-0.6, 1.7);
  const Skill k = uniform_skill(m, {2, 1, 1}, 0, 0.0, 1);
  const fs::path dir = tmp.path / "skill";
  save_skill(dir, k, m, "e", "c");
  const json saved = load_json(dir / "skill.json");
  auto error_with = [&](const json& patch) {
    json j = saved;
    j.merge_patch(patch);
    write_file_atomic(dir / "skill.json", dump_json(j));
    try {
      read_skill(dir, {});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_with({{"cols", 65536}, {"rows", 65536}}).find("bad grid size"),
            std::string::npos);
  json visits = saved["visits"];
  visits[0] = nullptr;
  EXPECT_NE(error_with({{"visits", visits}}).find("visit count out of range"), std::string::npos);
  visits[0] = 1e300;
  EXPECT_NE(error_with({{"visits", visits}}).find("visit count out of range"), std::string::npos);
  EXPECT_EQ(error_with({{"visits", saved["visits"]}}), "");
  // A size beyond an int is an error, not a value truncated to 2 (2^32 + 2).
  const std::string e = error_with({{"cols", 4294967298LL}});
  EXPECT_NE(e.find("corrupted field 'cols': 4294967298 is out of range"), std::string::npos) << e;
}

// abstraction.json writes 0.3 as 0.3 and a NaN as null (JSON has no NaN), which reads back as NaN;
// a file from before, with 0.29999999999999999, reads back as the same double.
TEST(Store, NumbersRoundTripAndNaNIsNull) {
  TempDir tmp;
  AbstractionMeta m = sample_meta(0.3, 0.1 + 0.2);
  m.smoothed_error = std::numeric_limits<double>::quiet_NaN();
  save_abstraction(tmp.path / "a", m, "e", "c");
  const fs::path file = tmp.path / "a" / "abstraction.json";
  std::string text = skillab::read_file(file);
  EXPECT_NE(text.find("\"low\": [0.3]"), std::string::npos) << text;
  EXPECT_NE(text.find("\"high\": [0.30000000000000004]"), std::string::npos) << text;
  EXPECT_NE(text.find("\"smoothed_error\": null"), std::string::npos) << text;
  EXPECT_EQ(text.find("NaN"), std::string::npos) << text;
  StoredAbstraction r = read_abstraction(tmp.path / "a", {});
  EXPECT_EQ(r.meta.quantizer.low(0), 0.3);
  EXPECT_EQ(r.meta.quantizer.high(0), 0.1 + 0.2);
  EXPECT_TRUE(std::isnan(r.meta.smoothed_error));
  // The old writer's %.17g text.
  text.replace(text.find("[0.3]"), 5, "[0.29999999999999999]");
  write_file_atomic(file, text);
  r = read_abstraction(tmp.path / "a", {});
  EXPECT_EQ(r.meta.quantizer.low(0), 0.3);
}

// Every field of a saved skill and its abstraction is range-checked as it is read: a timeout
// below 1 or beyond the config's limit, a negative model_samples, a policy entry that is no
// integer, a null reward, a quantizer with null, equal or too few centres, an abstraction id the
// skill does not name are errors naming the file and the field, not silently used.
TEST(Store, OutOfRangeFieldsAreNamedErrors) {
  TempDir tmp;
  const AbstractionMeta m = sample_meta(-0.6, 1.7);
  const Skill k = uniform_skill(m, {2, 1, 1}, 0, 0.0, 1);
  const fs::path dir = tmp.path / "skill";
  save_skill(dir, k, m, "e", "c");
  const json saved = load_json(dir / "skill.json");
  const json saved_abs = load_json(dir / "abstraction" / "abstraction.json");
  auto error_with = [&](const json& patch, const json& abs_patch = json::object()) {
    json j = saved, a = saved_abs;
    j.merge_patch(patch);
    a.merge_patch(abs_patch);
    write_file_atomic(dir / "skill.json", dump_json(j));
    write_file_atomic(dir / "abstraction" / "abstraction.json", dump_json(a));
    try {
      read_skill(dir, {});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ASSERT_EQ(error_with(json::object()), "");
  struct Case {
    json patch, abs_patch;
    const char* expect;
  };
  json policy = saved["policy"], rewards = saved["rewards"];
  json half_policy = policy, null_reward = rewards;
  half_policy[0] = 2.5;
  null_reward[1] = nullptr;
  const std::vector<Case> cases = {
      {{{"timeout", 2147483647}}, json::object(), "skill.json: corrupted field 'timeout'"},
      {{{"timeout", -5}}, json::object(), "field 'timeout': -5 is out of range (must be 1 to"},
      {{{"timeout", 0}}, json::object(), "field 'timeout': 0 is out of range"},
      {{{"model_samples", -1}}, json::object(), "field 'model_samples': -1 is out of range"},
      {{{"policy", half_policy}}, json::object(), "field 'policy': state 0: 2.5 is not an action"},
      {{{"rewards", null_reward}}, json::object(), "field 'rewards': entry 1 is null"},
      {{{"rewards", "none"}}, json::object(), "field 'rewards': not a list"},
      {{{"quantizer", {{"low", {nullptr}}}}}, json::object(), "field 'quantizer.low': value 0"},
      {{{"quantizer", {{"low", {1.7}}}}}, json::object(), "low and high are the same point"},
      {{{"quantizer", {{"low", {1.0, 2.0}}, {"high", {3.0, 4.0}}}}},
       json::object(),
       "the centres have 2 and 2 values; the abstraction has 1 outputs"},
      {{{"abstraction", 2}}, json::object(), "the skill is made on abstraction 2, but its "},
      {json::object(), {{"id", 7}}, "but its abstraction/abstraction.json has id 7"},
      {json::object(),
       {{"quantizer", {{"high", {-0.6}}}}},
       "abstraction.json: corrupted field 'quantizer.low': low and high are the same point"},
      {json::object(), {{"output_dim", 0}}, "corrupted field 'output_dim': 0 is out of range"},
  };
  for (const Case& c : cases) {
    const std::string e = error_with(c.patch, c.abs_patch);
    EXPECT_NE(e.find(c.expect), std::string::npos)
        << c.patch.dump() << c.abs_patch.dump() << " -> '" << e << "'";
  }
  // Both centres empty is the sign rule, as a module that froze without levels saves it.
  EXPECT_EQ(error_with({{"quantizer", {{"low", json::array()}, {"high", json::array()}}}}), "");
}
