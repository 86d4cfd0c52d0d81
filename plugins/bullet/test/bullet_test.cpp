// Tests of simulator `bullet`: its forward kinematics against the physics, and the cup's physics
// (topple, grasp, interactor, resting, determinism) through the real plugin loaded by the
// PluginLoader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>

#include "dls_ik.hpp"
#include "humanoid.hpp"
#include "plugin_fixture.hpp"
#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"
#include "skillab/simulator.hpp"
#include "world_checks.hpp"

namespace skillab {
namespace {

/// A simulator instance with an IK roadmap installed (the roadmap is computed once per
/// configuration).
struct World {
  std::shared_ptr<Simulator> sim;
  Roadmap roadmap;
};

PluginLoader& loader() { return test::plugin_loader(); }

// The physics tests script the hand from an open start (reset(start) opens it); a closed start is
// reset(start, true), see ResetHandClosedTopplesOnFirstEntry.
World make_world(const std::string& yaml = "", std::uint64_t seed = 1) {
  static std::map<std::string, Roadmap> cache;
  World w;
  w.sim = test::make_plugin<Simulator>("bullet", yaml, "simulator", seed);
  const std::string id = w.sim->kinematics().chain_id();
  if (!cache.count(id)) cache[id] = testing::ik_roadmap(w.sim->kinematics());
  w.roadmap = cache[id];
  w.sim->set_roadmap(w.roadmap);
  return w;
}

void run(Simulator& s, std::initializer_list<Action> actions) {
  for (Action a : actions) s.step(a);
}

void idle(Simulator& s, int steps) {
  for (int i = 0; i < steps; ++i) s.step(Action::HandOpen);
}

const Primitive* find(const SceneView& v, const std::string& name) {
  for (const auto& p : v.primitives)
    if (p.name == name) return &p;
  return nullptr;
}

// The IK stand-in roadmap reaches every cell: a precondition for every physics test below.
TEST(BulletKinematics, RoadmapCoversTheGrid) {
  World w = make_world();
  const auto& m = w.sim->kinematics();
  ASSERT_EQ(w.roadmap.nodes.size(), 50u);
  for (const auto& n : w.roadmap.nodes) {
    EXPECT_LT(n.task_error, 0.002) << "cell " << n.cell.x << "," << n.cell.y;
    EXPECT_LT(n.palm_tilt_deg, 2.0);
    for (std::size_t j = 0; j < m.joints().size(); ++j) {
      EXPECT_GE(n.posture[static_cast<Eigen::Index>(j)], m.joints()[j].lower);
      EXPECT_LE(n.posture[static_cast<Eigen::Index>(j)], m.joints()[j].upper);
    }
  }
  const RoadmapTask t = m.task();
  EXPECT_EQ(t.cols, 10);
  EXPECT_EQ(t.rows, 5);
  EXPECT_DOUBLE_EQ(t.dx, 0.06);
}

// Forward kinematics by hand: at q = 0 the right arm hangs straight down from the shoulder, so the
// palm lies straight below it by the summed link lengths, and a quarter turn of shoulder pitch
// swings it forward.
TEST(BulletKinematics, HandComputedPoses) {
  bullet::HumanoidGeometry g;
  bullet::Humanoid h(g);
  Eigen::VectorXd full = Eigen::VectorXd::Zero(bullet::kNumLinks);
  auto f = h.link_frames(full);
  const Eigen::Vector3d shoulder =
      g.base_position + Eigen::Vector3d(0.19, 0, g.base_half.z() + 0.35);
  EXPECT_NEAR((f[bullet::kRShoulderPitch].p - shoulder).norm(), 0.0, 1e-12);
  const Eigen::Vector3d palm = f[bullet::kRHandRot] * h.palm_point();
  EXPECT_NEAR((palm - (shoulder - Eigen::Vector3d(0, 0, 0.30 + 0.32 + 0.02 + 0.04))).norm(), 0.0,
              1e-12);
  full[bullet::kRShoulderPitch] = M_PI / 2;
  f = h.link_frames(full);
  const Eigen::Vector3d palm2 = f[bullet::kRHandRot] * h.palm_point();
  EXPECT_NEAR((palm2 - (shoulder + Eigen::Vector3d(0, 0.68, 0))).norm(), 0.0, 1e-12);
  // The fixed gaze looks at the gaze target.
  const PostureFeatures pf = h.forward(h.home_posture());
  const Eigen::Vector3d to_target = (g.gaze_target - pf.head_position).normalized();
  EXPECT_GT(pf.gaze_direction.dot(to_target), std::cos(0.5 * M_PI / 180));
}

// The chain id changes with the geometry and the gaze mode (a roadmap for another chain is stale),
// and the simulator refuses a roadmap made for another chain.
TEST(BulletKinematics, ChainIdAndStaleRoadmap) {
  World a = make_world();
  World b = make_world("eyes: {gaze: follow_pose}");
  World c = make_world("hand_height: 0.14");
  EXPECT_NE(a.sim->kinematics().chain_id(), b.sim->kinematics().chain_id());
  EXPECT_NE(a.sim->kinematics().chain_id(), c.sim->kinematics().chain_id());
  EXPECT_EQ(a.sim->kinematics().chain_id(), make_world().sim->kinematics().chain_id());
  EXPECT_THROW(a.sim->set_roadmap(b.roadmap), std::invalid_argument);
  World d = make_world();
  EXPECT_THROW(d.sim->step(Action::East), std::logic_error);
  EXPECT_THROW(d.sim->reset({10, 0}), std::out_of_range);
}

// Configuration errors name the key: an unknown key and an out-of-range value are rejected.
TEST(BulletConfig, RejectsBadKeys) {
  EXPECT_THROW(make_world("move_substep: 12"), ConfigError);
  EXPECT_THROW(make_world("cup: {mass: -1}"), ConfigError);
  EXPECT_THROW(make_world("eyes: {gaze: wander}"), ConfigError);
}

// The group file configs/simulator/bullet.yaml names every key the plugin reads (no unknown key)
// with the plugin's own defaults (the same chain and the same trajectory as an empty section).
TEST(BulletConfig, GroupFileMatchesDefaults) {
  ConfigNode file = ConfigNode::load_file(SKILLAB_BULLET_GROUP_FILE);
  ASSERT_NE(file.find("plugin"), nullptr);
  EXPECT_EQ(file.find("plugin")->as_string(), "bullet");
  file.erase("plugin");
  PluginArgs args;
  args.config = &file;
  args.section = "simulator";
  args.seed = 5;
  auto from_file = loader().create<Simulator>("bullet", args);
  World defaults = make_world("", 5);
  EXPECT_EQ(from_file->kinematics().chain_id(), defaults.sim->kinematics().chain_id());
  from_file->set_roadmap(defaults.roadmap);
  from_file->reset({0, 2});
  defaults.sim->reset({0, 2});
  for (Action a : {Action::HandClose, Action::East, Action::East, Action::HandOpen}) {
    from_file->step(a);
    defaults.sim->step(a);
  }
  EXPECT_EQ(from_file->ground_truth().cup_position, defaults.sim->ground_truth().cup_position);
}

// Bullet's multibody puts the palm where the analytic forward kinematics says, at every node
// visited.
TEST(BulletPhysics, PalmFollowsTheRoadmap) {
  World w = make_world();
  Simulator& s = *w.sim;
  s.reset({0, 0});
  const Action path[] = {Action::East,  Action::East,  Action::North, Action::North,
                         Action::East,  Action::East,  Action::East,  Action::North,
                         Action::North, Action::East,  Action::East,  Action::East,
                         Action::South, Action::South, Action::South, Action::South};
  SceneView v;
  double worst = 0.0;
  for (Action a : path) {
    s.step(a);
    idle(s, 1);
    s.scene(v);
    const Primitive* palm = find(v, "r_hand_rotation");
    ASSERT_NE(palm, nullptr);
    const PostureFeatures f = s.kinematics().forward(w.roadmap.node(s.hand_cell()).posture);
    const Eigen::Vector3d expected =
        f.hand_position - 0.01 * f.palm_normal;  // the palm box's centre
    worst = std::max(worst, (palm->position - expected).norm());
  }
  std::printf("worst palm position error: %.2f mm\n", worst * 1000);
  EXPECT_LT(worst, 0.003);
}

// Reset with a closed hand, the hand is closed from the first frame: one move into the
// cup's cell from any side, straight after a reset next to it, tips the cup past its balance point
// (about 31 degrees for r 3 cm, centre of mass 5 cm up), in every seed; it does not stand back up
// when the hand moves out. (With this test's IK roadmap 2 of the 12 cups come to rest at 45-55
// degrees against the arm; with the xNES roadmap all 12 lie flat, measured with `skillab render`.)
// Built open and closed during the first step, the same push only tilted it 7-25 degrees.
TEST(BulletPhysics, ResetHandClosedTopplesOnFirstEntry) {
  struct Case {
    GridCell start;
    Action in, out;
  };
  for (Case c :
       {Case{{1, 2}, Action::East, Action::West}, Case{{3, 2}, Action::West, Action::East},
        Case{{2, 1}, Action::North, Action::South}, Case{{2, 3}, Action::South, Action::North}})
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      World w = make_world("interactor: {enabled: false}", seed);
      Simulator& s = *w.sim;
      s.reset(c.start, true);
      EXPECT_TRUE(s.ground_truth().hand_closed);
      run(s, {c.in, c.out, c.out});
      idle(s, 30);
      EXPECT_GT(s.ground_truth().cup_tilt_deg, 40.0)
          << "push " << action_name(c.in) << " seed " << seed << ": tilt "
          << s.ground_truth().cup_tilt_deg;
    }
}

// Two moves east with the closed hand run the fingers into the cup's upper half: it topples (> 60
// deg).
TEST(BulletPhysics, ClosedHandMovedIntoTheCupTopplesIt) {
  World w = make_world("interactor: {enabled: false}");
  Simulator& s = *w.sim;
  s.reset({0, 2});
  run(s, {Action::HandClose, Action::East, Action::East});
  idle(s, 20);
  const GroundTruth g = s.ground_truth();
  std::printf("tilt after the push: %.1f deg, cup at %.3f %.3f %.3f\n", g.cup_tilt_deg,
              g.cup_position.x(), g.cup_position.y(), g.cup_position.z());
  EXPECT_TRUE(g.cup_toppled);
  EXPECT_GT(g.cup_tilt_deg, 60.0);
}

// The same push from the other side, from the north and from the south also topple it, and the cup
// comes to rest in one of a few places (the same place for the same push).
TEST(BulletPhysics, ToppleIsRepeatable) {
  struct Case {
    GridCell start;
    Action a;
  };
  for (Case c :
       {Case{{4, 2}, Action::West}, Case{{2, 4}, Action::South}, Case{{2, 0}, Action::North}}) {
    Eigen::Vector3d first = Eigen::Vector3d::Zero();
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      World w = make_world("interactor: {enabled: false}", seed);
      Simulator& s = *w.sim;
      s.reset(c.start);
      run(s, {Action::HandClose, c.a, c.a});
      idle(s, 30);
      const GroundTruth g = s.ground_truth();
      EXPECT_TRUE(g.cup_toppled) << "push " << action_name(c.a) << " seed " << seed;
      if (seed == 1) first = g.cup_position;
      std::printf("push %s seed %d: cup lies at %.3f %.3f (tilt %.0f)\n",
                  std::string(action_name(c.a)).c_str(), static_cast<int>(seed), g.cup_position.x(),
                  g.cup_position.y(), g.cup_tilt_deg);
      EXPECT_LT((g.cup_position - first).norm(), 0.04);
    }
  }
}

// The open hand passes over the upright cup (the fingers are raised) without toppling it.
TEST(BulletPhysics, OpenHandPassesOverTheCup) {
  World w = make_world("interactor: {enabled: false}");
  Simulator& s = *w.sim;
  s.reset({0, 2});
  run(s, {Action::East, Action::East, Action::East, Action::East});
  idle(s, 20);
  EXPECT_FALSE(s.ground_truth().cup_toppled);
  EXPECT_LT(s.ground_truth().cup_tilt_deg, 5.0);
}

// A scripted grasp (approach from the south, close, then three moves) keeps the cup in the hand,
// lifted and moving with it, in at least 9 of 10 seeds (the seed moves the cup's placement by up to
// 2 mm).
TEST(BulletPhysics, GraspHoldsTheCupInNineOfTenSeeds) {
  int held = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    World w = make_world("interactor: {enabled: false}", seed);
    Simulator& s = *w.sim;
    s.reset({2, 0});
    run(s, {Action::North, Action::North, Action::HandClose});
    const bool grasped_at_close = s.ground_truth().cup_grasped;
    run(s, {Action::East, Action::East, Action::North});
    idle(s, 0);
    const GroundTruth g = s.ground_truth();
    const Eigen::Vector3d target = w.roadmap.node(s.hand_cell()).target;
    const double dxy = std::hypot(g.cup_position.x() - target.x(), g.cup_position.y() - target.y());
    const double bottom = g.cup_position.z() - 0.05 - 0.70;
    std::printf(
        "seed %d: grasped %d/%d, cup %.1f mm from the hand, bottom %.1f mm above the table, tilt "
        "%.1f\n",
        static_cast<int>(seed), grasped_at_close, g.cup_grasped, dxy * 1000, bottom * 1000,
        g.cup_tilt_deg);
    if (g.cup_grasped && dxy < 0.015 && bottom > 0.005 && !g.cup_toppled) ++held;
  }
  EXPECT_GE(held, 9);
}

// grasp_hold: upright: twenty grasp, carry and release cycles at the home cell, entering from all
// four sides, each grasp the cup, and the cup ends within 1 cm of home, upright.
TEST(BulletPhysics, UprightHoldKeepsRepeatedGraspsWorking) {
  World w = make_world("interactor: {enabled: false}\ngrasp_hold: upright");
  Simulator& s = *w.sim;
  s.reset({2, 0});
  run(s, {Action::HandOpen, Action::North, Action::North});
  const Action sides[4][2] = {{Action::East, Action::West},
                              {Action::West, Action::East},
                              {Action::South, Action::North},
                              {Action::North, Action::South}};
  int held = 0;
  for (int k = 0; k < 20; ++k) {
    s.step(Action::HandClose);
    held += s.ground_truth().cup_grasped ? 1 : 0;
    run(s, {Action::North, Action::South, Action::HandOpen, sides[k % 4][0], sides[k % 4][1]});
  }
  EXPECT_EQ(held, 20);
  const GroundTruth g = s.ground_truth();
  const Eigen::Vector3d home = w.roadmap.node({2, 2}).target;
  EXPECT_LT(std::hypot(g.cup_position.x() - home.x(), g.cup_position.y() - home.y()), 0.01);
  EXPECT_LT(g.cup_tilt_deg, 3.0);
  EXPECT_FALSE(g.cup_toppled);
}

// release_home: a cup released in the home cell is set down on its home spot, so repeated grasps do
// not walk it away at all (with upright alone it creeps a few millimetres, a slow drift the grasp
// experiment's slow feature picked up).
TEST(BulletPhysics, ReleaseHomePutsTheCupBackOnItsSpot) {
  double drift[2] = {0, 0};
  for (const bool home_release : {false, true}) {
    World w = make_world(
        std::string("interactor: {enabled: false}\ngrasp_hold: upright\ncup: {home_jitter: 0}\n") +
        (home_release ? "release_home: true\n" : ""));
    Simulator& s = *w.sim;
    s.reset({2, 0});
    run(s, {Action::HandOpen, Action::North, Action::North});
    int held = 0;
    for (int k = 0; k < 10; ++k) {
      s.step(Action::HandClose);
      held += s.ground_truth().cup_grasped ? 1 : 0;
      run(s, {Action::North, Action::South, Action::HandOpen, Action::East, Action::West});
    }
    EXPECT_EQ(held, 10);
    const GroundTruth g = s.ground_truth();
    const Eigen::Vector3d home = w.roadmap.node({2, 2}).target;
    drift[home_release] = std::hypot(g.cup_position.x() - home.x(), g.cup_position.y() - home.y());
    EXPECT_FALSE(g.cup_toppled);
  }
  EXPECT_LT(drift[1], 0.0015);
  EXPECT_LT(drift[1], drift[0]);
  EXPECT_THROW(make_world("release_home: true\n"), ConfigError);  // needs grasp_hold: upright
}

// Opening the hand lets the carried cup down upright where the hand is.
TEST(BulletPhysics, ReleasedCupStandsWhereItWasLeft) {
  World w = make_world("interactor: {enabled: false}");
  Simulator& s = *w.sim;
  s.reset({2, 0});
  EXPECT_FALSE(s.ground_truth().cup_displaced);  // at home, within its placement jitter
  run(s, {Action::North, Action::North, Action::HandClose, Action::East, Action::East});
  EXPECT_FALSE(s.ground_truth().cup_displaced);  // held: not standing anywhere
  run(s, {Action::HandOpen});
  idle(s, 20);
  const GroundTruth g = s.ground_truth();
  // Two cells east of home, standing: displaced, and the label reads it by name.
  EXPECT_TRUE(g.cup_displaced);
  EXPECT_TRUE(label_value(g, 6));
  EXPECT_EQ(kLabelNames[6], "cup_displaced");
  EXPECT_FALSE(g.cup_grasped);
  EXPECT_FALSE(g.cup_toppled);
  EXPECT_LT(g.cup_tilt_deg, 5.0);
  const Eigen::Vector3d target = w.roadmap.node({4, 2}).target;
  EXPECT_LT(std::hypot(g.cup_position.x() - target.x(), g.cup_position.y() - target.y()), 0.02);
  EXPECT_NEAR(g.cup_position.z(), 0.75, 0.003);
}

// The interactor waits while the hand is west, acts after its delay once the hand is east, is
// visible in the scene while it acts, and leaves the cup upright at its home.
TEST(BulletPhysics, InteractorRestoresTheCup) {
  World w = make_world("interactor: {delay: [30, 60]}");
  Simulator& s = *w.sim;
  s.reset({0, 2});
  run(s, {Action::HandClose, Action::East, Action::East, Action::West, Action::West});
  idle(s, 100);  // longer than the longest delay, hand in the west: nothing happens
  ASSERT_TRUE(s.ground_truth().cup_toppled);
  EXPECT_FALSE(s.ground_truth().interactor_active);
  for (int i = 0; i < 7; ++i) s.step(Action::East);  // a long way round, then east
  SceneView v;
  bool seen_active = false, seen_arm = false;
  int steps = 0;
  while (steps < 100 && (s.ground_truth().cup_toppled || s.ground_truth().interactor_active)) {
    s.step(Action::HandOpen);
    ++steps;
    if (s.ground_truth().interactor_active) {
      seen_active = true;
      s.scene(v);
      seen_arm = seen_arm || find(v, "interactor_arm") != nullptr;
    }
  }
  idle(s, 20);
  const GroundTruth g = s.ground_truth();
  EXPECT_TRUE(seen_active);
  EXPECT_TRUE(seen_arm);
  EXPECT_FALSE(g.cup_toppled);
  EXPECT_FALSE(g.interactor_active);
  EXPECT_LT(g.cup_tilt_deg, 3.0);
  const Eigen::Vector3d home = w.roadmap.node({2, 2}).target;
  EXPECT_LT(std::hypot(g.cup_position.x() - home.x(), g.cup_position.y() - home.y()), 0.004);
  s.scene(v);
  EXPECT_EQ(find(v, "interactor_arm"), nullptr);
}

// With interactor.returns: displaced a cup put down away from home is brought back, but not while
// a closed hand is in the home cell (the cup would be set into the fingers); with
// interactor.returns: toppled it stays.
TEST(BulletPhysics, InteractorReturnsADisplacedCup) {
  const std::string yaml = "interactor:\n  delay: [5, 10]\n  hand_cells: [0, 0, 9, 4]\n";
  auto carry_off = [](Simulator& s) {
    s.reset({2, 0});
    run(s, {Action::North, Action::North, Action::HandClose, Action::North, Action::North,
            Action::HandOpen});  // put down at (2, 4): the forearm stays clear of it from here on
  };
  for (const bool displaced : {false, true}) {
    SCOPED_TRACE(displaced ? "displaced" : "toppled");
    World w = make_world(yaml + (displaced ? "  returns: displaced\n" : "  returns: toppled\n"));
    Simulator& s = *w.sim;
    carry_off(s);
    // Back to the home cell with a closed hand: the interactor must wait.
    run(s, {Action::South, Action::HandClose, Action::South});
    ASSERT_EQ(s.hand_cell().y, 2);
    bool active = false;
    for (int i = 0; i < 40; ++i) {
      s.step(Action::HandClose);
      active = active || s.ground_truth().interactor_active;
    }
    const Eigen::Vector3d away = w.roadmap.node({2, 4}).target;
    const Eigen::Vector3d home = w.roadmap.node({2, 2}).target;
    GroundTruth g = s.ground_truth();
    EXPECT_FALSE(active);
    EXPECT_LT(std::hypot(g.cup_position.x() - away.x(), g.cup_position.y() - away.y()), 0.02);
    // The hand opens: now it may act (when the cup counts as displaced).
    for (int i = 0; i < 60; ++i) {
      s.step(Action::HandOpen);
      active = active || s.ground_truth().interactor_active;
    }
    g = s.ground_truth();
    EXPECT_EQ(active, displaced);
    EXPECT_FALSE(g.cup_toppled);
    const Eigen::Vector3d& where = displaced ? home : away;
    EXPECT_LT(std::hypot(g.cup_position.x() - where.x(), g.cup_position.y() - where.y()), 0.02);
  }
  // interactor.return_radii: a cup two cells from home is not displaced under a 10-radii (30 cm)
  // tolerance, so it stays where it was put down.
  World w = make_world(yaml + "  returns: displaced\n  return_radii: 10\n");
  Simulator& s = *w.sim;
  carry_off(s);
  bool active = false;
  for (int i = 0; i < 60; ++i) {
    s.step(Action::HandOpen);
    active = active || s.ground_truth().interactor_active;
  }
  EXPECT_FALSE(active);
  const Eigen::Vector3d away = w.roadmap.node({2, 4}).target;
  const GroundTruth g = s.ground_truth();
  EXPECT_LT(std::hypot(g.cup_position.x() - away.x(), g.cup_position.y() - away.y()), 0.02);
}

// Left alone, the cup stands still for 10,000 control steps.
TEST(BulletPhysics, CupRestsForTenThousandSteps) {
  World w = make_world("move_substeps: 8\nhand_substeps: 8");
  Simulator& s = *w.sim;
  s.reset({9, 4});
  const Eigen::Vector3d start = s.ground_truth().cup_position;
  idle(s, 10000);
  const GroundTruth g = s.ground_truth();
  EXPECT_FALSE(g.cup_toppled);
  EXPECT_LT(g.cup_tilt_deg, 1.0);
  EXPECT_LT((g.cup_position - start).norm(), 0.002);
}

// A move off the grid leaves the hand where it was; the hand cell follows the moves.
TEST(BulletPhysics, MovesOffTheGridAreNoOps) {
  World w = make_world();
  Simulator& s = *w.sim;
  s.reset({0, 0});
  s.step(Action::West);
  EXPECT_EQ(s.hand_cell(), (GridCell{0, 0}));
  s.step(Action::South);
  EXPECT_EQ(s.hand_cell(), (GridCell{0, 0}));
  s.step(Action::North);
  EXPECT_EQ(s.hand_cell(), (GridCell{0, 1}));
  s.reset({9, 4});
  s.step(Action::East);
  s.step(Action::North);
  EXPECT_EQ(s.hand_cell(), (GridCell{9, 4}));
}

std::vector<double> state_bits(const Simulator& s) {
  SceneView v;
  s.scene(v);
  std::vector<double> out;
  for (const auto& p : v.primitives) {
    for (int i = 0; i < 3; ++i) out.push_back(p.position[i]);
    for (int i = 0; i < 4; ++i) out.push_back(p.orientation.coeffs()[i]);
  }
  for (const auto& c : v.cameras)
    for (int i = 0; i < 3; ++i) out.push_back(c.position[i]);
  const GroundTruth g = s.ground_truth();
  out.push_back(g.cup_tilt_deg);
  out.push_back(g.cup_toppled + 2 * g.cup_grasped + 4 * g.interactor_active);
  return out;
}

// The same seed and actions give bit-identical states (also after a reset); another seed differs.
// The left arm touches nothing, so by default it follows its joint targets exactly instead of
// being simulated (`left_arm: kinematic`, no physics cost). Against the motor-driven arm
// (`left_arm: dynamic`) over 200 random steps its hand is drawn within 1 mm (measured: 0.01 mm),
// the right palm within 0.1 mm, and the three scripted pushes of ToppleIsRepeatable leave the cup
// where they leave it with the motor-driven arm, within 1 cm.
TEST(BulletPhysics, KinematicLeftArmMatchesTheMotorDrivenOne) {
  World kin = make_world("interactor: {enabled: false}"),
        dyn = make_world("{interactor: {enabled: false}, left_arm: dynamic}");
  kin.sim->reset({1, 2});
  dyn.sim->reset({1, 2});
  Rng pick(5);
  double worst_left = 0.0, worst_palm = 0.0;
  SceneView a, b;
  for (int i = 0; i < 200; ++i) {
    const auto act = static_cast<Action>(pick.below(kNumActions));
    kin.sim->step(act);
    dyn.sim->step(act);
    kin.sim->scene(a);
    dyn.sim->scene(b);
    for (const char* name : {"l_hand", "r_hand_rotation"}) {
      const Primitive* pa = find(a, name);
      const Primitive* pb = find(b, name);
      ASSERT_TRUE(pa && pb) << name;
      double& worst = std::string(name) == "l_hand" ? worst_left : worst_palm;
      worst = std::max(worst, (pa->position - pb->position).norm());
    }
  }
  std::printf("largest distance: left hand %.2f mm, right palm %.3f mm\n", 1e3 * worst_left,
              1e3 * worst_palm);
  EXPECT_LT(worst_left, 0.001);
  EXPECT_LT(worst_palm, 0.0001);
  struct Case {
    GridCell start;
    Action a;
  };
  for (Case c :
       {Case{{4, 2}, Action::West}, Case{{2, 4}, Action::South}, Case{{2, 0}, Action::North}}) {
    Eigen::Vector3d lies[2];
    for (int k = 0; k < 2; ++k) {
      Simulator& s = k == 0 ? *kin.sim : *dyn.sim;
      s.reset(c.start);
      run(s, {Action::HandClose, c.a, c.a});
      idle(s, 30);
      ASSERT_TRUE(s.ground_truth().cup_toppled) << action_name(c.a);
      lies[k] = s.ground_truth().cup_position;
    }
    EXPECT_LT((lies[0] - lies[1]).norm(), 0.01) << "push " << action_name(c.a);
  }
}

TEST(BulletPhysics, SeededAndDeterministic) {
  auto trajectory = [](std::uint64_t seed) {
    World w = make_world("interactor: {delay: [5, 20]}", seed);
    Rng pick(7);
    std::vector<double> all;
    for (int episode = 0; episode < 2; ++episode) {
      w.sim->reset({1, 2});
      for (int i = 0; i < 250; ++i) {
        w.sim->step(static_cast<Action>(pick.below(kNumActions)));
        if (i % 10 == 0) {
          const auto b = state_bits(*w.sim);
          all.insert(all.end(), b.begin(), b.end());
        }
      }
    }
    return all;
  };
  const auto a = trajectory(11), b = trajectory(11), c = trajectory(12);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(a, c);
}

// Gaze: fixed by default (the eyes do not move with the arm: the torso and head are welded, so the
// cameras stay put to a micrometre at the end of every move, not only at rest), following the
// roadmap's head joints in `follow_pose`; the eyes are 6.8 cm apart and the cup is much brighter
// than the table.
TEST(BulletScene, GazeModesAndCameras) {
  for (const bool follow : {false, true}) {
    World w = make_world(follow ? "eyes: {gaze: follow_pose}" : "");
    Simulator& s = *w.sim;
    s.reset({0, 0});
    SceneView v0, v1;
    s.scene(v0);
    double worst = 0.0;
    for (Action a : {Action::East, Action::East, Action::East, Action::East, Action::North,
                     Action::North, Action::West, Action::South}) {
      s.step(a);
      s.scene(v1);
      worst = std::max(worst, (v0.cameras[0].position - v1.cameras[0].position).norm() +
                                  (v0.cameras[0].target - v1.cameras[0].target).norm());
    }
    idle(s, 2);
    s.scene(v1);
    ASSERT_EQ(v0.cameras.size(), 2u);
    EXPECT_NEAR((v0.cameras[0].position - v0.cameras[1].position).norm(), 0.068, 1e-9);
    if (follow) {
      EXPECT_GT(worst, 0.005);
    } else {
      EXPECT_LT(worst, 1e-6) << "the fixed-gaze cameras moved with the arm";
    }
    const Primitive* cup = find(v1, "cup");
    const Primitive* table = find(v1, "table");
    ASSERT_TRUE(cup && table);
    EXPECT_GT(cup->shade - table->shade, 0.3f);
    EXPECT_GE(v1.primitives.size(), 15u);
  }
}

}  // namespace
}  // namespace skillab

namespace skillab {
namespace {

// The ground truth cup_occluded: with the open hand just south of the upright cup (between the eyes
// and the cup) the arm hides most of it; with the hand in the far south-east corner, none of it.
TEST(BulletGroundTruth, CupOccludedByTheArmInFrontOfIt) {
  World w = make_world("interactor: {enabled: false}");
  test::expect_arm_in_front_occludes_cup(*w.sim);
}

}  // namespace
}  // namespace skillab

namespace skillab {
namespace {

// The tray's cell (4, 2): two cells east of the cup's home, clear of the cup standing there.
const std::string kTray = "tray: {cell: [4, 2]}\n";

// Without tray.cell (or with tray.cell: null) there is no tray: no "tray" primitive, cup_on_tray
// never set, and the same trajectory bit for bit.
TEST(BulletTray, NoTrayCellNoTray) {
  World plain = make_world("interactor: {delay: [5, 20]}", 4);
  World null_tray = make_world("interactor: {delay: [5, 20]}\ntray: {cell: null}", 4);
  Rng pick(3);
  SceneView v;
  bool on_tray = false;
  for (World* w : {&plain, &null_tray}) w->sim->reset({2, 0});
  for (Action a : {Action::North, Action::North, Action::HandClose, Action::East, Action::East,
                   Action::HandOpen}) {
    plain.sim->step(a);
    null_tray.sim->step(a);
  }
  for (int i = 0; i < 150; ++i) {
    const auto act = static_cast<Action>(pick.below(kNumActions));
    plain.sim->step(act);
    null_tray.sim->step(act);
    on_tray = on_tray || plain.sim->ground_truth().cup_on_tray ||
              null_tray.sim->ground_truth().cup_on_tray;
    if (i % 10 == 0) {
      const auto a = state_bits(*plain.sim), b = state_bits(*null_tray.sim);
      ASSERT_EQ(a.size(), b.size());
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0) << "step " << i;
    }
  }
  EXPECT_FALSE(on_tray);
  plain.sim->scene(v);
  EXPECT_EQ(find(v, "tray"), nullptr);
  null_tray.sim->scene(v);
  EXPECT_EQ(find(v, "tray"), nullptr);
}

// With tray.cell the scene has a "tray" box lying on the table under that cell's hand target,
// with the configured size and shade (defaults: 8 x 8 x 1 cm, gray 0.7).
TEST(BulletTray, TrayPrimitiveLiesOnTheTableUnderItsCell) {
  struct Case {
    std::string yaml;
    GridCell cell;
    Eigen::Vector3d size;
    float shade;
  };
  for (const Case& c : {Case{kTray, {4, 2}, {0.08, 0.08, 0.01}, 0.7f},
                        Case{"tray: {cell: [7, 0], size: [0.1, 0.06, 0.012], shade: 0.4}",
                             {7, 0},
                             {0.1, 0.06, 0.012},
                             0.4f}}) {
    World w = make_world(c.yaml);
    w.sim->reset({0, 0});
    SceneView v;
    w.sim->scene(v);
    const Primitive* tray = find(v, "tray");
    ASSERT_NE(tray, nullptr) << c.yaml;
    const Eigen::Vector3d target = w.roadmap.node(c.cell).target;
    EXPECT_EQ(tray->shape, Primitive::Shape::Box);
    EXPECT_NEAR(tray->position.x(), target.x(), 1e-9);
    EXPECT_NEAR(tray->position.y(), target.y(), 1e-9);
    EXPECT_NEAR(tray->position.z() - tray->size.z(), 0.70, 1e-9);  // its bottom on the table top
    EXPECT_NEAR((2 * tray->size - c.size).norm(), 0.0, 1e-9);
    EXPECT_FLOAT_EQ(tray->shade, c.shade);
    EXPECT_FALSE(w.sim->ground_truth().cup_on_tray);  // the cup stands at home
  }
}

// A scripted episode with grasp_hold: upright: grasp the cup at home, carry it to the tray's cell,
// open the hand: the cup is set down upright on the tray's centre and stays there, standing on the
// tray's collision box (1 cm above the table), while the open hand moves away over it. With
// as_touched it drops from the lift height and lands on the tray by itself.
TEST(BulletTray, ReleaseOverTheTraySetsTheCupOnIt) {
  World w = make_world("interactor: {enabled: false}\ngrasp_hold: upright\n" + kTray);
  Simulator& s = *w.sim;
  s.reset({2, 0});
  run(s, {Action::North, Action::North, Action::HandClose});
  ASSERT_TRUE(s.ground_truth().cup_grasped);
  run(s, {Action::East, Action::East});
  ASSERT_TRUE(s.ground_truth().cup_grasped);
  EXPECT_FALSE(s.ground_truth().cup_on_tray);  // held above it
  s.step(Action::HandOpen);
  const Eigen::Vector3d tray = w.roadmap.node({4, 2}).target;
  GroundTruth g = s.ground_truth();
  EXPECT_FALSE(g.cup_grasped);
  EXPECT_TRUE(g.cup_on_tray);
  EXPECT_FALSE(g.cup_toppled);
  EXPECT_LT(g.cup_tilt_deg, 1.0);
  EXPECT_LT(std::hypot(g.cup_position.x() - tray.x(), g.cup_position.y() - tray.y()), 0.001);
  EXPECT_NEAR(g.cup_position.z(), 0.70 + 0.01 + 0.05, 0.001);
  const Eigen::Vector3d released = g.cup_position;
  int on_tray_steps = 0;
  for (Action a : {Action::North, Action::North, Action::West, Action::South, Action::South,
                   Action::East, Action::North, Action::North}) {  // away, back over it, away
    s.step(a);
    on_tray_steps += s.ground_truth().cup_on_tray ? 1 : 0;
  }
  idle(s, 20);
  g = s.ground_truth();
  EXPECT_EQ(on_tray_steps, 8);
  EXPECT_TRUE(g.cup_on_tray);
  EXPECT_LT(g.cup_tilt_deg, 1.0);
  EXPECT_LT((g.cup_position - released).norm(), 0.001);

  // as_touched: the release drops the cup from where it was held; it lands on the tray.
  World t = make_world("interactor: {enabled: false}\n" + kTray);
  t.sim->reset({2, 0});
  run(*t.sim, {Action::North, Action::North, Action::HandClose, Action::East, Action::East,
               Action::HandOpen, Action::North, Action::North});
  idle(*t.sim, 20);
  g = t.sim->ground_truth();
  std::printf(
      "as_touched release over the tray: on tray %d, tilt %.1f deg, %.1f mm from its "
      "centre, bottom %.1f mm above the table\n",
      g.cup_on_tray, g.cup_tilt_deg,
      1e3 * std::hypot(g.cup_position.x() - tray.x(), g.cup_position.y() - tray.y()),
      1e3 * (g.cup_position.z() - 0.05 - 0.70));
  EXPECT_TRUE(g.cup_on_tray);
  EXPECT_NEAR(g.cup_position.z(), 0.76, 0.003);
}

// An upright release next to the tray, where the cup would stand partly on its edge (tray at
// (6, 2), the hand one cell west or north of it), sets the cup down on the table just clear of the
// tray instead; it stands there, not on the tray.
TEST(BulletTray, UprightReleaseBesideTheTrayClearsItsEdge) {
  for (const bool north : {false, true}) {
    World w =
        make_world("interactor: {enabled: false}\ngrasp_hold: upright\ntray: {cell: [6, 2]}\n");
    Simulator& s = *w.sim;
    s.reset({2, 0});
    run(s, {Action::North, Action::North, Action::HandClose, Action::East, Action::East,
            Action::East});
    if (north) run(s, {Action::North, Action::East});
    ASSERT_TRUE(s.ground_truth().cup_grasped);
    run(s, {Action::HandOpen, Action::North, Action::North});
    idle(s, 20);
    const GroundTruth g = s.ground_truth();
    const Eigen::Vector3d tray = w.roadmap.node({6, 2}).target;
    EXPECT_FALSE(g.cup_on_tray);
    EXPECT_FALSE(g.cup_toppled);
    EXPECT_LT(g.cup_tilt_deg, 1.0);
    EXPECT_NEAR(g.cup_position.z(), 0.75, 0.001);  // on the table
    // Its disc just clears the tray's edge (4 cm from the tray's centre): 7.1 cm.
    const double gap = north ? g.cup_position.y() - tray.y() : tray.x() - g.cup_position.x();
    EXPECT_NEAR(gap, 0.04 + 0.03 + 0.001, 0.002);
  }
}

// The interactor brings a cup on the tray home after the tray's delay (tray.delay, here shorter
// than interactor.delay), with interactor.returns: toppled
// too (a cup on the tray always counts), by the same reach, carry and withdraw; under the default
// region rule it waits while the hand is in the western half and acts once the hand is east.
TEST(BulletTray, InteractorBringsTheCupHomeFromTheTray) {
  auto to_tray = [](Simulator& s) {
    s.reset({2, 0});
    run(s, {Action::North, Action::North, Action::HandClose, Action::East, Action::East,
            Action::HandOpen});
  };
  const std::string base =
      "grasp_hold: upright\ntray: {cell: [4, 2], delay: [5, 5]}\ninteractor:\n  delay: [40, 40]\n";
  for (const char* returns : {"toppled", "displaced"}) {
    SCOPED_TRACE(returns);
    World w = make_world(base + "  hand_cells: [0, 0, 9, 4]\n  returns: " + returns + "\n");
    Simulator& s = *w.sim;
    to_tray(s);
    ASSERT_TRUE(s.ground_truth().cup_on_tray);
    // Control steps after the release: the open hand moves out of the way, then waits.
    int step = 0, active_from = -1, active_until = -1, off_tray_from = -1;
    while (step < 40 && active_until < 0) {
      s.step(step < 2 ? Action::North : Action::HandOpen);
      ++step;
      const GroundTruth g = s.ground_truth();
      if (!g.cup_on_tray && off_tray_from < 0) off_tray_from = step;
      if (g.interactor_active && active_from < 0) active_from = step;
      if (!g.interactor_active && active_from >= 0) active_until = step;
    }
    std::printf(
        "%s: control steps after the release: interactor in the scene from %d, the cup off "
        "the tray from %d, the interactor gone at %d\n",
        returns, active_from, off_tray_from, active_until);
    // Active once the tray's 5-step delay has passed, the cup picked up after the 4-step reach, the
    // interactor gone after 4 steps of carry and 4 of withdraw, as for a toppled cup.
    EXPECT_EQ(active_from, 5);
    EXPECT_EQ(off_tray_from, active_from + 4);
    EXPECT_EQ(active_until, active_from + 12);
    idle(s, 10);
    const GroundTruth g = s.ground_truth();
    const Eigen::Vector3d home = w.roadmap.node({2, 2}).target;
    EXPECT_FALSE(g.cup_on_tray);
    EXPECT_FALSE(g.cup_toppled);
    EXPECT_FALSE(g.interactor_active);
    EXPECT_LT(g.cup_tilt_deg, 1.0);
    EXPECT_LT(std::hypot(g.cup_position.x() - home.x(), g.cup_position.y() - home.y()), 0.004);
    EXPECT_NEAR(g.cup_position.z(), 0.75, 0.001);
  }
  // Default region (the eastern half, cells x >= 5): nothing while the hand is over the tray at
  // (4, 2), long past the delay; one move east and it acts.
  World w = make_world(base + "  returns: toppled\n");
  Simulator& s = *w.sim;
  to_tray(s);
  bool active = false;
  for (int i = 0; i < 30; ++i) {
    s.step(Action::HandOpen);
    active = active || s.ground_truth().interactor_active;
  }
  EXPECT_FALSE(active);
  EXPECT_TRUE(s.ground_truth().cup_on_tray);
  s.step(Action::East);
  EXPECT_TRUE(s.ground_truth().interactor_active);
  idle(s, 20);
  EXPECT_FALSE(s.ground_truth().cup_on_tray);
  const Eigen::Vector3d home = w.roadmap.node({2, 2}).target;
  const GroundTruth g = s.ground_truth();
  EXPECT_LT(std::hypot(g.cup_position.x() - home.x(), g.cup_position.y() - home.y()), 0.004);
}

// The message of the config error that making a world from `yaml` throws ("" when it makes one).
static std::string error_of(const std::string& yaml) {
  try {
    make_world(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A tray cell off the grid, on the cup's home, or so close to it that the tray would reach under
// the cup standing at home, and a tray too thick for the open hand to pass over a cup on it, are
// config errors that name the key.
TEST(BulletTray, BadTrayCellIsAClearError) {
  for (const char* yaml :
       {"tray: {cell: [10, 0]}", "tray: {cell: [0, 5]}", "tray: {cell: [-1, 2]}",
        "tray: {cell: [2, 2]}", "{cup: {home: [6, 3]}, tray: {cell: [6, 3]}}",
        "tray: {cell: [3, 2]}", "tray: {cell: [3, 3]}", "tray: {cell: [4]}", "tray: {cell: 4}"}) {
    const std::string e = error_of(yaml);
    EXPECT_NE(e.find("simulator.tray.cell"), std::string::npos) << yaml << ": '" << e << "'";
    std::printf("%-45s -> %s\n", yaml, e.c_str());
  }
  EXPECT_NE(error_of("tray: {cell: [2, 2]}").find("the cup's home cell (2, 2)"), std::string::npos);
  EXPECT_NE(error_of("tray: {cell: [10, 0]}").find("off the"), std::string::npos);
  EXPECT_NE(error_of("tray: {cell: [3, 2]}").find("would reach under the cup"), std::string::npos);
  EXPECT_NE(error_of("tray: {cell: [4, 2], size: [0.08, 0.08, 0.02]}").find("tray.size"),
            std::string::npos);
  EXPECT_NE(error_of("tray: {cell: [4, 2], size: [0.2, 0.08, 0.01]}").find("tray.size"),
            std::string::npos);
  EXPECT_NE(error_of("tray: {shade: 2}").find("tray.shade"), std::string::npos);
  EXPECT_EQ(error_of("tray: {cell: [4, 2]}"), "");
  EXPECT_EQ(error_of("tray: {cell: [2, 4]}"), "");
}

// Cells beyond int range (cup.home, tray.cell, interactor.hand_cells), delays beyond it and
// cells off the grid are config errors naming the key, not a cup placed off the table.
TEST(BulletConfig, CellsBeyondIntRangeOrOffTheGridAreRefused) {
  struct Case {
    const char* yaml;
    const char* expect;
  };
  for (const Case& c : {
           Case{"cup: {home: [3000000000, 2]}", "cup.home: value 3000000000 is out of range"},
           Case{"cup: {home: [4294967298, 2]}", "cup.home: value 4294967298 is out of range"},
           Case{"tray: {cell: [4294967300, 0]}", "tray.cell: value 4294967300 is out of range"},
           Case{"interactor: {delay: [2147483648, 2147483648]}",
                "interactor.delay: value 2147483648"},
           Case{"interactor: {hand_cells: [0, 0, 4294967305, 4]}", "interactor.hand_cells: value"},
           Case{"interactor: {hand_cells: [0, 0, 12, 4]}",
                "interactor.hand_cells: cell (12, 4) is off"},
           Case{"eyes: {gaze_point: [0, .inf, 0.7]}",
                "eyes.gaze_point: value .inf is not a finite number"},
       }) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.yaml << " -> '" << e << "'";
  }
}

// A knob the grid world has and this one lacks is an error that names this world and the key.
TEST(BulletConfig, AGridOnlyKnobIsAnErrorNamingTheWorld) {
  for (const auto& [yaml, expect] : std::initializer_list<std::pair<const char*, const char*>>{
           {"cup: {safe_approach: any}",
            "unknown key 'safe_approach' in section 'simulator.cup': the bullet world has no "
            "such knob"},
           {"interactor: {arm_steps: 6}",
            "unknown key 'arm_steps' in section 'simulator.interactor': the bullet world has no "
            "such knob"},
           {"cols: 10",
            "unknown key 'cols' in section 'simulator': the bullet world has no such "
            "knob"}}) {
    const std::string e = error_of(yaml);
    EXPECT_NE(e.find(expect), std::string::npos) << yaml << " -> '" << e << "'";
  }
}

}  // namespace
}  // namespace skillab
