// Shows that the pipeline's group files (configs/curiosity, skills, evaluation and output/
// default.yaml) and the reference tables of docs/settings.md are what the settings' declaration
// (settings.cpp) writes, that the files hold the code's defaults key for key (an experiment that
// picks them runs with the same settings as one that names nothing), and that the reader built on
// the declaration keeps its checks and messages.
#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <string>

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

// `yaml` with every line indented by two spaces.
std::string indent(const std::string& yaml) {
  std::string out;
  std::size_t pos = 0;
  while (pos < yaml.size()) {
    const std::size_t end = yaml.find('\n', pos);
    out += "  " + yaml.substr(pos, end - pos + 1);
    pos = end + 1;
  }
  return out;
}

PipelineSettings settings_of(const std::string& yaml) {
  test::TempDir dir("skillab-default-groups");
  const auto file =
      experiment_with_groups(dir, yaml, {"curiosity", "skills", "evaluation", "output"});
  return read_settings(resolve_config(file, {}).root);
}

// Every declared key of every group, read from its default file, has the value the code gives it
// when the group is not named (settings_yaml lists all of a section's keys, so a new one is
// compared too).
TEST(DefaultGroups, HoldTheCodesDefaults) {
  const PipelineSettings code = settings_of("options: [{kind: random_walk}]\n");
  const PipelineSettings files = settings_of(
      "defaults: {curiosity: default, skills: default, evaluation: default, output: default}\n"
      "options: [{kind: random_walk}]\n");
  for (const std::string& g : declared_sections()) {
    EXPECT_EQ(settings_yaml(code, g, false), settings_yaml(files, g, false)) << g;
    EXPECT_EQ(settings_yaml(code, g, false), settings_yaml(PipelineSettings{}, g, false)) << g;
  }
  // The mapped keys and the optional cell, spelled out.
  EXPECT_TRUE(files.curiosity.order_reward);
  EXPECT_FALSE(files.curiosity.stream_reward || files.curiosity.progress_reward);
  EXPECT_TRUE(files.curiosity.per_stream_modules);
  EXPECT_EQ(files.curiosity.levels, LevelSource::Split);
  EXPECT_FALSE(files.curiosity.information_given_abstractions);
  EXPECT_FALSE(files.curiosity.start.has_value());
  EXPECT_EQ(files.curiosity.min_samples, 5000);
}

// The committed configs/<group>/default.yaml is what the declaration writes (`skillab settings
// GROUP`), byte for byte: a setting added, removed or given another default or meaning in the code
// fails here until the file is written again.
TEST(DefaultGroups, FilesAreWhatTheDeclarationWrites) {
  for (const std::string& g : declared_sections()) {
    const auto file = std::filesystem::path(SKILLAB_SOURCE_DIR) / "configs" / g / "default.yaml";
    EXPECT_EQ(test::read_text(file), default_yaml(g))
        << file << " differs from the declaration: build/bin/skillab settings " << g << " > "
        << file;
  }
}

// docs/settings.md holds each group's reference table as the declaration writes it (`skillab
// settings GROUP --reference`).
TEST(DefaultGroups, ReferenceTablesInDocsAreTheDeclarations) {
  const std::string doc =
      test::read_text(std::filesystem::path(SKILLAB_SOURCE_DIR) / "docs" / "settings.md");
  for (const std::string& g : declared_sections()) {
    const std::string table = settings_reference(g);
    EXPECT_NE(doc.find("## `" + g + "`\n\n" + table), std::string::npos)
        << "docs/settings.md lacks the current table of " << g << ":\n"
        << table;
  }
}

// The declaration writes a key's value back as it reads it: a non-default setting survives the
// round trip through settings_yaml, mapped keys included.
TEST(DefaultGroups, WrittenValuesReadBack) {
  const ConfigNode root = ConfigNode::parse(
      "curiosity: {delta: 0.25, reward: progress, modules: shared, levels: clusters, "
      "information_given: abstractions, min_samples: 7, start: [3, 4]}\n"
      "skills: {quantizer: sign, hand_motion: false, timeout: 12}\n"
      "evaluation: {min_minority: 0.125}\noutput: {figures: false}\n",
      "t.yaml");
  const PipelineSettings s = read_settings(root);
  EXPECT_TRUE(s.curiosity.progress_reward);
  EXPECT_FALSE(s.curiosity.order_reward);
  EXPECT_FALSE(s.curiosity.per_stream_modules);
  EXPECT_EQ(s.curiosity.levels, LevelSource::Clusters);
  EXPECT_TRUE(s.curiosity.information_given_abstractions);
  ASSERT_TRUE(s.curiosity.start.has_value());
  EXPECT_EQ(*s.curiosity.start, (GridCell{3, 4}));
  std::string yaml;
  for (const std::string& g : declared_sections())
    yaml += g + ":\n" + indent(settings_yaml(s, g, false));
  const PipelineSettings back = read_settings(ConfigNode::parse(yaml, "back.yaml"));
  for (const std::string& g : declared_sections())
    EXPECT_EQ(settings_yaml(back, g, false), settings_yaml(s, g, false)) << g;
  EXPECT_NE(settings_yaml(s, "curiosity", false).find("start: [3, 4]\n"), std::string::npos);
  EXPECT_NE(settings_yaml(s, "curiosity", false).find("reward: progress\n"), std::string::npos);
  EXPECT_THROW(settings_yaml(s, "options", false), std::invalid_argument);
}

// The checks beside the table, and a bound of the table, say what they said before, where.
TEST(DefaultGroups, CrossChecksAndBoundsNameTheKey) {
  const auto message = [](const std::string& yaml) -> std::string {
    try {
      read_settings(ConfigNode::parse(yaml, "t.yaml"));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_EQ(message("curiosity:\n  min_samples: 20\n  max_samples: 10\n"),
            "t.yaml:2:16: curiosity.min_samples: is 20, more than max_samples (10): no module "
            "could ever freeze");
  EXPECT_EQ(message("skills:\n  hand_state: false\n"),
            "t.yaml:2:3: skills.hand_motion: needs skills.hand_state: true (the hand's motion is "
            "part of its state)");
  EXPECT_EQ(message("curiosity:\n  eta: 1.5\n"),
            "t.yaml:2:8: curiosity.eta: value 1.5 is out of range (must be (0, 1))");
  // δ must be finite and sensible: 1e308 passed a bare "> 0" check before.
  EXPECT_NE(
      message("curiosity:\n  delta: 1e308\n").find("curiosity.delta: value 1e308 is out of range"),
      std::string::npos)
      << message("curiosity:\n  delta: 1e308\n");
  EXPECT_EQ(message("curiosity:\n  reward: nope\n"),
            "t.yaml:2:11: curiosity.reward: 'nope' is not one of: total, stream, progress, "
            "order");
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
