// Tests of the `online_kmeans` clusterer through its shared object: convergence to the centres
// found by a batch k-means (Lloyd's algorithm, written here) on the same data, the error interface,
// save/load.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <sstream>
#include <string>

#include "plugin_fixture.hpp"
#include "skillab/clusterer.hpp"
#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"

namespace {
// dim 0: not initialized (as a clusterer that load() prepares).
std::shared_ptr<skillab::Clusterer> make(const std::string& yaml = "{}", int dim = 2) {
  static skillab::PluginLoader loader;
  const skillab::ConfigNode section = skillab::ConfigNode::parse(yaml, "<test>");
  skillab::PluginArgs args;
  args.config = &section;
  args.section = "clusterer";
  auto c = loader.create<skillab::Clusterer>("online_kmeans", args);
  if (dim > 0) c->initialize(dim);
  return c;
}

// Three well-separated 2-D clusters, visited in random order; the first three samples come one from
// each cluster.
std::vector<Eigen::VectorXd> mixture(int n, std::uint64_t seed,
                                     std::vector<Eigen::VectorXd>& centres) {
  centres.assign(3, Eigen::VectorXd(2));
  centres[0] << 0.0, 0.0;
  centres[1] << 2.0, 0.5;
  centres[2] << 0.5, 2.0;
  skillab::Rng rng(seed);
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < n; ++i) {
    const int c = i < 3 ? i : rng.integer(0, 2);
    Eigen::VectorXd y = centres[static_cast<std::size_t>(c)];
    y(0) += 0.05 * rng.normal();
    y(1) += 0.05 * rng.normal();
    out.push_back(y);
  }
  return out;
}

// Lloyd's batch k-means from the given start, to convergence.
std::vector<Eigen::VectorXd> lloyd(const std::vector<Eigen::VectorXd>& data,
                                   std::vector<Eigen::VectorXd> c) {
  for (int it = 0; it < 100; ++it) {
    std::vector<Eigen::VectorXd> sum(c.size(), Eigen::VectorXd::Zero(2));
    std::vector<int> count(c.size(), 0);
    for (const auto& y : data) {
      std::size_t best = 0;
      for (std::size_t k = 1; k < c.size(); ++k)
        if ((y - c[k]).norm() < (y - c[best]).norm()) best = k;
      sum[best] += y;
      ++count[best];
    }
    for (std::size_t k = 0; k < c.size(); ++k)
      if (count[k]) c[k] = sum[k] / count[k];
  }
  return c;
}
}  // namespace

// After 3000 samples the online centres are within 0.03 of the batch k-means centres of the same
// data, and the total error (sum of the three nodes' stored errors) is below the paper's δ = 0.3.
TEST(OnlineKMeans, MatchesBatchKMeans) {
  std::vector<Eigen::VectorXd> truth;
  const auto data = mixture(3000, 5, truth);
  auto km = make("{k: 3, learning_rate: 0.02}");
  skillab::ClusterStep last;
  for (const auto& y : data) last = km->update(y);
  const auto batch = lloyd(data, truth);
  const auto online = km->centers();
  ASSERT_EQ(online.size(), 3u);
  for (const auto& b : batch) {
    double best = 1e9;
    for (const auto& o : online) best = std::min(best, (o - b).norm());
    EXPECT_LT(best, 0.03);
  }
  EXPECT_LT(last.total_error, 0.3);
  EXPECT_GE(last.winner, 0);
  EXPECT_NEAR(last.error, km->distance(data.back()), 0.1);
}

// A sample from a new region raises the winner's stored error, and with it the total.
TEST(OnlineKMeans, NovelInputRaisesError) {
  std::vector<Eigen::VectorXd> truth;
  const auto data = mixture(1000, 6, truth);
  auto km = make();
  for (const auto& y : data) km->update(y);
  const double before = km->total_error();
  const auto s = km->update(Eigen::Vector2d(5.0, 5.0));
  EXPECT_GT(s.error, 3.0);
  EXPECT_GT(s.total_error, before + 3.0);
}

// A saved and reloaded clusterer continues identically; a state with another k is refused.
TEST(OnlineKMeans, SaveLoadRoundTrip) {
  std::vector<Eigen::VectorXd> truth;
  const auto data = mixture(400, 7, truth);
  auto a = make();
  for (std::size_t i = 0; i < 200; ++i) a->update(data[i]);
  std::stringstream blob;
  a->save(blob);
  auto b = make();
  b->load(blob);
  for (std::size_t i = 200; i < data.size(); ++i) {
    const auto sa = a->update(data[i]);
    const auto sb = b->update(data[i]);
    ASSERT_EQ(sa.winner, sb.winner);
    ASSERT_EQ(sa.error, sb.error);
    ASSERT_EQ(sa.total_error, sb.total_error);
  }
  std::stringstream again;
  a->save(again);
  EXPECT_THROW(make("{k: 4}")->load(again), std::runtime_error);
}

// Inputs whose distances overflow to +inf (values near the largest double) still have a nearest
// centre, the first (the ties' rule): the winner is a centre, never index -1.
TEST(OnlineKMeans, DistancesThatOverflowStillHaveAWinner) {
  auto km = make("{k: 1}");
  km->update(Eigen::Vector2d(-1e300, 1e300));
  const skillab::ClusterStep s = km->update(Eigen::Vector2d(1e300, -1e300));
  EXPECT_EQ(s.winner, 0);
  EXPECT_EQ(km->assign(Eigen::Vector2d(1e300, -1e300)), 0);
}

// A state whose centres' size its bytes cannot hold (a centre of 2^24 values in a state of a few
// dozen bytes) is refused with the sizes named, before the 128 MB are allocated.
TEST(OnlineKMeans, LoadRefusesCentresItsBytesCannotHold) {
  auto a = make();
  a->update(Eigen::Vector2d(1, 2));
  std::stringstream blob;
  a->save(blob);
  std::string bytes = blob.str();
  // The tail: dim, latest error, the centre count (1), then the centre: its values' count and 2
  // values, its error.
  const std::size_t dim_at = bytes.size() - 8 * (3 + 4);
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

// The section is validated.
TEST(OnlineKMeans, ConfigValidation) {
  EXPECT_THROW(make("{kk: 3}"), skillab::ConfigError);
  EXPECT_THROW(make("{learning_rate: 0}"), skillab::ConfigError);
  EXPECT_THROW(make("{k: 0}"), skillab::ConfigError);
}
