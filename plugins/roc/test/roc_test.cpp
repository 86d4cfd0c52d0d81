// Tests of the `roc` clusterer through its shared object: the estimation error on streams that
// switch between stationary clusters, tracking of a drifting cluster, save/load and config
// validation.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#include "plugin_fixture.hpp"
#include "skillab/clusterer.hpp"
#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace {

constexpr double kDelta = 0.3;  // the paper's threshold δ

// dim 0: not initialized (as a clusterer that load() prepares).
std::shared_ptr<skillab::Clusterer> make(const std::string& yaml = "{}", int dim = 1) {
  static skillab::PluginLoader loader;
  const skillab::ConfigNode section = skillab::ConfigNode::parse(yaml, "<test>");
  skillab::PluginArgs args;
  args.config = &section;
  args.section = "clusterer";
  auto c = loader.create<skillab::Clusterer>("roc", args);
  if (dim > 0) c->initialize(dim);
  return c;
}

// Samples of a stream whose segments each come from one stationary cluster (centres[label]).
std::vector<Eigen::VectorXd> segments(const std::vector<Eigen::VectorXd>& centres,
                                      const std::vector<int>& labels, int length, double sigma,
                                      std::uint64_t seed) {
  skillab::Rng rng(seed);
  std::vector<Eigen::VectorXd> out;
  for (int l : labels)
    for (int i = 0; i < length; ++i) {
      Eigen::VectorXd y = centres[static_cast<std::size_t>(l)];
      for (Eigen::Index k = 0; k < y.size(); ++k) y(k) += sigma * rng.normal();
      out.push_back(y);
    }
  return out;
}

double max_of(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double m = 0.0;
  for (std::size_t i = from; i < to; ++i) m = std::max(m, v[i]);
  return m;
}

}  // namespace

// With the paper's parameters on a two-state step signal (A, B, A, B, A): the error rises when B
// first appears, is below δ once both states have been seen and stays below δ across later
// switches; the two stable prototypes sit on the two states.
TEST(Roc, TwoClusterSwitchingStream) {
  const std::vector<Eigen::VectorXd> centres = {Eigen::VectorXd::Constant(1, -1.0),
                                                Eigen::VectorXd::Constant(1, 1.0)};
  const int n = 400;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    auto roc = make();
    const auto ys = segments(centres, {0, 1, 0, 1, 0}, n, 0.03, seed);
    std::vector<double> total, err;
    for (const auto& y : ys) {
      const auto s = roc->update(y);
      total.push_back(s.total_error);
      err.push_back(s.error);
    }
    EXPECT_LT(max_of(total, 50, n), kDelta) << "seed " << seed;
    EXPECT_GT(err[n], kDelta) << "seed " << seed << ": a new state must raise the error";
    EXPECT_GT(total[n], kDelta) << "seed " << seed;
    EXPECT_LT(max_of(total, 2 * n + 20, 3 * n), kDelta) << "seed " << seed;
    EXPECT_LT(max_of(total, 3 * n, 5 * n), kDelta) << "seed " << seed << ": known states";
    // Every state has a prototype within 0.05, found by the interface's assign/distance.
    EXPECT_LT(roc->distance(centres[0]), 0.05);
    EXPECT_LT(roc->distance(centres[1]), 0.05);
    EXPECT_LE(roc->centers().size(), 3u);
  }
}

// With the module as one node (error_nodes: module): on a stream visiting three clusters in turn
// (with N_max = 3 only two are kept, so a switch can meet an unrepresented cluster), the error
// rises above δ at each switch to a cluster without a prototype, and its 20-sample moving average
// (the paper's τ) is below δ from 40 samples after every switch on.
TEST(Roc, ThreeClusterStreamErrorRisesAndFallsAfterSwitches) {
  std::vector<Eigen::VectorXd> centres(3, Eigen::VectorXd(2));
  centres[0] << 0.0, 0.0;
  centres[1] << 2.0, 0.0;
  centres[2] << 1.0, 1.8;
  const int n = 300;
  const std::vector<int> labels = {0, 1, 2, 0, 1, 2, 0};
  int novel_switches = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    auto roc = make("{error_nodes: module}", 2);
    const auto ys = segments(centres, labels, n, 0.03, seed);
    std::vector<double> total;
    for (std::size_t k = 0; k < labels.size(); ++k) {
      const bool novel =
          k == 0 || roc->distance(centres[static_cast<std::size_t>(labels[k])]) > 0.5;
      const std::size_t start = k * n;
      for (std::size_t t = start; t < start + n; ++t)
        total.push_back(roc->update(ys[t]).total_error);
      if (k == 0) continue;
      if (novel) {
        ++novel_switches;
        EXPECT_GT(total[start], kDelta) << "seed " << seed << ", switch " << k;
      }
      double avg_max = 0.0;
      for (std::size_t t = start + 40; t < start + n; ++t) {
        double s = 0.0;
        for (std::size_t j = t - 19; j <= t; ++j) s += total[j];
        avg_max = std::max(avg_max, s / 20.0);
      }
      EXPECT_LT(avg_max, kDelta) << "seed " << seed << ", switch " << k;
    }
  }
  EXPECT_GE(novel_switches, 30) << "most switches should meet a forgotten cluster";
}

// With β = 0.01 the established prototypes follow a cluster drifting at 0.001 per sample (an
// exponentially weighted mean lags by speed / rate ≈ 0.1); without amnesia (β = 0) the centre is
// the mean of everything seen and lags by about half the distance travelled.
TEST(Roc, AmnesiaFollowsDriftingCluster) {
  auto lag = [](double beta) {
    auto roc = make("{amnesic_rate: " + std::to_string(beta) + "}", 2);
    skillab::Rng rng(7);
    Eigen::Vector2d truth;
    for (int t = 0; t < 3000; ++t) {
      truth << 0.001 * t, 0.0;
      Eigen::VectorXd y(2);
      y << truth(0) + 0.03 * rng.normal(), 0.03 * rng.normal();
      roc->update(y);
    }
    // The last prototype is the one made at the latest input; the others are the established ones.
    auto cs = roc->centers();
    cs.pop_back();
    double best = 1e9;
    for (const auto& c : cs) best = std::min(best, (c - truth).norm());
    return best;
  };
  const double with = lag(0.01), without = lag(0.0);
  EXPECT_LT(with, 0.2);
  EXPECT_GT(without, 1.0);
}

// A saved and reloaded module gives identical steps, errors and centres on the same further inputs.
TEST(Roc, SaveLoadRoundTrip) {
  const std::vector<Eigen::VectorXd> centres = {Eigen::VectorXd::Constant(3, -1.0),
                                                Eigen::VectorXd::Constant(3, 1.0)};
  const auto ys = segments(centres, {0, 1, 0, 1}, 100, 0.1, 3);
  auto a = make("{}", 3);
  for (std::size_t i = 0; i < 200; ++i) a->update(ys[i]);
  std::stringstream blob;
  a->save(blob);
  auto b = make("{}", 3);
  b->load(blob);
  for (std::size_t i = 200; i < ys.size(); ++i) {
    const auto sa = a->update(ys[i]);
    const auto sb = b->update(ys[i]);
    ASSERT_EQ(sa.winner, sb.winner);
    ASSERT_EQ(sa.error, sb.error);
    ASSERT_EQ(sa.total_error, sb.total_error);
  }
  const auto ca = a->centers(), cb = b->centers();
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t k = 0; k < ca.size(); ++k) EXPECT_EQ(ca[k], cb[k]);
  EXPECT_EQ(a->total_error(), b->total_error());
}

// Loading a state written under another configuration, or truncated, fails with a clear message.
TEST(Roc, LoadRejectsIncompatibleOrCorruptState) {
  auto a = make("{}", 2);
  a->update(Eigen::Vector2d(1, 2));
  std::stringstream blob;
  a->save(blob);
  auto other = make("{max_clusters: 4}", 2);
  try {
    other->load(blob);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("max_clusters"), std::string::npos) << e.what();
  }
  const std::string bytes = blob.str();
  std::stringstream cut(bytes.substr(0, bytes.size() - 5));
  EXPECT_THROW(make("{}", 2)->load(cut), std::runtime_error);
  std::stringstream wrong_dim(bytes);
  EXPECT_THROW(make("{}", 3)->load(wrong_dim), std::runtime_error);
}

// A state whose prototypes' size its bytes cannot hold (one prototype of 2^24 values in a state
// of a few dozen bytes) is refused with the sizes named, before the 128 MB are allocated.
TEST(Roc, LoadRefusesPrototypesItsBytesCannotHold) {
  auto a = make("{}", 2);
  a->update(Eigen::Vector2d(1, 2));
  std::stringstream blob;
  a->save(blob);
  std::string bytes = blob.str();
  // The tail: dim, steps, latest error, the prototype count (1), then the prototype: its values'
  // count and 2 values, weight, error.
  const std::size_t dim_at = bytes.size() - 8 * (4 + 5);
  skillab::test::patch_u64(bytes, dim_at, std::uint64_t{1} << 24);
  std::stringstream bad(bytes);
  try {
    make("{}", 0)->load(bad);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("claims 1 prototypes of 16777216 values"),
              std::string::npos)
        << e.what();
  }
}

// Inputs whose distances overflow to +inf (values near the largest double) still have a nearest
// prototype, the first (the ties' rule): the winner is a prototype, never index -1.
TEST(Roc, DistancesThatOverflowStillHaveAWinner) {
  auto c = make("{}", 2);
  c->update(Eigen::Vector2d(-1e300, 1e300));
  const skillab::ClusterStep s = c->update(Eigen::Vector2d(1e300, -1e300));
  EXPECT_EQ(s.winner, 0);
  // Both prototypes (the first moved half-way, the second at the last input) are out of reach.
  EXPECT_EQ(c->assign(Eigen::Vector2d(-1e300, -1e300)), 0);
  EXPECT_EQ(c->distance(Eigen::Vector2d(-1e300, -1e300)), std::numeric_limits<double>::infinity());
}

// The section is validated: unknown keys and out-of-range values are ConfigErrors naming the key.
TEST(Roc, ConfigValidation) {
  EXPECT_THROW(make("{max_clusterz: 3}"), skillab::ConfigError);
  EXPECT_THROW(make("{max_clusters: 1}"), skillab::ConfigError);
  EXPECT_THROW(make("{amnesic_rate: 1.0}"), skillab::ConfigError);
  EXPECT_THROW(make("{error_nodes: all}"), skillab::ConfigError);
  try {
    make("{amnesic_rat: 0.1}");
  } catch (const skillab::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("amnesic_rate"), std::string::npos) << e.what();
  }
}

// Before any input there is no prototype: assign is -1 and distance is infinite; the first update
// has no winner and zero error; wrong-sized or non-finite inputs are rejected.
TEST(Roc, EmptyStateAndBadInput) {
  auto roc = make("{}", 2);
  EXPECT_EQ(roc->assign(Eigen::Vector2d(0, 0)), -1);
  EXPECT_TRUE(std::isinf(roc->distance(Eigen::Vector2d(0, 0))));
  const auto s = roc->update(Eigen::Vector2d(0, 0));
  EXPECT_EQ(s.winner, -1);
  EXPECT_EQ(s.error, 0.0);
  EXPECT_EQ(roc->assign(Eigen::Vector2d(1, 1)), 0);
  EXPECT_THROW(roc->update(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(roc->update(Eigen::Vector2d(std::nan(""), 0)), std::invalid_argument);
}
