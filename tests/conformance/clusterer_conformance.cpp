// The clusterer contract, run on one clusterer plugin: its group file, unknown keys, determinism by
// seed, and the save/load round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "conformance.hpp"
#include "skillab/clusterer.hpp"
#include "skillab/rng.hpp"

namespace skillab::conformance {
namespace {

constexpr int kDim = 2;
constexpr int kTrain = 2000;

/// Points around three well-separated centres in the plane, in a random order.
class Points {
 public:
  explicit Points(std::uint64_t seed) : rng_(seed) {}
  Eigen::VectorXd next() {
    static const double centres[3][2] = {{-2.0, 0.0}, {2.0, 0.5}, {0.0, 3.0}};
    const auto c = rng_.below(3);
    Eigen::VectorXd y(kDim);
    y << centres[c][0] + 0.2 * rng_.normal(), centres[c][1] + 0.2 * rng_.normal();
    return y;
  }

 private:
  Rng rng_;
};

std::shared_ptr<Clusterer> make_clusterer(const Subject& s, std::uint64_t seed) {
  return make<Clusterer>(s.name, section_for(s), seed, "clusterer");
}

/// What a clusterer says about one input: its update, or (not learning) assign and distance.
struct Answer {
  int winner = -1;
  double error = 0.0, total = 0.0;
  friend bool operator==(const Answer&, const Answer&) = default;
};

std::vector<Answer> run(Clusterer& c, Points& points, int n, bool learn) {
  std::vector<Answer> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd y = points.next();
    if (learn) {
      const ClusterStep s = c.update(y);
      out.push_back({s.winner, s.error, s.total_error});
    } else {
      out.push_back({c.assign(y), c.distance(y), c.total_error()});
    }
  }
  return out;
}

::testing::AssertionResult same_answers(const std::vector<Answer>& a,
                                        const std::vector<Answer>& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "different lengths";
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i] == b[i]))
      return ::testing::AssertionFailure()
             << "input " << i << " differs: winner " << a[i].winner << " vs " << b[i].winner
             << ", error " << a[i].error << " vs " << b[i].error << ", total " << a[i].total
             << " vs " << b[i].total;
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_centres(const Clusterer& a, const Clusterer& b) {
  const auto ca = a.centers(), cb = b.centers();
  if (ca.size() != cb.size())
    return ::testing::AssertionFailure() << ca.size() << " vs " << cb.size() << " centres";
  for (std::size_t i = 0; i < ca.size(); ++i)
    if (ca[i] != cb[i])
      return ::testing::AssertionFailure() << "centre " << i << " differs: [" << ca[i].transpose()
                                           << "] vs [" << cb[i].transpose() << "]";
  return ::testing::AssertionSuccess();
}

class ClustererConformance : public ::testing::TestWithParam<Subject> {};

// The shipped group file names this plugin and creates it, and each of its keys is accepted alone.
TEST_P(ClustererConformance, GroupFileCreatesThePlugin) {
  expect_group_file_valid<Clusterer>(GetParam(), "clusterer");
}

// An unknown or misspelt key is a ConfigError whose message names the key.
TEST_P(ClustererConformance, UnknownKeyIsAConfigErrorNamingIt) {
  expect_unknown_keys_rejected<Clusterer>(GetParam(), "clusterer");
}

// Before any input there is no prototype (assign -1, distance +inf); after training on three
// blobs the centres have the input's dimension, the winner indexes a centre and the errors are
// finite and non-negative.
TEST_P(ClustererConformance, AnswersAreConsistent) {
  auto c = make_clusterer(GetParam(), 1);
  c->initialize(kDim);
  const Eigen::VectorXd origin = Eigen::VectorXd::Zero(kDim);
  EXPECT_EQ(c->assign(origin), -1);
  EXPECT_EQ(c->distance(origin), std::numeric_limits<double>::infinity());
  Points points(4);
  for (const Answer& a : run(*c, points, kTrain, true)) {
    ASSERT_TRUE(std::isfinite(a.error) && a.error >= 0.0) << a.error;
    ASSERT_TRUE(std::isfinite(a.total) && a.total >= 0.0) << a.total;
  }
  const auto centres = c->centers();
  ASSERT_FALSE(centres.empty());
  for (const auto& v : centres) EXPECT_EQ(v.size(), kDim);
  for (const Answer& a : run(*c, points, 100, false)) {
    ASSERT_GE(a.winner, 0);
    ASSERT_LT(a.winner, static_cast<int>(centres.size()));
    ASSERT_GE(a.error, 0.0);
  }
  // distance() is the distance to the centre assign() names.
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd y = points.next();
    const int w = c->assign(y);
    EXPECT_DOUBLE_EQ(c->distance(y), (y - centres[static_cast<std::size_t>(w)]).norm());
  }
}

// Two instances with the same seed fed the same inputs give bitwise identical steps, centres and
// answers.
TEST_P(ClustererConformance, SameSeedSameOutputs) {
  auto a = make_clusterer(GetParam(), 11), b = make_clusterer(GetParam(), 11);
  a->initialize(kDim);
  b->initialize(kDim);
  Points pa(3), pb(3);
  EXPECT_TRUE(same_answers(run(*a, pa, kTrain, true), run(*b, pb, kTrain, true)));
  EXPECT_TRUE(same_centres(*a, *b));
  EXPECT_TRUE(same_answers(run(*a, pa, 100, false), run(*b, pb, 100, false)));
}

// A different seed changes the steps of a clusterer that draws from its seed (run only for those).
TEST_P(ClustererConformance, DifferentSeedDiffersWhenSeeded) {
  if (!GetParam().seeded) GTEST_SKIP() << GetParam().name << " is deterministic";
  auto a = make_clusterer(GetParam(), 11), b = make_clusterer(GetParam(), 12);
  a->initialize(kDim);
  b->initialize(kDim);
  Points pa(3), pb(3);
  EXPECT_FALSE(same_answers(run(*a, pa, kTrain, true), run(*b, pb, kTrain, true)));
}

// A trained clusterer saved and loaded into a fresh instance has the same centres and error, and
// gives bitwise identical answers and steps on new inputs.
TEST_P(ClustererConformance, SaveLoadRoundTripGivesIdenticalOutputs) {
  auto trained = make_clusterer(GetParam(), 5);
  trained->initialize(kDim);
  Points points(9);
  run(*trained, points, kTrain, true);
  std::stringstream saved;
  trained->save(saved);

  auto fresh = make_clusterer(GetParam(), 5);
  saved.seekg(0);
  fresh->load(saved);
  EXPECT_TRUE(same_centres(*trained, *fresh));
  EXPECT_EQ(fresh->total_error(), trained->total_error());
  Points p1(21), p2(21);
  EXPECT_TRUE(same_answers(run(*trained, p1, 100, false), run(*fresh, p2, 100, false)))
      << "assign/distance after load";
  EXPECT_TRUE(same_answers(run(*trained, p1, 500, true), run(*fresh, p2, 500, true)))
      << "update() after load";
}

// load() of corrupt data (garbage, or a save cut short) throws std::runtime_error.
TEST_P(ClustererConformance, LoadRejectsCorruptData) {
  auto trained = make_clusterer(GetParam(), 5);
  trained->initialize(kDim);
  Points points(9);
  run(*trained, points, 200, true);
  std::stringstream saved;
  trained->save(saved);
  const std::string bytes = saved.str();
  ASSERT_FALSE(bytes.empty());
  {
    std::istringstream garbage("this is not a saved clusterer\n1 2 3\n");
    auto fresh = make_clusterer(GetParam(), 5);
    EXPECT_THROW(fresh->load(garbage), std::runtime_error);
  }
  {
    std::istringstream cut(bytes.substr(0, bytes.size() / 2));
    auto fresh = make_clusterer(GetParam(), 5);
    EXPECT_THROW(fresh->load(cut), std::runtime_error);
  }
}

INSTANTIATE_TEST_SUITE_P(SKILLAB_CONFORMANCE_ID, ClustererConformance,
                         ::testing::Values(subject()));

}  // namespace
}  // namespace skillab::conformance
