// End-to-end tests of options a run can never make available (grid world): `skillab validate` and
// `skillab run` refuse an option made from a skill the run can never have, or waiting for more
// modules than it freezes, at the key that says so; when only the run can tell (no target), the
// run says so in run.log and summary.json.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support.hpp"

namespace fs = std::filesystem;

namespace {

using skillab::test::read_text;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

bool grid_built(const fs::path& bin) {
  for (const char* p :
       {"skillab_simulator_grid.so", "skillab_renderer_sketch.so", "skillab_roadmap_grid_trm.so",
        "skillab_encoder_incsfa.so", "skillab_clusterer_roc.so", "skillab_learner_lspi.so"})
    if (!fs::exists(bin.parent_path().parent_path() / "lib" / "skillab" / "plugins" / p))
      return false;
  return true;
}

// A grid experiment whose second option is made from skill `skill` (line 6, column 5 holds the
// `skill:` key), with `curiosity` as its curiosity section.
std::string experiment(int skill, const std::string& curiosity) {
  return "defaults: {simulator: grid, renderer: sketch, roadmap: grid_trm, encoder: incsfa,\n"
         "           clusterer: roc, learner: lspi}\n"
         "options:\n"
         "  - {name: random_walk, kind: random_walk}\n"
         "  - name: explore_cup\n"
         "    skill: " +
         std::to_string(skill) +
         "\n"
         "    kind: skill_biased_explore\n"
         "    after_modules: 0\n"
         "curiosity: " +
         curiosity +
         "\n"
         "output: {figures: false}\n";
}

class UnreachableOption : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!grid_built(bin_)) GTEST_SKIP() << "the grid-world plugins are not built";
  }
  skillab::test::ShellResult skillab(const std::string& args) const {
    return skillab::test::run_shell("cd " + dir_.path.string() +
                                    " && SKILLAB_CACHE_DIR=" + (dir_.path / "cache").string() +
                                    " " + bin_.string() + " " + args);
  }

  fs::path bin_ = skillab::test::skillab_binary();
  skillab::test::TempDir dir_{"skillab-unreachable"};
};

}  // namespace

// skill: 7 with target_modules: 1 and nothing loaded: validate and run exit 2 at the `skill:` key
// (run writes nothing); skill: 1 validates; an override that raises the skill is refused at the
// override; after_modules beyond what the run can freeze and skills.build: false are refused too.
TEST_F(UnreachableOption, RefusedAtTheSkillKey) {
  const fs::path f = dir_.write("exp.yaml", experiment(7, "{target_modules: 1}"));
  auto r = skillab("validate " + f.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, f.string() + ":6:5: options[1] 'explore_cup': skill 7 can never exist"))
      << r.output;
  EXPECT_TRUE(has(r.output,
                  "starts with 0 skills (abstractions.load loads nothing) and builds "
                  "at most 1 more (one per new module, curiosity.target_modules: 1)"))
      << r.output;
  EXPECT_TRUE(has(r.output, "make it from skill 1 or lower")) << r.output;
  r = skillab("run " + f.string() + " --out " + (dir_.path / "run").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, f.string() + ":6:5: options[1] 'explore_cup': skill 7")) << r.output;
  EXPECT_FALSE(fs::exists(dir_.path / "run"));

  const fs::path ok = dir_.write("ok.yaml", experiment(1, "{target_modules: 1}"));
  r = skillab("validate " + ok.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = skillab("validate " + ok.string() + " options.1.skill=2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "override `options.1.skill=2`: options[1] 'explore_cup': skill 2"))
      << r.output;
  r = skillab("validate " + ok.string() + " ++skills.build=false");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "builds none (skills.build: false)")) << r.output;
  r = skillab("validate " + ok.string() + " options.1.after_modules=3");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output,
                  "override `options.1.after_modules=3`: options[1] 'explore_cup': "
                  "after_modules 3 can never be reached"))
      << r.output;
}

// With no target (target_modules: 0) only the run can tell: a run that ends without skill 7 says
// in run.log and summary.json that the option never joined, and why.
TEST_F(UnreachableOption, ReportedByTheRunWhenOnlyItCanTell) {
  const fs::path f = dir_.write(
      "exp.yaml", experiment(7, "{target_modules: 0, max_samples: 2000, min_samples: 2000}"));
  const fs::path out = dir_.path / "run";
  const auto r = skillab("run " + f.string() + " --no-progress --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string reason = "it is made from skill 7 and the run has 0 skills";
  EXPECT_TRUE(has(read_text(out / "run.log"),
                  "option 'explore_cup' never joined the internal state set: " + reason))
      << read_text(out / "run.log");
  EXPECT_TRUE(has(read_text(out / "summary.json"), "\"never_joined\": \"" + reason + "\""))
      << read_text(out / "summary.json");
}

// Skills loaded with abstractions.load count: after a topple run with one skill, an option made
// from skill 2 validates (1 loaded + 1 new) and one made from skill 3 is refused, naming the loaded
// skill.
TEST_F(UnreachableOption, LoadedSkillsCount) {
  const fs::path first = dir_.path / "topple";
  const auto t = skillab(std::string("run ") + SKILLAB_SOURCE_DIR +
                         "/configs/experiment/topple.yaml simulator=grid renderer=sketch "
                         "roadmap=grid_trm output.figures=false evaluation.enabled=false "
                         "--no-progress --out " +
                         first.string());
  ASSERT_EQ(t.exit_code, 0) << t.output;
  ASSERT_TRUE(fs::exists(first / "skills" / "skill_1")) << t.output;
  const fs::path f = dir_.write("exp.yaml", experiment(2, "{target_modules: 1}"));
  const std::string load = " ++abstractions.load=" + first.string();
  auto r = skillab("validate " + f.string() + load);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = skillab("validate " + f.string() + load + " options.1.skill=3");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output,
                  "skill 3 can never exist: the run starts with 1 skill (from "
                  "abstractions.load) and builds at most 1 more"))
      << r.output;
}
