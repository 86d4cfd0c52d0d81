// Shows that grid_trm makes one node per cell at the task's targets for a chain with no joints, and
// refuses a chain with joints, through the real plugin .so.
#include <gtest/gtest.h>

#include <string>

#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/simulator.hpp"

namespace skillab {
namespace {

// A one-joint chain, for the refusal.
class OneJoint final : public KinematicModel {
 public:
  std::string chain_id() const override { return "one-joint"; }
  const std::vector<JointInfo>& joints() const override { return joints_; }
  Eigen::VectorXd home_posture() const override { return Eigen::VectorXd::Zero(1); }
  PostureFeatures forward(const Eigen::VectorXd&) const override { return {}; }
  RoadmapTask task() const override { return {}; }

 private:
  std::vector<JointInfo> joints_{{"shoulder", -1.0, 1.0}};
};

std::shared_ptr<RoadmapBuilder> make_builder(PluginLoader& loader, const ConfigNode& cfg) {
  PluginArgs a;
  a.config = &cfg;
  a.section = "roadmap";
  return loader.create<RoadmapBuilder>("grid_trm", a);
}

// Every cell gets a node with target = task().target(cell), an empty posture and zero error.
TEST(GridTrm, OneNodePerCell) {
  PluginLoader loader;
  ConfigNode sim_cfg = ConfigNode::parse("cols: 7\nrows: 3\ncell_size: [0.05, 0.04]", "t.yaml");
  PluginArgs sa;
  sa.config = &sim_cfg;
  sa.section = "simulator";
  auto sim = loader.create<Simulator>("grid", sa);
  const ConfigNode empty = ConfigNode::map();
  const Roadmap r = make_builder(loader, empty)->build(sim->kinematics(), "");
  const RoadmapTask task = sim->kinematics().task();
  ASSERT_EQ(r.cols, 7);
  ASSERT_EQ(r.rows, 3);
  ASSERT_EQ(r.nodes.size(), 21u);
  EXPECT_EQ(r.chain_id, sim->kinematics().chain_id());
  EXPECT_FALSE(r.from_cache);
  for (int i = 0; i < r.size(); ++i) {
    const RoadmapNode& n = r.nodes[static_cast<std::size_t>(i)];
    EXPECT_EQ(r.index(n.cell), i);
    // Independent reference: origin + (x dx, y dy, 0).
    const Eigen::Vector3d want = task.origin + Eigen::Vector3d(n.cell.x * 0.05, n.cell.y * 0.04, 0);
    EXPECT_NEAR((n.target - want).norm(), 0.0, 1e-12);
    EXPECT_EQ(n.posture.size(), 0);
    EXPECT_EQ(n.task_error, 0.0);
    EXPECT_EQ(n.cost, 0.0);
  }
  EXPECT_NO_THROW(sim->set_roadmap(r));
}

// A chain with joints is refused with a message that says why and what to use instead.
TEST(GridTrm, RefusesJoints) {
  PluginLoader loader;
  const ConfigNode empty = ConfigNode::map();
  auto b = make_builder(loader, empty);
  OneJoint chain;
  try {
    b->build(chain, "");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("1 joints"), std::string::npos) << m;
    EXPECT_NE(m.find("nes_trm"), std::string::npos) << m;
  }
}

// grid_trm has no parameters: any key is an error.
TEST(GridTrm, RejectsParameters) {
  PluginLoader loader;
  const ConfigNode cfg = ConfigNode::parse("cols: 3", "t.yaml");
  EXPECT_THROW(make_builder(loader, cfg), ConfigError);
}

}  // namespace
}  // namespace skillab
