// Shows that the nes_trm roadmap covers the real kinematic chain of the `bullet` simulator: every
// node of its task grid within 1 cm of its target, the palm within 10 degrees of horizontal, every
// joint in its limits.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/simulator.hpp"

namespace {

namespace fs = std::filesystem;

// The bullet humanoid's roadmap meets the task's tolerances, checked with the chain's own forward
// kinematics; a second build loads it from the cache.
TEST(NesTrmOnBullet, CoversTheHumanoidsTaskGrid) {
  skillab::PluginLoader loader;
  const skillab::ConfigNode empty = skillab::ConfigNode::parse("{}", "<test>");
  skillab::PluginArgs args;
  args.config = &empty;
  args.section = "simulator";
  args.seed = 1;
  std::shared_ptr<skillab::Simulator> sim;
  try {
    sim = loader.create<skillab::Simulator>("bullet", args);
  } catch (const skillab::PluginError& e) {
    if (e.kind() == skillab::PluginErrorKind::NotFound)
      GTEST_SKIP() << "the bullet simulator is not built";
    throw;
  }
  args.section = "roadmap";
  auto builder = loader.create<skillab::RoadmapBuilder>("nes_trm", args);
  const skillab::KinematicModel& model = sim->kinematics();
  const fs::path dir = fs::temp_directory_path() / "skillab_nes_trm_bullet_test";
  fs::remove_all(dir);

  const skillab::Roadmap map = builder->build(model, dir);
  const skillab::RoadmapTask task = model.task();
  ASSERT_EQ(map.cols, task.cols);
  ASSERT_EQ(map.rows, task.rows);
  ASSERT_EQ(static_cast<int>(map.nodes.size()), task.cols * task.rows);
  EXPECT_EQ(map.chain_id, model.chain_id());
  const auto& joints = model.joints();
  double worst_err = 0.0, worst_tilt = 0.0;
  for (int i = 0; i < map.size(); ++i) {
    const auto& n = map.nodes[static_cast<std::size_t>(i)];
    const skillab::GridCell c = map.cell(i);
    const Eigen::Vector3d target = task.origin + Eigen::Vector3d(c.x * task.dx, c.y * task.dy, 0.0);
    ASSERT_EQ(n.posture.size(), static_cast<Eigen::Index>(joints.size()));
    const skillab::PostureFeatures f = model.forward(n.posture);
    const double err = (f.hand_position - target).norm();
    const double tilt = std::acos(std::clamp(-f.palm_normal.normalized().z(), -1.0, 1.0)) * 180.0 /
                        3.14159265358979323846;
    worst_err = std::max(worst_err, err);
    worst_tilt = std::max(worst_tilt, tilt);
    EXPECT_LT(err, 0.01) << "node (" << c.x << "," << c.y << ")";
    EXPECT_LT(tilt, 10.0) << "node (" << c.x << "," << c.y << ")";
    for (std::size_t j = 0; j < joints.size(); ++j) {
      EXPECT_GE(n.posture[static_cast<Eigen::Index>(j)], joints[j].lower) << joints[j].name;
      EXPECT_LE(n.posture[static_cast<Eigen::Index>(j)], joints[j].upper) << joints[j].name;
    }
    EXPECT_LT((f.left_hand_position - task.left_hand_center).norm(), task.left_hand_radius + 0.005);
  }
  std::printf(
      "bullet chain '%s' (%zu joints): worst task error %.4f mm, worst palm tilt %.4f deg\n",
      model.chain_id().c_str(), joints.size(), worst_err * 1e3, worst_tilt);
  // The simulator accepts it, and a second build loads the cache.
  EXPECT_NO_THROW(sim->set_roadmap(map));
  const skillab::Roadmap again = builder->build(model, dir);
  EXPECT_TRUE(again.from_cache);
  for (std::size_t i = 0; i < map.nodes.size(); ++i)
    EXPECT_EQ(again.nodes[i].posture, map.nodes[i].posture);
  fs::remove_all(dir);
}

}  // namespace
