// Shows that the grid world obeys its rules (topple on entry, grasp probability, the interactor's
// delay and the cells where it acts, off-grid moves) and is deterministic for a seed, through the
// real plugin .so.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "plugin_fixture.hpp"
#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/rng.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/simulator.hpp"
#include "world_checks.hpp"

namespace skillab {
namespace {

struct World {
  ConfigNode cfg;
  std::shared_ptr<PluginLoader> loader = std::make_shared<PluginLoader>();
  std::shared_ptr<Simulator> sim;
  Roadmap roadmap;
};

// A grid world with `yaml` as its config section, roadmap installed, reset at `start`.
World make_world(const std::string& yaml, std::uint64_t seed = 1, GridCell start = {5, 2}) {
  World w;
  w.cfg = yaml.empty() ? ConfigNode::map() : ConfigNode::parse(yaml, "test.yaml");
  PluginArgs a;
  a.config = &w.cfg;
  a.section = "simulator";
  a.seed = seed;
  w.sim = w.loader->create<Simulator>("grid", a);
  ConfigNode empty = ConfigNode::map();
  PluginArgs ra;
  ra.config = &empty;
  ra.section = "roadmap";
  auto builder = w.loader->create<RoadmapBuilder>("grid_trm", ra);
  w.roadmap = builder->build(w.sim->kinematics(), "");
  w.sim->set_roadmap(w.roadmap);
  w.sim->reset(start);
  return w;
}

void steps(Simulator& s, Action a, int n) {
  for (int i = 0; i < n; ++i) s.step(a);
}

// Moving the hand into the cup's cell topples it (probability 1 by default); the cup lies on its
// side.
TEST(GridWorld, ToppleOnEntry) {
  World w = make_world("");
  Simulator& s = *w.sim;
  steps(s, Action::West, 2);  // (5,2) → (3,2): next to the cup at (2,2)
  EXPECT_FALSE(s.ground_truth().cup_toppled);
  EXPECT_DOUBLE_EQ(s.ground_truth().cup_tilt_deg, 0.0);
  s.step(Action::West);
  const GroundTruth g = s.ground_truth();
  EXPECT_EQ(g.hand, (GridCell{2, 2}));
  EXPECT_TRUE(g.cup_toppled);
  EXPECT_FALSE(g.cup_grasped);
  EXPECT_DOUBLE_EQ(g.cup_tilt_deg, 90.0);
  // Lying on its side: centre at the cup's radius above the table, shifted west (the default fall).
  const Eigen::Vector3d home = w.roadmap.node({2, 2}).target;
  EXPECT_NEAR(g.cup_position.z(), 0.03, 1e-12);
  EXPECT_NEAR(g.cup_position.x(), home.x() - 0.05, 1e-12);
  EXPECT_NEAR(g.cup_position.y(), home.y(), 1e-12);
  // Entering again does nothing more; a move out and back in leaves it lying.
  s.step(Action::East);
  s.step(Action::West);
  EXPECT_TRUE(s.ground_truth().cup_toppled);
}

// With topple_direction: push the cup falls the way the hand was moving.
TEST(GridWorld, PushDirection) {
  World w = make_world("cup: {topple_direction: push}", 1, {2, 4});
  steps(*w.sim, Action::South, 2);  // enters (2,2) from the north, moving south
  const GroundTruth g = w.sim->ground_truth();
  ASSERT_TRUE(g.cup_toppled);
  EXPECT_NEAR(g.cup_position.y(), w.roadmap.node({2, 2}).target.y() - 0.05, 1e-12);
}

// The topple probability is honoured: 0 never topples, 0.3 topples about 30 % of entries.
TEST(GridWorld, ToppleProbability) {
  {
    World w = make_world("cup: {topple_probability: 0}", 3, {3, 2});
    for (int i = 0; i < 200; ++i) {
      w.sim->step(Action::West);
      w.sim->step(Action::East);
    }
    EXPECT_FALSE(w.sim->ground_truth().cup_toppled);
  }
  World w = make_world("cup: {topple_probability: 0.3}", 4, {3, 2});
  int topples = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    w.sim->reset({3, 2});
    w.sim->step(Action::West);
    topples += w.sim->ground_truth().cup_toppled ? 1 : 0;
  }
  // Binomial(2000, 0.3): sd ≈ 20.5; ±5 sd.
  EXPECT_NEAR(topples, 600, 103);
}

// Hand-close in the upright cup's cell grasps with the configured probability; a failed grasp
// topples the cup with failed_grasp_topples: true, and leaves it standing by default.
TEST(GridWorld, GraspProbability) {
  World w = make_world("cup: {grasp_probability: 0.6, failed_grasp_topples: true}", 5, {2, 2});
  int grasped = 0, toppled = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    w.sim->reset({2, 2});  // starting in the cup's cell does not topple it
    ASSERT_FALSE(w.sim->ground_truth().cup_toppled);
    w.sim->step(Action::HandClose);
    const GroundTruth g = w.sim->ground_truth();
    EXPECT_TRUE(g.hand_closed);
    EXPECT_NE(g.cup_grasped, g.cup_toppled);  // failed_grasp_topples: true
    grasped += g.cup_grasped ? 1 : 0;
    toppled += g.cup_toppled ? 1 : 0;
  }
  EXPECT_NEAR(grasped, 1200, 110);  // Binomial(2000, 0.6): sd ≈ 21.9
  EXPECT_EQ(grasped + toppled, n);

  World v = make_world("cup: {grasp_probability: 0}", 5, {2, 2});  // the default: false
  v.sim->step(Action::HandClose);
  EXPECT_FALSE(v.sim->ground_truth().cup_grasped);
  EXPECT_FALSE(v.sim->ground_truth().cup_toppled);
}

// A grasped cup moves with the hand, lifted; Hand-open puts it down upright in the hand's cell,
// where the next entry topples it and the interactor later returns it to its home cell.
TEST(GridWorld, GraspCarryRelease) {
  World w = make_world("cup: {grasp_probability: 1}\ninteractor: {delay: [5, 5], arm_steps: 2}", 6,
                       {2, 2});
  Simulator& s = *w.sim;
  EXPECT_FALSE(s.ground_truth().cup_displaced);  // standing at home
  s.step(Action::HandClose);
  ASSERT_TRUE(s.ground_truth().cup_grasped);
  steps(s, Action::East, 3);  // to (5,2), carrying the cup
  GroundTruth g = s.ground_truth();
  EXPECT_TRUE(g.cup_grasped);
  EXPECT_FALSE(g.cup_displaced);  // held, not standing
  const Eigen::Vector3d t = w.roadmap.node({5, 2}).target;
  EXPECT_NEAR(g.cup_position.x(), t.x(), 1e-12);
  EXPECT_NEAR(g.cup_position.y(), t.y(), 1e-12);
  EXPECT_NEAR(g.cup_position.z(), 0.05 + 0.02, 1e-12);  // half height + lift
  s.step(Action::HandClose);                            // already closed: nothing changes
  EXPECT_TRUE(s.ground_truth().cup_grasped);
  s.step(Action::HandOpen);
  g = s.ground_truth();
  EXPECT_FALSE(g.cup_grasped);
  EXPECT_FALSE(g.cup_toppled);
  EXPECT_FALSE(g.hand_closed);
  EXPECT_NEAR(g.cup_position.z(), 0.05, 1e-12);
  EXPECT_NEAR(g.cup_position.x(), t.x(), 1e-12);
  EXPECT_TRUE(g.cup_displaced);  // standing three cells from home
  EXPECT_TRUE(label_value(g, 6));
  // The cup now stands at (5,2): leaving and re-entering topples it there.
  s.step(Action::East);
  s.step(Action::West);
  ASSERT_TRUE(s.ground_truth().cup_toppled);
  EXPECT_FALSE(s.ground_truth().cup_displaced);  // lying is not displaced
  s.step(Action::East);  // hand at (6,2): in the cells where the interactor acts
  steps(s, Action::North, 10);
  g = s.ground_truth();
  EXPECT_FALSE(g.cup_toppled);
  EXPECT_FALSE(g.cup_displaced);
  EXPECT_NEAR(g.cup_position.x(), w.roadmap.node({2, 2}).target.x(), 1e-12);  // back home
}

// A cup carried to the tray and released there stands on it (cup_on_tray, raised by the tray's
// thickness), is not brought home before the tray's delay (tray.delay, not interactor.delay), and
// is brought home after it wherever the hand is; released off the tray it is not on the tray.
TEST(GridWorld, TrayTakesAReleasedCupAndTheInteractorBringsItHome) {
  World w = make_world(
      "cup: {grasp_probability: 1}\ntray: {cell: [4, 2], size: [0.08, 0.08, 0.01], delay: [5, 5]}\n"
      "interactor: {delay: [40, 40], arm_steps: 2, hand_cells: [0, 0, 9, 4]}",
      6, {2, 2});
  Simulator& s = *w.sim;
  SceneView view;
  s.scene(view);
  const Primitive* tray = nullptr;
  for (const auto& p : view.primitives)
    if (p.name == "tray") tray = &p;
  ASSERT_NE(tray, nullptr);
  const Eigen::Vector3d t = w.roadmap.node({4, 2}).target;
  EXPECT_NEAR(tray->position.x(), t.x(), 1e-12);
  EXPECT_NEAR(tray->position.y(), t.y(), 1e-12);
  EXPECT_NEAR(tray->position.z(), 0.005, 1e-12);  // lies on the table top (z = 0)

  s.step(Action::HandClose);
  ASSERT_TRUE(s.ground_truth().cup_grasped);
  EXPECT_FALSE(s.ground_truth().cup_on_tray);
  steps(s, Action::East, 2);                   // carried to the tray's cell (4, 2)
  EXPECT_FALSE(s.ground_truth().cup_on_tray);  // held over it, not on it
  s.step(Action::HandOpen);
  GroundTruth g = s.ground_truth();
  EXPECT_TRUE(g.cup_on_tray);
  EXPECT_FALSE(g.cup_toppled);
  EXPECT_NEAR(g.cup_position.x(), t.x(), 1e-12);
  EXPECT_NEAR(g.cup_position.z(), 0.01 + 0.05, 1e-12);  // tray top + half the cup's height
  // The release was step 0 of the delay; the arm appears 5 steps later and sets the cup home half
  // way through its 2 steps.
  steps(s, Action::East, 4);
  EXPECT_TRUE(s.ground_truth().cup_on_tray);
  EXPECT_FALSE(s.ground_truth().interactor_active);
  steps(s, Action::North, 2);
  g = s.ground_truth();
  EXPECT_FALSE(g.cup_on_tray);
  EXPECT_NEAR(g.cup_position.x(), w.roadmap.node({2, 2}).target.x(), 1e-12);
  EXPECT_NEAR(g.cup_position.z(), 0.05, 1e-12);

  // With the default tray.delay of [100, 300] steps the cup is still on the tray 99 steps after
  // the release, though the interactor's own delay is 5 and it may act wherever the hand is.
  World d = make_world(
      "cup: {grasp_probability: 1}\ntray: {cell: [4, 2]}\n"
      "interactor: {delay: [5, 5], arm_steps: 2, hand_cells: [0, 0, 9, 4]}",
      6, {2, 2});
  d.sim->step(Action::HandClose);
  steps(*d.sim, Action::East, 2);
  d.sim->step(Action::HandOpen);
  ASSERT_TRUE(d.sim->ground_truth().cup_on_tray);
  steps(*d.sim, Action::North, 99);
  EXPECT_TRUE(d.sim->ground_truth().cup_on_tray);
  steps(*d.sim, Action::South, 205);  // past 300 steps and the arm's two
  EXPECT_FALSE(d.sim->ground_truth().cup_on_tray);

  // Released one cell short of the tray, the cup stands on the table and stays (returns: toppled).
  World v = make_world("cup: {grasp_probability: 1}\ntray: {cell: [4, 2]}", 6, {2, 2});
  v.sim->step(Action::HandClose);
  v.sim->step(Action::East);
  v.sim->step(Action::HandOpen);
  steps(*v.sim, Action::North, 40);
  g = v.sim->ground_truth();
  EXPECT_FALSE(g.cup_on_tray);
  EXPECT_NEAR(g.cup_position.x(), w.roadmap.node({3, 2}).target.x(), 1e-12);
}

// Without a tray the scene has none and the cup is never on one.
TEST(GridWorld, NoTrayByDefault) {
  World w = make_world("cup: {grasp_probability: 1}", 6, {2, 2});
  SceneView view;
  w.sim->scene(view);
  for (const auto& p : view.primitives) EXPECT_NE(p.name, "tray");
  w.sim->step(Action::HandClose);
  steps(*w.sim, Action::East, 2);
  w.sim->step(Action::HandOpen);
  EXPECT_FALSE(w.sim->ground_truth().cup_on_tray);
}

// safe_approach: any lets an open hand in from every side (a closed one still topples the cup);
// interactor returns: displaced brings home a cup put down away from home (toppled: it stays), but
// not while a closed hand is in the home cell.
TEST(GridWorld, OpenHandEntersAndDisplacedCupReturns) {
  for (const bool displaced : {false, true}) {
    SCOPED_TRACE(displaced ? "displaced" : "toppled");
    World w = make_world(std::string("cup: {grasp_probability: 1, safe_approach: any}\n") +
                             "interactor: {delay: [3, 3], arm_steps: 2, hand_cells: [0, 0, 9, 4]" +
                             (displaced ? ", returns: displaced}" : "}"),
                         6, {2, 0});
    Simulator& s = *w.sim;
    s.step(Action::HandOpen);
    steps(s, Action::North, 2);  // open hand into the cup's cell from the south
    ASSERT_FALSE(s.ground_truth().cup_toppled);
    s.step(Action::HandClose);
    ASSERT_TRUE(s.ground_truth().cup_grasped);
    steps(s, Action::North, 2);  // carry it to (2, 4) and put it down
    s.step(Action::HandOpen);
    steps(s, Action::South, 2);  // back to the home cell, open
    s.step(Action::HandClose);   // closed in the home cell: the interactor waits
    steps(s, Action::HandClose, 10);
    const Eigen::Vector3d away = w.roadmap.node({2, 4}).target;
    const Eigen::Vector3d home = w.roadmap.node({2, 2}).target;
    EXPECT_NEAR(s.ground_truth().cup_position.y(), away.y(), 1e-12);
    steps(s, Action::HandOpen, 10);
    const GroundTruth g = s.ground_truth();
    EXPECT_FALSE(g.cup_toppled);
    EXPECT_NEAR(g.cup_position.y(), displaced ? home.y() : away.y(), 1e-12);
  }
  // A closed hand entering from any side still topples it.
  World t = make_world("cup: {safe_approach: any}", 6, {2, 1});
  t.sim->step(Action::HandClose);
  t.sim->step(Action::North);
  EXPECT_TRUE(t.sim->ground_truth().cup_toppled);
}

// The interactor acts exactly `delay` steps after the topple, shows its arm for arm_steps steps,
// and restores the cup half-way through.
TEST(GridWorld, InteractorDelay) {
  World w = make_world("interactor: {delay: [40, 40], arm_steps: 6}", 7, {3, 2});
  Simulator& s = *w.sim;
  s.step(Action::West);  // step 0: topple
  ASSERT_TRUE(s.ground_truth().cup_toppled);
  steps(s, Action::East, 3);  // hand at (5,2): east half
  std::vector<GroundTruth> seq;
  for (int t = 4; t <= 60; ++t) {
    s.step(t % 2 ? Action::North : Action::South);
    seq.push_back(s.ground_truth());
  }
  auto at = [&](int step) { return seq[static_cast<std::size_t>(step - 4)]; };
  EXPECT_FALSE(at(39).interactor_active);
  EXPECT_TRUE(at(40).interactor_active);
  EXPECT_TRUE(at(40).cup_toppled);
  EXPECT_TRUE(at(41).cup_toppled);
  EXPECT_FALSE(at(42).cup_toppled);  // restored at arm step (6 - 1) / 2 = 2
  EXPECT_TRUE(at(45).interactor_active);
  EXPECT_FALSE(at(46).interactor_active);
  EXPECT_FALSE(at(60).cup_toppled);
  EXPECT_NEAR(at(60).cup_position.z(), 0.05, 1e-12);
}

// The interactor acts only while the hand is in interactor.hand_cells (by default the east half,
// away from the cup's home).
TEST(GridWorld, InteractorRegion) {
  World w = make_world("interactor: {delay: [10, 10]}", 8, {3, 2});
  Simulator& s = *w.sim;
  s.step(Action::West);
  ASSERT_TRUE(s.ground_truth().cup_toppled);
  steps(s, Action::East, 2);  // (4,2)
  for (int i = 0; i < 300; ++i) {
    s.step(i % 2 ? Action::East : Action::West);  // between x = 3 and 4: the west half
    ASSERT_FALSE(s.ground_truth().interactor_active) << "step " << i;
    ASSERT_TRUE(s.ground_truth().cup_toppled);
  }
  s.step(Action::East);  // x = 4 → 5: the east half; the interactor starts on that step
  ASSERT_EQ(s.hand_cell().x, 5);
  EXPECT_TRUE(s.ground_truth().interactor_active);
  steps(s, Action::North, 6);
  EXPECT_FALSE(s.ground_truth().cup_toppled);
}

// Random delays come from the configured range: observed delays lie in [min, max] and vary.
TEST(GridWorld, InteractorDelayRange) {
  World w = make_world("interactor: {delay: [20, 60]}", 9, {3, 2});
  Simulator& s = *w.sim;
  std::vector<int> delays;
  for (int trial = 0; trial < 40; ++trial) {
    s.reset({3, 2});
    s.step(Action::West);
    ASSERT_TRUE(s.ground_truth().cup_toppled);
    steps(s, Action::East, 3);
    int t = 4;
    while (!s.ground_truth().interactor_active) {
      s.step(t % 2 ? Action::North : Action::South);
      ++t;
      ASSERT_LT(t, 200);
    }
    delays.push_back(t - 1);  // the step index at which it started (topple at step 0)
  }
  int lo = 1000, hi = -1;
  for (int d : delays) {
    EXPECT_GE(d, 20);
    EXPECT_LE(d, 60);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_GT(hi - lo, 20);  // 40 draws from 41 values spread widely
}

// A move off the grid leaves the pose unchanged; every cell is reachable.
TEST(GridWorld, OffGridMoves) {
  World w = make_world("", 1, {0, 0});
  Simulator& s = *w.sim;
  s.step(Action::West);
  s.step(Action::South);
  EXPECT_EQ(s.hand_cell(), (GridCell{0, 0}));
  steps(s, Action::North, 10);
  EXPECT_EQ(s.hand_cell(), (GridCell{0, 4}));
  steps(s, Action::East, 20);
  EXPECT_EQ(s.hand_cell(), (GridCell{9, 4}));
  s.step(Action::North);
  EXPECT_EQ(s.hand_cell(), (GridCell{9, 4}));
  EXPECT_EQ(s.ground_truth().hand, (GridCell{9, 4}));
}

// The same seed and actions give identical states and scenes; another seed gives another history.
TEST(GridWorld, Deterministic) {
  const std::string cfg =
      "cup: {topple_probability: 0.5, grasp_probability: 0.5}\ninteractor: {delay: [5, 30]}";
  auto run = [&](std::uint64_t seed) {
    World w = make_world(cfg, seed, {4, 2});
    Rng policy(123);
    std::vector<double> trace;
    SceneView sv;
    for (int t = 0; t < 3000; ++t) {
      w.sim->step(static_cast<Action>(policy.below(6)));
      const GroundTruth g = w.sim->ground_truth();
      trace.insert(trace.end(),
                   {double(g.hand.x), double(g.hand.y), double(g.cup_toppled),
                    double(g.cup_grasped), double(g.hand_closed), double(g.interactor_active),
                    g.cup_position.x(), g.cup_position.y(), g.cup_position.z()});
      w.sim->scene(sv);
      for (const auto& p : sv.primitives)
        trace.insert(trace.end(), {p.position.x(), p.position.y(), p.position.z(),
                                   p.orientation.w(), p.size.z()});
    }
    return trace;
  };
  const auto a = run(11), b = run(11), c = run(12);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// Life under a random walk: topples and restorations both happen, labels stay consistent.
TEST(GridWorld, RandomWalkEvents) {
  World w = make_world("", 21, {5, 2});
  Rng policy(5);
  int topples = 0, restores = 0;
  bool was = false;
  for (int t = 0; t < 20000; ++t) {
    w.sim->step(static_cast<Action>(policy.below(6)));
    const GroundTruth g = w.sim->ground_truth();
    if (g.cup_toppled && !was) ++topples;
    if (!g.cup_toppled && was) ++restores;
    was = g.cup_toppled;
    ASSERT_FALSE(g.cup_toppled && g.cup_grasped);
  }
  EXPECT_GT(topples, 10);
  EXPECT_GE(restores, topples - 1);
}

// The kinematic model has no joints and describes the grid in metres; grid_trm's nodes sit on it.
TEST(GridWorld, KinematicsAndRoadmap) {
  World w = make_world("");
  const KinematicModel& k = w.sim->kinematics();
  EXPECT_TRUE(k.joints().empty());
  EXPECT_EQ(k.home_posture().size(), 0);
  const RoadmapTask t = k.task();
  EXPECT_EQ(t.cols, 10);
  EXPECT_EQ(t.rows, 5);
  EXPECT_DOUBLE_EQ(t.dx, 0.06);
  EXPECT_NEAR((t.target({9, 4}) - t.target({0, 0})).norm(), std::hypot(0.54, 0.24), 1e-12);
  ASSERT_EQ(w.roadmap.nodes.size(), 50u);
  EXPECT_EQ(w.roadmap.chain_id, k.chain_id());
  EXPECT_NO_THROW(k.forward(Eigen::VectorXd()));
  EXPECT_THROW(k.forward(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

// Lifecycle errors: stale roadmap, reset before set_roadmap, step before reset, start off the grid.
TEST(GridWorld, LifecycleErrors) {
  World w = make_world("");
  ConfigNode cfg = ConfigNode::parse("cols: 8", "t.yaml");
  PluginArgs a;
  a.config = &cfg;
  a.section = "simulator";
  auto other = w.loader->create<Simulator>("grid", a);
  EXPECT_THROW(other->reset({0, 0}), std::logic_error);
  EXPECT_THROW(other->step(Action::North), std::logic_error);
  EXPECT_THROW(other->set_roadmap(w.roadmap), std::invalid_argument);  // made for 10 x 5
  Roadmap empty;
  EXPECT_THROW(w.sim->set_roadmap(empty), std::invalid_argument);
  EXPECT_THROW(w.sim->reset({10, 0}), std::out_of_range);
  EXPECT_THROW(w.sim->reset({0, -1}), std::out_of_range);
}

// Bad configuration is rejected with a ConfigError naming the key.
TEST(GridWorld, ConfigErrors) {
  PluginLoader loader;
  auto make = [&](const std::string& yaml) {
    ConfigNode cfg = ConfigNode::parse(yaml, "bad.yaml");
    PluginArgs a;
    a.config = &cfg;
    a.section = "simulator";
    return loader.create<Simulator>("grid", a);
  };
  try {
    make("cup: {home: [12, 1]}");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("simulator.cup.home"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make("cup: {topple_probabilty: 0.5}"), ConfigError);
  EXPECT_THROW(make("interactor: {delay: [300, 100]}"), ConfigError);
  EXPECT_THROW(make("eyes: {gaze: wander}"), ConfigError);
  for (const char* bad : {"tray: {cell: [10, 2]}", "tray: {cell: [2, 2]}", "tray: {cell: [1]}"}) {
    try {
      make(bad);
      FAIL() << bad << ": no error";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("simulator.tray.cell"), std::string::npos) << e.what();
    }
  }
  for (const char* bad : {"tray: {cell: [4, 2], delay: [300, 100]}", "tray: {delay: [-1, 5]}",
                          "tray: {delay: [5]}"}) {
    try {
      make(bad);
      FAIL() << bad << ": no error";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("simulator.tray.delay"), std::string::npos) << e.what();
    }
  }
}

// The message of the config error a grid world with section `yaml` ("test.yaml") raises; "" if
// none.
std::string error_of(const std::string& yaml) {
  try {
    test::make_plugin<Simulator>("grid", yaml, "simulator");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A knob the Bullet world has and this one lacks is an error that names this world and the key;
// the shared knobs read the same here (interactor.hand_cells off the grid is refused as there).
TEST(GridWorld, ABulletOnlyKnobIsAnErrorNamingTheWorld) {
  for (const auto& [yaml, expect] : std::initializer_list<std::pair<const char*, const char*>>{
           {"cup: {home_jitter: 0}",
            "test.yaml:1:7: unknown key 'home_jitter' in section 'simulator.cup': the grid world "
            "has no such knob"},
           {"interactor: {return_radii: 0.15}",
            "unknown key 'return_radii' in section 'simulator.interactor': the grid world has no "
            "such knob"},
           {"grasp_hold: upright",
            "unknown key 'grasp_hold' in section 'simulator': the grid world has no such knob"},
           {"interactor: {hand_cells: [0, 0, 10, 4]}",
            "simulator.interactor.hand_cells: cell (10, 4) is off the 10 x 5 grid"},
       }) {
    const std::string e = error_of(yaml);
    EXPECT_NE(e.find(expect), std::string::npos) << yaml << " -> '" << e << "'";
  }
}

// Integers beyond int range (cells, delays) and non-finite or huge coordinates are refused where
// the section is read, naming the file, line, column and key, instead of wrapping.
TEST(GridWorld, IntegersBeyondIntRangeAreRefusedWhereRead) {
  struct Case {
    const char* yaml;
    const char* expect;
  };
  for (const Case& c : {
           Case{"cup: {home: [3000000000, 2]}",
                "test.yaml:1:14: simulator.cup.home: value 3000000000"},
           Case{"tray: {cell: [2147483648, 0]}",
                "test.yaml:1:15: simulator.tray.cell: value 2147483648"},
           Case{"tray: {cell: [4294967296, 0]}", "simulator.tray.cell: value 4294967296"},
           Case{"interactor: {delay: [2147483648, 2147483648]}",
                "test.yaml:1:22: simulator.interactor.delay: value 2147483648"},
           Case{"interactor: {hand_cells: [0, 0, 4294967296, 1]}",
                "simulator.interactor.hand_cells"},
           Case{"eyes: {head: [0, .inf, 0.4]}", "simulator.eyes.head: value .inf is not a finite"},
           Case{"grid_origin: [1e308, 0, 0]", "simulator.grid_origin: value 1e308 is out of range"},
       }) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.yaml << " -> '" << e << "'";
  }
  // The largest int is read as it is (and then refused as off the grid, not wrapped).
  EXPECT_NE(error_of("cup: {home: [2147483647, 2]}").find("is off the"), std::string::npos);
}

// The scene holds the table, cup, hand, arm and two eyes 6.8 cm apart; the closed hand is taller;
// the interactor's arm appears only while it acts; a following gaze moves the eyes' view, a fixed
// one not.
TEST(GridWorld, Scene) {
  World w = make_world("interactor: {delay: [0, 0], hand_cells: [0, 0, 9, 4]}", 1, {3, 2});
  Simulator& s = *w.sim;
  SceneView sv;
  s.scene(sv);
  auto find = [&](const std::string& name) -> const Primitive* {
    for (const auto& p : sv.primitives)
      if (p.name == name) return &p;
    return nullptr;
  };
  ASSERT_TRUE(find("table") && find("cup") && find("hand") && find("arm"));
  EXPECT_FALSE(find("interactor_arm"));
  EXPECT_NEAR(find("table")->position.z() + find("table")->size.z(), 0.0, 1e-12);  // top at z = 0
  EXPECT_EQ(find("cup")->shape, Primitive::Shape::Cylinder);
  const double open_h = find("hand")->size.z();
  ASSERT_EQ(sv.cameras.size(), 2u);
  EXPECT_NEAR((sv.cameras[0].position - sv.cameras[1].position).norm(), 0.068, 1e-12);
  const Eigen::Vector3d fixed_target = sv.cameras[0].target;
  s.step(Action::HandClose);
  s.scene(sv);
  EXPECT_GT(find("hand")->size.z(), open_h);
  s.step(Action::West);  // topple, delay 0; the closed hand in the home cell keeps it waiting
  EXPECT_FALSE(s.ground_truth().interactor_active);
  s.step(Action::HandOpen);  // open: the interactor starts at once
  s.scene(sv);
  EXPECT_TRUE(s.ground_truth().interactor_active);
  ASSERT_TRUE(find("interactor_arm"));
  EXPECT_TRUE((sv.cameras[0].target - fixed_target).norm() < 1e-12);  // fixed gaze

  World f = make_world("eyes: {gaze: follow_pose}", 1, {0, 0});
  f.sim->scene(sv);
  const Eigen::Vector3d west = sv.cameras[0].target;
  steps(*f.sim, Action::East, 9);
  f.sim->scene(sv);
  EXPECT_GT(sv.cameras[0].target.x() - west.x(), 0.1);  // looks east with the hand
}

}  // namespace
}  // namespace skillab

namespace skillab {
namespace {

// The ground truth cup_occluded: the hand just south of the upright cup, between the eyes and the
// cup, hides most of it; in the far south-east corner nothing of it.
TEST(GridWorld, CupOccludedByTheArmInFrontOfIt) {
  World w = make_world("");
  test::expect_arm_in_front_occludes_cup(*w.sim);
}

}  // namespace
}  // namespace skillab
