// Unit tests of the curiosity loop's two pure decisions (curiosity_rules.hpp): the freezing
// decision and the active-option set, on hand-computed cases. The modules here need no plugins:
// with the `split` levels the freezing rule reads only the module's recent outputs and bookkeeping.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <initializer_list>
#include <utility>
#include <vector>

#include "skillab/pipeline/curiosity_rules.hpp"

using namespace skillab::pipeline;

namespace {

// A module that passes the freezing rule of `settings()`: 20 recent outputs, 10 at y = 0 and then
// 10 at y = 2 (two levels 2 apart, each holding half, one switch in 19 steps), a smoothed error of
// 0.1 < δ and 100 trained samples.
Module two_level_module() {
  Module m;
  m.trained = 100;
  m.smoothed_started = true;
  m.smoothed_error = 0.1;
  for (int t = 0; t < 20; ++t) m.recent.push_back(Eigen::VectorXd::Constant(1, t < 10 ? 0.0 : 2.0));
  return m;
}

CuriositySettings settings() {
  CuriositySettings cs;
  cs.delta = 0.3;
  cs.min_samples = 50;
  cs.min_share = 0.1;
  cs.min_separation = 1.0;
  cs.min_contrast = 5.0;
  cs.max_flip_rate = 0.2;
  cs.min_option_share = 0.8;
  cs.levels = LevelSource::Split;
  return cs;
}

std::deque<int> options_of(std::initializer_list<std::pair<int, int>> runs) {
  std::deque<int> d;
  for (const auto& [option, count] : runs)
    d.insert(d.end(), static_cast<std::size_t>(count), option);
  return d;
}

OptionSpec option(const char* name, int after_modules) {
  OptionSpec o;
  o.name = name;
  o.after_modules = after_modules;
  return o;
}

}  // namespace

// The main option is the most frequent one, ties go to the lowest index, and no outputs make every
// option tie at a share of 0.
TEST(CuriosityRules, MainOptionCountsTheRecentOutputs) {
  const MainOption m = main_option({0, 1, 1, 2, 1}, 3);
  EXPECT_EQ(m.option, 1);
  EXPECT_DOUBLE_EQ(m.share, 3.0 / 5);
  const MainOption tie = main_option({2, 1, 1, 2}, 3);
  EXPECT_EQ(tie.option, 1);
  EXPECT_DOUBLE_EQ(tie.share, 0.5);
  const MainOption none = main_option({}, 3);
  EXPECT_EQ(none.option, 0);
  EXPECT_EQ(none.share, 0.0);
  EXPECT_EQ(main_option({}, 0).option, -1);
}

// A two-level module trained on one option's stream freezes, but not on a gated iteration, not
// while the run counts down after its target, and not when its smoothed error is at δ.
TEST(CuriosityRules, FreezesOnOneStreamOnlyOnATrainedIteration) {
  const Module m = two_level_module();
  const std::deque<int> one = options_of({{0, 20}});
  const FreezeCheck c = freeze_decision(m, one, 2, settings(), false, false);
  EXPECT_TRUE(c.ok) << c.reason;
  EXPECT_DOUBLE_EQ(c.separation, 2.0);
  EXPECT_DOUBLE_EQ(c.low_share, 0.5);
  EXPECT_DOUBLE_EQ(c.flip_rate, 1.0 / 19);
  EXPECT_FALSE(freeze_decision(m, one, 2, settings(), true, false).ok);
  EXPECT_FALSE(freeze_decision(m, one, 2, settings(), false, true).ok);
  Module tired = two_level_module();
  tired.smoothed_error = 0.3;  // the rule wants it below δ = 0.3
  EXPECT_FALSE(freeze_decision(tired, one, 2, settings(), false, false).ok);
}

// Two levels that are two streams ("which stream": the low outputs all from option 0, the high all
// from option 1) do not freeze: at min_option_share 0.8 the main option holds only half, and at 0.5
// that option's own outputs all sit on one level (high share 0 < min_share 0.1).
TEST(CuriosityRules, AStreamIdentityFeatureDoesNotFreeze) {
  const Module m = two_level_module();
  const std::deque<int> two = options_of({{0, 10}, {1, 10}});
  EXPECT_FALSE(freeze_decision(m, two, 2, settings(), false, false).ok);
  CuriositySettings lenient = settings();
  lenient.min_option_share = 0.5;
  EXPECT_FALSE(freeze_decision(m, two, 2, lenient, false, false).ok);
  // Without the within-option test (fewer option entries than outputs) the same module would pass.
  const std::deque<int> partial = options_of({{0, 10}, {1, 9}});
  EXPECT_TRUE(freeze_decision(m, partial, 2, lenient, false, false).ok);
}

// A module whose main option holds exactly min_option_share (16 of 20) and shows both levels in its
// own outputs (10 low, 6 high: shares 0.625 / 0.375, one switch in 15) freezes.
TEST(CuriosityRules, BothLevelsWithinTheMainOptionFreeze) {
  const Module m = two_level_module();
  const std::deque<int> mostly = options_of({{0, 16}, {1, 4}});
  EXPECT_DOUBLE_EQ(main_option(mostly, 2).share, 0.8);
  EXPECT_TRUE(freeze_decision(m, mostly, 2, settings(), false, false).ok);
  // One more output of option 1 puts the main option below min_option_share.
  const std::deque<int> mixed = options_of({{0, 15}, {1, 5}});
  EXPECT_FALSE(freeze_decision(m, mixed, 2, settings(), false, false).ok);
}

// The information probe is the last guard: it is asked only when every other test passed, a
// value below min_information refuses the candidate (to be replaced), and at or above it the module
// freezes with the value recorded; NaN is refused; min_information 0 never asks.
TEST(CuriosityRules, InformationProbeIsTheLastGuard) {
  const Module m = two_level_module();
  const std::deque<int> one = options_of({{0, 20}});
  CuriositySettings cs = settings();
  cs.min_information = 0.1;
  int asked = 0;
  auto probe = [&asked](double v) {
    return [&asked, v] {
      ++asked;
      return v;
    };
  };
  FreezeCheck c = freeze_decision(m, one, 2, cs, false, false, probe(0.05));
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(c.refuse);
  EXPECT_DOUBLE_EQ(c.information, 0.05);
  EXPECT_NE(c.reason.find("information"), std::string::npos) << c.reason;
  c = freeze_decision(m, one, 2, cs, false, false, probe(0.1));
  EXPECT_TRUE(c.ok) << c.reason;
  EXPECT_FALSE(c.refuse);
  EXPECT_DOUBLE_EQ(c.information, 0.1);
  EXPECT_EQ(asked, 2);
  // NaN (constant on the fresh steps) is refused: it tells nothing about the option's stream.
  c = freeze_decision(m, one, 2, cs, false, false, probe(std::nan("")));
  EXPECT_TRUE(c.refuse);
  EXPECT_NE(c.reason.find("constant"), std::string::npos) << c.reason;
  asked = 2;
  // Not asked when an earlier test fails (a mix of streams), on a gated window, or at
  // min_information 0.
  EXPECT_FALSE(
      freeze_decision(m, options_of({{0, 10}, {1, 10}}), 2, cs, false, false, probe(1.0)).ok);
  EXPECT_FALSE(freeze_decision(m, one, 2, cs, true, false, probe(1.0)).ok);
  cs.min_information = 0.0;
  EXPECT_TRUE(freeze_decision(m, one, 2, cs, false, false, probe(0.0)).ok);
  EXPECT_EQ(asked, 2);
}

// An option joins the internal state set once Φ holds its after_modules modules, and with
// assign_options leaves it once a module of Φ was learned on it; a loaded module whose option is
// not in this run (-1) assigns nothing.
TEST(CuriosityRules, WantedOptionsFollowPhi) {
  const std::vector<OptionSpec> opts = {option("walk", 0), option("explore", 1), option("noise", 0),
                                        option("late", 2)};
  EXPECT_EQ(wanted_options(opts, {}, true), (std::vector<int>{0, 2}));
  EXPECT_EQ(wanted_options(opts, {0}, true), (std::vector<int>{1, 2}));
  EXPECT_EQ(wanted_options(opts, {0}, false), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(wanted_options(opts, {-1}, true), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(wanted_options(opts, {0, 2}, true), (std::vector<int>{1, 3}));
  EXPECT_TRUE(option_assigned(2, {0, 2}, true));
  EXPECT_FALSE(option_assigned(2, {0, 2}, false));
  EXPECT_FALSE(option_assigned(1, {0, 2}, true));
}

// An option made from the K-th skill joins only once K skills exist, whatever after_modules says.
TEST(CuriosityRules, SkillOptionsWaitForTheirSkill) {
  std::vector<OptionSpec> opts = {option("walk", 0), option("near_first", 0),
                                  option("near_second", 0)};
  opts[1].skill = 1;
  opts[2].skill = 2;
  EXPECT_EQ(wanted_options(opts, {}, true), (std::vector<int>{0}));
  EXPECT_EQ(wanted_options(opts, {0}, true, 1), (std::vector<int>{1}));
  EXPECT_EQ(wanted_options(opts, {0, 1}, true, 2), (std::vector<int>{2}));
  EXPECT_EQ(wanted_options(opts, {0, 1}, false, 2), (std::vector<int>{0, 1, 2}));
}

// A skill_biased_explore option joins only once it is bound to its skill's reward cell: a skill
// that earned no reward leaves it unbound, and it stays out although the skill exists.
TEST(CuriosityRules, UnboundSkillOptionsStayOut) {
  std::vector<OptionSpec> opts = {option("walk", 0), option("explore", 0)};
  opts[1].skill = 1;
  opts[1].kind = OptionKind::BiasedExplore;
  opts[1].bound = false;
  EXPECT_EQ(wanted_options(opts, {0}, true, 1), (std::vector<int>{}));
  opts[1].bound = true;
  EXPECT_EQ(wanted_options(opts, {0}, true, 1), (std::vector<int>{1}));
}

// Options that only join are appended to the state set (the agent's indices stay valid); when an
// option leaves, the state set becomes the wanted options (the agent starts over); when none is
// wanted, nothing is left.
TEST(CuriosityRules, ActiveOptionsChangeAfterAFreeze) {
  const ActiveChange join = change_active_options({0, 2}, {0, 1, 2});
  EXPECT_FALSE(join.restart());
  EXPECT_EQ(join.joined, (std::vector<int>{1}));
  EXPECT_TRUE(join.left.empty());
  EXPECT_EQ(join.active, (std::vector<int>{0, 2, 1}));

  const ActiveChange swap = change_active_options({0, 2}, {1, 2});
  EXPECT_TRUE(swap.restart());
  EXPECT_EQ(swap.joined, (std::vector<int>{1}));
  EXPECT_EQ(swap.left, (std::vector<int>{0}));
  EXPECT_EQ(swap.active, (std::vector<int>{1, 2}));

  const ActiveChange same = change_active_options({0, 1}, {0, 1});
  EXPECT_FALSE(same.restart());
  EXPECT_EQ(same.active, (std::vector<int>{0, 1}));

  const ActiveChange done = change_active_options({0}, {});
  EXPECT_TRUE(done.restart());
  EXPECT_TRUE(done.active.empty());
}
