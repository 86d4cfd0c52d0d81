// Unit tests of skill reuse: the options made from a learned skill, against hand-computed cases.
#include <gtest/gtest.h>

#include <algorithm>

#include <memory>
#include <stdexcept>

#include "skillab/config.hpp"
#include "skillab/encoder.hpp"
#include "skillab/pipeline/settings.hpp"
#include "skillab/pipeline/skill_options.hpp"
#include "skillab/renderer.hpp"
#include "skillab/simulator.hpp"

using namespace skillab;
using namespace skillab::pipeline;

namespace {

// A 4 x 3 skill with the hand in its state and no reward anywhere yet.
Skill empty_skill() {
  Skill k;
  k.id = 7;
  k.space = AugmentedSpace{4, 3, 2};
  const std::size_t n = static_cast<std::size_t>(k.space.states()) * kNumActions;
  k.rewards.assign(n, 0.0);
  k.visits.assign(n, 0);
  k.policy.assign(static_cast<std::size_t>(k.space.states()), static_cast<int>(Action::East));
  k.quantizer.kind = Quantizer::Kind::Threshold;
  k.quantizer.low = Eigen::VectorXd::Constant(1, -1.0);
  k.quantizer.high = Eigen::VectorXd::Constant(1, 1.0);
  return k;
}

void set(Skill& k, GridCell c, bool closed, int fs, Action a, double reward, std::int64_t visits) {
  const std::size_t i =
      static_cast<std::size_t>(k.space.index(c, closed, fs)) * kNumActions + static_cast<int>(a);
  k.rewards[i] = reward;
  k.visits[i] = visits;
}

// A 4 x 1 corridor: the hand moves east and west; the scene's time carries the hand's column.
class CorridorSim final : public Simulator {
 public:
  const KinematicModel& kinematics() const override { throw std::logic_error("not used"); }
  void set_roadmap(const Roadmap&) override {}
  using Simulator::reset;
  void reset(GridCell start, bool) override { cell_ = start; }
  void step(Action a) override {
    const GridCell to = neighbour(cell_, a);
    if (to.x >= 0 && to.x < 4 && to.y == 0) cell_ = to;
  }
  GridCell hand_cell() const override { return cell_; }
  void scene(SceneView& out) const override { out.time = cell_.x; }
  GroundTruth ground_truth() const override { return {}; }

 private:
  GridCell cell_{0, 0};
};

// One pixel: +1 once the hand is in column 2 or east of it, else −1.
class SignRenderer final : public Renderer {
 public:
  ImageSpec spec() const override { return {1, 1, 1}; }
  void render(const SceneView& scene, Eigen::Ref<Eigen::VectorXf> out) override {
    out(0) = scene.time >= 2.0 ? 1.0f : -1.0f;
  }
};

// y = x.
class IdentityEncoder final : public Encoder {
 public:
  void initialize(int) override {}
  int input_dim() const override { return 1; }
  int output_dim() const override { return 1; }
  Eigen::VectorXd update(const Eigen::Ref<const Eigen::VectorXf>& x, bool) override {
    return encode(x);
  }
  Eigen::VectorXd encode(const Eigen::Ref<const Eigen::VectorXf>& x) const override {
    return x.cast<double>();
  }
  double progress() const override { return 0.0; }
  void save(std::ostream&) const override {}
  void load(std::istream&) override {}
};

}  // namespace

// The reward is credited to both cells of each rewarded transition (one cell when it stays),
// weighted by its visits, from every hand and feature state; negative rewards earn nothing.
TEST(SkillOptions, EarnedRewardOnBothCellsOfATransition) {
  Skill k = empty_skill();
  set(k, {1, 1}, false, 0, Action::East, 0.5, 4);       // 2.0 to (1, 1) and (2, 1)
  set(k, {2, 2}, true, 1, Action::South, 0.25, 4);      // 1.0 to (2, 2) and (2, 1)
  set(k, {3, 1}, true, 0, Action::East, 1.0, 1);        // off the grid: 1.0 to (3, 1) once
  set(k, {0, 0}, false, 0, Action::HandClose, 0.5, 2);  // 1.0 to (0, 0) once
  set(k, {0, 2}, false, 0, Action::North, -3.0, 10);    // ignored
  const std::vector<double> e = earned_reward_by_cell(k);
  ASSERT_EQ(e.size(), 12u);
  EXPECT_DOUBLE_EQ(e[1 * 4 + 1], 2.0);
  EXPECT_DOUBLE_EQ(e[1 * 4 + 2], 3.0);
  EXPECT_DOUBLE_EQ(e[2 * 4 + 2], 1.0);
  EXPECT_DOUBLE_EQ(e[1 * 4 + 3], 1.0);
  EXPECT_DOUBLE_EQ(e[0], 1.0);
  double total = 0.0;
  for (double v : e) total += v;
  EXPECT_DOUBLE_EQ(total, 8.0);
  EXPECT_EQ(skill_reward_cell(k), (GridCell{2, 1}));
}

// A skill whose model earned no reward (none at all, or only a penalty) has no cell to start near,
// and the error names the skill and says why.
TEST(SkillOptions, NoRewardNoCell) {
  const auto message = [](const Skill& k) -> std::string {
    try {
      const GridCell c = skill_reward_cell(k);
      return "(no error: cell " + std::to_string(c.x) + ", " + std::to_string(c.y) + ")";
    } catch (const std::runtime_error& e) {
      return e.what();
    }
  };
  Skill none = empty_skill();
  Skill penalty = empty_skill();
  set(penalty, {1, 1}, false, 0, Action::East, -1.0, 3);
  for (const Skill* k : {&none, &penalty})
    EXPECT_EQ(message(*k), "skill 7 earned no reward in its model: no cell to start near");
}

// Binding gives a skill_biased_explore option the skill's reward cell as its centre; a configured
// option and a chunk option are unchanged.
TEST(SkillOptions, BindSetsTheCentre) {
  Skill k = empty_skill();
  set(k, {2, 2}, false, 0, Action::HandClose, 1.0, 5);  // at (2, 2)
  OptionSpec biased;
  biased.kind = OptionKind::BiasedExplore;
  biased.skill = 1;
  biased.bound = false;
  biased.center = {0, 0};
  const OptionSpec b = bind_option_to_skill(biased, k);
  EXPECT_TRUE(b.bound);
  EXPECT_EQ(b.center, (GridCell{2, 2}));
  EXPECT_TRUE(b.in_region({3, 1}));
  EXPECT_FALSE(b.in_region({0, 0}));
  OptionSpec configured;
  configured.kind = OptionKind::BiasedExplore;
  configured.center = {0, 1};
  EXPECT_EQ(bind_option_to_skill(configured, k).center, (GridCell{0, 1}));
}

// A chunk follows the skill's policy until the feature state changes, then gives no action.
TEST(SkillOptions, ChunkRunsThePolicyUntilTheFeatureChanges) {
  Skill k = empty_skill();
  k.timeout = 10;
  k.policy[static_cast<std::size_t>(k.space.index({1, 0}, true, 0))] =
      static_cast<int>(Action::HandOpen);
  SkillChunk chunk(k);
  EXPECT_FALSE(chunk.next({0, 0}, false).has_value());  // not started
  chunk.start(Eigen::VectorXd::Constant(1, -0.9));
  EXPECT_EQ(chunk.next({0, 0}, false), Action::East);
  EXPECT_EQ(chunk.next({1, 0}, true), Action::HandOpen);
  chunk.observe(Eigen::VectorXd::Constant(1, -0.8));
  EXPECT_TRUE(chunk.running());
  chunk.observe(Eigen::VectorXd::Constant(1, 0.9));  // the feature state changes: the skill ends
  EXPECT_FALSE(chunk.running());
  EXPECT_FALSE(chunk.next({1, 0}, false).has_value());
  EXPECT_EQ(chunk.steps(), 2);
}

// A chunk whose feature never changes ends at the skill's time-out.
TEST(SkillOptions, ChunkEndsAtTheTimeout) {
  Skill k = empty_skill();
  k.timeout = 3;
  SkillChunk chunk(k);
  chunk.start(Eigen::VectorXd::Constant(1, -1.0));
  for (int i = 0; i < 2; ++i) chunk.observe(Eigen::VectorXd::Constant(1, -1.0));
  EXPECT_TRUE(chunk.running());
  chunk.observe(Eigen::VectorXd::Constant(1, -1.0));
  EXPECT_FALSE(chunk.running());
}

// A chunk ends when a step brings it back to a state it was in (its policy would loop): at once
// for a move into the grid's edge, after two steps for an east-west shuttle; a closing hand is a
// new state and the chunk goes on.
TEST(SkillOptions, ChunkEndsWhenItComesBackToAState) {
  Skill k = empty_skill();
  k.timeout = 10;
  const Eigen::VectorXd y = Eigen::VectorXd::Constant(1, -1.0);
  auto step = [](GridCell from, GridCell to, bool closed_to = false) {
    StepRecord r;
    r.from = from;
    r.to = to;
    r.hand_to = closed_to;
    return r;
  };
  SkillChunk edge(k);
  edge.start(y);
  edge.observe(y, step({0, 0}, {1, 0}));
  EXPECT_TRUE(edge.running());
  edge.observe(y, step({1, 0}, {1, 0}));  // pushed into the edge: the same state
  EXPECT_FALSE(edge.running());
  EXPECT_EQ(edge.steps(), 2);

  SkillChunk shuttle(k);
  shuttle.start(y);
  shuttle.observe(y, step({1, 1}, {2, 1}));
  shuttle.observe(y, step({2, 1}, {3, 1}));
  EXPECT_TRUE(shuttle.running());
  shuttle.observe(y, step({3, 1}, {2, 1}));  // back to (2, 1): the loop
  EXPECT_FALSE(shuttle.running());
  EXPECT_EQ(shuttle.steps(), 3);

  SkillChunk closing(k);
  closing.start(y);
  closing.observe(y, step({1, 0}, {1, 0}, true));  // the same cell, the hand now closed
  EXPECT_TRUE(closing.running());
  // The plain observe() (no step given) keeps only the skill's own termination.
  SkillChunk plain(k);
  plain.start(y);
  for (int i = 0; i < 9; ++i) plain.observe(y);
  EXPECT_TRUE(plain.running());
}

// A chunk option starts its skill inside the skill's initiation set: from a cell outside it the
// execution first opens the hand and walks into one of its cells; from inside, or for a skill whose
// initiation set is every cell, there is no approach.
TEST(SkillOptions, ChunkOptionWalksIntoItsSkillsInitiationSet) {
  Skill k = empty_skill();  // 4 x 3 cells
  k.initiation.assign(static_cast<std::size_t>(k.space.states()), 0);
  for (int fs = 0; fs < 2; ++fs)
    k.initiation[static_cast<std::size_t>(k.space.index({3, 2}, true, fs))] = 1;
  const std::vector<char> cells = skill_start_cells(k);
  ASSERT_EQ(cells.size(), 12u);
  EXPECT_EQ(std::count(cells.begin(), cells.end(), 1), 1);
  EXPECT_EQ(cells[2 * 4 + 3], 1);
  OptionSpec o;
  o.name = "chunk";
  o.chunk = true;
  o.skill = 1;
  o.start_cells = cells;
  Rng rng(2);
  const std::vector<Action> p = approach_actions(o, {0, 0}, 4, 3, rng);
  const std::vector<Action> want{Action::HandOpen, Action::East,  Action::East,
                                 Action::East,     Action::North, Action::North};
  EXPECT_EQ(p, want);
  EXPECT_TRUE(approach_actions(o, {3, 2}, 4, 3, rng).empty());
  k.initiation.assign(k.initiation.size(), 1);
  o.start_cells = skill_start_cells(k);
  EXPECT_TRUE(approach_actions(o, {0, 0}, 4, 3, rng).empty());
  k.initiation.assign(k.initiation.size(), 0);  // an empty set: start anywhere
  EXPECT_TRUE(skill_start_cells(k).empty());
}

// The two kinds read from YAML: the skill's ordinal, no configured centre, and an option list made
// only of skill options is refused (nothing could be explored before the first skill).
TEST(SkillOptions, ReadFromConfig) {
  const PipelineSettings s = read_settings(ConfigNode::parse(
      "options:\n"
      "  - {name: walk, kind: random_walk}\n"
      "  - {name: near, kind: skill_biased_explore, skill: 2, radius: 1, hand_rule: carry}\n"
      "  - {name: chunk, kind: skill_chunk_explore, timeout: 25}\n",
      "t.yaml"));
  ASSERT_EQ(s.options.size(), 3u);
  EXPECT_EQ(s.options[1].kind, OptionKind::BiasedExplore);
  EXPECT_EQ(s.options[1].skill, 2);
  EXPECT_FALSE(s.options[1].bound);
  EXPECT_TRUE(s.options[1].carry);
  EXPECT_EQ(option_kind_label(s.options[1]), "skill_biased_explore");
  EXPECT_EQ(s.options[2].kind, OptionKind::RandomWalk);
  EXPECT_EQ(s.options[2].skill, 1);
  EXPECT_TRUE(s.options[2].chunk);
  EXPECT_EQ(option_kind_label(s.options[2]), "skill_chunk_explore");
  EXPECT_TRUE(s.options[2].approach_hand_open);  // its walk into the skill's set opens the hand
  EXPECT_EQ(option_kind_label(s.options[0]), "random_walk");
  const PipelineSettings keep =
      read_settings(ConfigNode::parse("options:\n  - {kind: random_walk}\n"
                                      "  - {kind: skill_chunk_explore, approach_hand: keep}\n",
                                      "t.yaml"));
  EXPECT_FALSE(keep.options[1].approach_hand_open);
  EXPECT_THROW(read_settings(ConfigNode::parse(
                   "options:\n  - {kind: skill_biased_explore, skill: 1, center: [2, 2]}\n"
                   "  - {kind: random_walk}\n",
                   "t.yaml")),
               ConfigError);
  EXPECT_THROW(
      read_settings(ConfigNode::parse("options:\n  - {kind: skill_chunk_explore}\n", "t.yaml")),
      ConfigError);
}

// A chunk option's execution walks the skill's policy (east, east) until the feature changes at
// column 2, then hands over to the option's own rule (here: only west is allowed by its weights).
TEST(SkillOptions, ChunkExecutionRunsTheSkillThenExplores) {
  Skill k = empty_skill();
  k.space = AugmentedSpace{4, 1, 2};
  k.policy.assign(static_cast<std::size_t>(k.space.states()), static_cast<int>(Action::East));
  k.timeout = 10;
  OptionSpec o;
  o.name = "chunk";
  o.kind = OptionKind::RandomWalk;
  o.skill = 1;
  o.chunk = true;
  o.action_weights = {0, 0, 0, 1, 0, 0};  // after the chunk: west only
  World world(std::make_shared<CorridorSim>(), std::make_shared<SignRenderer>(), 4, 1);
  world.reset({0, 0});
  IdentityEncoder enc;
  OptionExecution exec(o, &k, &enc);
  exec.begin(world);
  Rng rng(1);
  std::vector<Action> taken;
  for (int t = 0; t < 4; ++t) {
    StepRecord r;
    r.from = world.cell();
    const Action a = exec.next(world, rng);
    taken.push_back(a);
    world.step(a);
    r.to = world.cell();
    exec.after_step(world.observe(), r);
  }
  EXPECT_EQ(taken, (std::vector<Action>{Action::East, Action::East, Action::West, Action::West}));
  EXPECT_FALSE(exec.in_chunk());
  EXPECT_EQ(world.cell(), (GridCell{0, 0}));
  // Without its skill a chunk option cannot run.
  EXPECT_THROW(OptionExecution(o, nullptr, nullptr), std::logic_error);
}

// The robot's hand memory: closing starts "closed on the spot", a move to another cell makes it
// "moved since it closed", a blocked move does not, and opening or a reset clears it.
TEST(SkillOptions, HandCommandRemembersAMoveSinceClosing) {
  World world(std::make_shared<CorridorSim>(), std::make_shared<SignRenderer>(), 4, 1);
  world.reset({0, 0});
  world.step(Action::HandClose);
  EXPECT_TRUE(world.hand().closed);
  EXPECT_FALSE(world.hand().moved);
  world.step(Action::West);  // off the corridor: the arm stays
  EXPECT_FALSE(world.hand().moved);
  world.step(Action::East);
  EXPECT_TRUE(world.hand().moved);
  world.step(Action::HandClose);  // already closed: nothing changes
  EXPECT_TRUE(world.hand().moved);
  EXPECT_EQ(world.hand().closed_at, (GridCell{0, 0}));
  world.step(Action::HandOpen);
  EXPECT_FALSE(world.hand().closed);
  EXPECT_FALSE(world.hand().moved);
  world.step(Action::East);  // an open hand that moves is not "moved"
  EXPECT_FALSE(world.hand().moved);
  world.reset({1, 0}, true);
  EXPECT_TRUE(world.hand().closed);
  EXPECT_FALSE(world.hand().moved);
}
