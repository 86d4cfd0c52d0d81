// The roadmap contract, run on one roadmap plugin with the simulator whose chain it is for: its
// group file, unknown keys, a roadmap that covers that simulator's task grid, determinism by seed
// and the cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "conformance.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/simulator.hpp"
#include "support.hpp"

namespace skillab::conformance {
namespace {

std::shared_ptr<RoadmapBuilder> make_builder(const Subject& s, std::uint64_t seed) {
  return make<RoadmapBuilder>(s.name, section_for(s), seed, "roadmap");
}

/// The partner simulator, from its group file; nullptr when that plugin is not built.
std::shared_ptr<Simulator> make_simulator(const Subject& s) {
  const ConfigNode section = group_section(group_file_of("simulator", s.simulator), s.simulator);
  try {
    return make<Simulator>(s.simulator, section, 1, "simulator");
  } catch (const PluginError& e) {
    if (e.kind() == PluginErrorKind::NotFound) return nullptr;
    throw;
  }
}

/// Bitwise equality of two roadmaps' nodes; describes the first difference.
::testing::AssertionResult same_roadmap(const Roadmap& a, const Roadmap& b) {
  if (a.cols != b.cols || a.rows != b.rows || a.chain_id != b.chain_id ||
      a.nodes.size() != b.nodes.size())
    return ::testing::AssertionFailure() << "different grids or chains";
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const RoadmapNode &p = a.nodes[i], &q = b.nodes[i];
    if (!(p.cell == q.cell) || p.target != q.target || p.posture.size() != q.posture.size() ||
        p.posture != q.posture || p.task_error != q.task_error || p.cost != q.cost)
      return ::testing::AssertionFailure() << "node " << i << " differs";
  }
  return ::testing::AssertionSuccess();
}

class RoadmapConformance : public ::testing::TestWithParam<Subject> {
 protected:
  /// The partner simulator, or skips the test when it is not built.
  void need_simulator() {
    sim_ = make_simulator(GetParam());
    if (!sim_) GTEST_SKIP() << "simulator `" << GetParam().simulator << "` is not built";
  }
  std::shared_ptr<Simulator> sim_;
};

// The shipped group file names this plugin and creates it, and each of its keys is accepted alone.
TEST_P(RoadmapConformance, GroupFileCreatesThePlugin) {
  expect_group_file_valid<RoadmapBuilder>(GetParam(), "roadmap");
}

// An unknown or misspelt key is a ConfigError whose message names the key.
TEST_P(RoadmapConformance, UnknownKeyIsAConfigErrorNamingIt) {
  expect_unknown_keys_rejected<RoadmapBuilder>(GetParam(), "roadmap");
}

// The roadmap for the simulator's chain has one node per cell of its task grid, each at its cell's
// target, with a posture inside the joint limits whose forward kinematics put the hand within 1 cm
// of it; the simulator accepts it and steps on it.
TEST_P(RoadmapConformance, CoversTheSimulatorsTaskGrid) {
  need_simulator();
  if (IsSkipped()) return;
  auto sim = sim_;
  const KinematicModel& model = sim->kinematics();
  const RoadmapTask task = model.task();
  test::TempDir cache("skillab-conformance-roadmap");
  const Roadmap map = make_builder(GetParam(), 1)->build(model, cache.path);
  ASSERT_EQ(map.cols, task.cols);
  ASSERT_EQ(map.rows, task.rows);
  ASSERT_EQ(static_cast<int>(map.nodes.size()), task.cols * task.rows);
  EXPECT_EQ(map.chain_id, model.chain_id());
  const auto& joints = model.joints();
  for (int i = 0; i < map.size(); ++i) {
    const RoadmapNode& n = map.nodes[static_cast<std::size_t>(i)];
    SCOPED_TRACE("node (" + std::to_string(n.cell.x) + ", " + std::to_string(n.cell.y) + ")");
    ASSERT_EQ(n.cell, map.cell(i));
    EXPECT_LT((n.target - task.target(n.cell)).norm(), 1e-9);
    ASSERT_EQ(n.posture.size(), static_cast<Eigen::Index>(joints.size()));
    EXPECT_TRUE(std::isfinite(n.task_error) && n.task_error >= 0.0 && n.task_error < 0.01)
        << n.task_error;
    if (joints.empty()) continue;
    const PostureFeatures f = model.forward(n.posture);
    EXPECT_LT((f.hand_position - n.target).norm(), 0.01);
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const double q = n.posture[static_cast<Eigen::Index>(j)];
      EXPECT_GE(q, joints[j].lower) << joints[j].name;
      EXPECT_LE(q, joints[j].upper) << joints[j].name;
    }
  }
  ASSERT_NO_THROW(sim->set_roadmap(map));
  sim->reset({0, 0});
  sim->step(Action::East);
  EXPECT_EQ(sim->hand_cell(), (GridCell{std::min(1, map.cols - 1), 0}));
}

// Two builders with the same seed, each with an empty cache, grow bitwise identical roadmaps.
TEST_P(RoadmapConformance, SameSeedSameRoadmap) {
  need_simulator();
  if (IsSkipped()) return;
  auto sim = sim_;
  test::TempDir c1("skillab-conformance-roadmap"), c2("skillab-conformance-roadmap");
  const Roadmap a = make_builder(GetParam(), 9)->build(sim->kinematics(), c1.path);
  const Roadmap b = make_builder(GetParam(), 9)->build(sim->kinematics(), c2.path);
  EXPECT_FALSE(a.from_cache);
  EXPECT_FALSE(b.from_cache);
  EXPECT_TRUE(same_roadmap(a, b));
}

// A different seed changes the roadmap of a builder that searches at random (run only for those).
TEST_P(RoadmapConformance, DifferentSeedDiffersWhenSeeded) {
  if (!GetParam().seeded) GTEST_SKIP() << GetParam().name << " is deterministic";
  need_simulator();
  if (IsSkipped()) return;
  auto sim = sim_;
  test::TempDir c1("skillab-conformance-roadmap"), c2("skillab-conformance-roadmap");
  const Roadmap a = make_builder(GetParam(), 9)->build(sim->kinematics(), c1.path);
  const Roadmap b = make_builder(GetParam(), 10)->build(sim->kinematics(), c2.path);
  EXPECT_FALSE(same_roadmap(a, b));
}

// A second build into the same cache directory gives the same roadmap, loaded from the cache when
// the first build wrote one.
TEST_P(RoadmapConformance, SecondBuildReusesTheCache) {
  need_simulator();
  if (IsSkipped()) return;
  auto sim = sim_;
  test::TempDir cache("skillab-conformance-roadmap");
  const Roadmap first = make_builder(GetParam(), 3)->build(sim->kinematics(), cache.path);
  const bool wrote = std::filesystem::exists(cache.path) && !std::filesystem::is_empty(cache.path);
  const Roadmap second = make_builder(GetParam(), 3)->build(sim->kinematics(), cache.path);
  EXPECT_TRUE(same_roadmap(first, second));
  if (wrote) {
    EXPECT_TRUE(second.from_cache) << "a cache entry exists but was not used";
  }
}

INSTANTIATE_TEST_SUITE_P(SKILLAB_CONFORMANCE_ID, RoadmapConformance, ::testing::Values(subject()));

}  // namespace
}  // namespace skillab::conformance
