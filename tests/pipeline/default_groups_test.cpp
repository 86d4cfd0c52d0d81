// Shows that the pipeline's group files (configs/curiosity, skills, evaluation and output/
// default.yaml) hold the code's defaults, key for key: an experiment that picks them runs with the
// same settings as one that names nothing, and every key is there for an override to change.
#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>

#include "skillab/compose.hpp"
#include "skillab/pipeline/settings.hpp"
#include "support.hpp"

namespace skillab::pipeline {
namespace {

// Writes configs/experiment/e.yaml with `yaml` into `dir`, beside copies of the source tree's
// `default.yaml` of every group in `groups`; returns the experiment file.
std::filesystem::path experiment_with_groups(const test::TempDir& dir, const std::string& yaml,
                                             std::initializer_list<const char*> groups) {
  for (const char* g : groups) {
    const auto to = dir.path / "configs" / g / "default.yaml";
    std::filesystem::create_directories(to.parent_path());
    std::filesystem::copy_file(
        std::filesystem::path(SKILLAB_SOURCE_DIR) / "configs" / g / "default.yaml", to);
  }
  return dir.write("configs/experiment/e.yaml", yaml);
}

PipelineSettings settings_of(const std::string& yaml) {
  test::TempDir dir("skillab-default-groups");
  const auto file =
      experiment_with_groups(dir, yaml, {"curiosity", "skills", "evaluation", "output"});
  return read_settings(resolve_config(file, {}).root);
}

TEST(DefaultGroups, HoldTheCodesDefaults) {
  const PipelineSettings code = settings_of("options: [{kind: random_walk}]\n");
  const PipelineSettings files = settings_of(
      "defaults: {curiosity: default, skills: default, evaluation: default, output: default}\n"
      "options: [{kind: random_walk}]\n");
  const CuriositySettings &a = code.curiosity, &b = files.curiosity;
  EXPECT_EQ(a.delta, b.delta);
  EXPECT_EQ(a.gate_delta, b.gate_delta);
  EXPECT_EQ(a.assign_options, b.assign_options);
  EXPECT_EQ(a.stream_reward, b.stream_reward);
  EXPECT_EQ(a.progress_reward, b.progress_reward);
  EXPECT_EQ(a.order_reward, b.order_reward);
  EXPECT_EQ(a.progress_windows, b.progress_windows);
  EXPECT_EQ(a.per_stream_modules, b.per_stream_modules);
  EXPECT_EQ(a.eta, b.eta);
  EXPECT_EQ(a.epsilon, b.epsilon);
  EXPECT_EQ(a.epsilon_decay, b.epsilon_decay);
  EXPECT_EQ(a.epsilon_min, b.epsilon_min);
  EXPECT_EQ(a.epsilon_reset, b.epsilon_reset);
  EXPECT_EQ(a.min_information, b.min_information);
  EXPECT_EQ(a.information_window, b.information_window);
  EXPECT_EQ(a.information_given_abstractions, b.information_given_abstractions);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_EQ(a.error_smoothing, b.error_smoothing);
  EXPECT_EQ(a.min_samples, b.min_samples);
  EXPECT_EQ(a.structure_window, b.structure_window);
  EXPECT_EQ(a.min_share, b.min_share);
  EXPECT_EQ(a.min_separation, b.min_separation);
  EXPECT_EQ(a.min_option_share, b.min_option_share);
  EXPECT_EQ(a.max_flip_rate, b.max_flip_rate);
  EXPECT_EQ(a.min_contrast, b.min_contrast);
  EXPECT_EQ(a.levels, b.levels);
  EXPECT_EQ(a.restart_samples, b.restart_samples);
  EXPECT_EQ(a.max_samples, b.max_samples);
  EXPECT_EQ(a.target_modules, b.target_modules);
  EXPECT_EQ(a.extra_iterations, b.extra_iterations);
  EXPECT_EQ(a.start.has_value(), b.start.has_value());
  const SkillSettings &k = code.skills, &l = files.skills;
  EXPECT_EQ(k.build, l.build);
  EXPECT_EQ(k.quantizer, l.quantizer);
  EXPECT_EQ(k.hysteresis, l.hysteresis);
  EXPECT_EQ(k.reward, l.reward);
  EXPECT_EQ(k.terminal, l.terminal);
  EXPECT_EQ(k.hand_state, l.hand_state);
  EXPECT_EQ(k.hand_motion, l.hand_motion);
  EXPECT_EQ(k.reward_prior, l.reward_prior);
  EXPECT_EQ(k.persistence, l.persistence);
  EXPECT_EQ(k.logged_samples, l.logged_samples);
  EXPECT_EQ(k.extra_samples, l.extra_samples);
  EXPECT_EQ(k.practice_rounds, l.practice_rounds);
  EXPECT_EQ(k.practice_episodes, l.practice_episodes);
  EXPECT_EQ(k.gamma, l.gamma);
  EXPECT_EQ(k.timeout, l.timeout);
  const EvaluationSettings &e = code.evaluation, &f = files.evaluation;
  EXPECT_EQ(e.enabled, f.enabled);
  EXPECT_EQ(e.samples, f.samples);
  EXPECT_EQ(e.episodes, f.episodes);
  EXPECT_EQ(e.random_walk, f.random_walk);
  EXPECT_EQ(e.horizon, f.horizon);
  EXPECT_EQ(e.min_minority, f.min_minority);
  EXPECT_EQ(code.output.samples_csv, files.output.samples_csv);
  EXPECT_EQ(code.output.figures, files.output.figures);
}

// A pipeline group gets no `plugin:` key (the curiosity section would refuse it), and a key of it
// can be overridden from an experiment that names nothing of it.
TEST(DefaultGroups, AreSettingsNotPlugins) {
  test::TempDir dir("skillab-default-groups");
  const auto file = experiment_with_groups(dir, "defaults: {curiosity: default}\n", {"curiosity"});
  const ResolvedConfig r = resolve_config(file, {"curiosity.delta=0.2"});
  ASSERT_NE(r.root.find("curiosity"), nullptr);
  EXPECT_EQ(r.root.find("curiosity")->find("plugin"), nullptr);
  EXPECT_EQ(read_settings(r.root).curiosity.delta, 0.2);
}

// `curiosity=mine` on the command line swaps the group, as `simulator=grid` swaps a plugin's.
TEST(DefaultGroups, SwapByOverride) {
  test::TempDir dir("skillab-default-groups");
  const auto file = experiment_with_groups(dir, "defaults: {curiosity: default}\n", {"curiosity"});
  dir.write("configs/curiosity/mine.yaml", "delta: 0.25\n");
  const PipelineSettings s = read_settings(resolve_config(file, {"curiosity=mine"}).root);
  EXPECT_EQ(s.curiosity.delta, 0.25);
  EXPECT_EQ(s.curiosity.min_samples, CuriositySettings{}.min_samples);
  EXPECT_THROW(resolve_config(file, {"curiosity=nope"}), ConfigError);
}

}  // namespace
}  // namespace skillab::pipeline
