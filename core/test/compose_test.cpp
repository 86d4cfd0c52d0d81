// Tests of config composition: group files, the defaults form, and every override form with its
// errors.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "skillab/compose.hpp"
#include "test_util.hpp"

using skillab::ConfigError;
using skillab::resolve_config;

namespace {
const std::string kDir = std::string(TEST_DATA_DIR) + "/configs/experiment/";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

// `encoder: test_good` is replaced by the contents of configs/encoder/test_good.yaml.
TEST(Compose, ScalarGroupChoicePicksFile) {
  const auto r = resolve_config(kDir + "good.yaml", {});
  EXPECT_EQ(r.root.at_path("encoder.plugin")->text(), "test_good");
  EXPECT_DOUBLE_EQ(r.root.at_path("encoder.gain")->as_double(), 1.0);
  EXPECT_NE(r.root.at_path("encoder.gain")->loc().file.find("encoder/test_good.yaml"),
            std::string::npos);
  EXPECT_EQ(r.root.find("seed")->as_int(), 7);
}

// The defaults form picks the group and merges the experiment's own values over it.
TEST(Compose, DefaultsFormMergesLocalValues) {
  const auto r = resolve_config(kDir + "defaults_form.yaml", {});
  EXPECT_EQ(r.root.at_path("encoder.plugin")->text(), "test_good");
  EXPECT_DOUBLE_EQ(r.root.at_path("encoder.gain")->as_double(), 3.5);
  EXPECT_EQ(r.root.find("defaults"), nullptr);
  EXPECT_EQ(r.root.find("seed")->as_int(), 0);  // a missing seed defaults to 0
}

// A section's `when.<plugin>` values apply only when that plugin is chosen, also after a group
// override swaps the plugin; `when` itself is gone from the resolved config, and a value of the
// wrong type is an error at its line.
TEST(Compose, WhenAppliesToTheChosenPlugin) {
  const auto r = resolve_config(kDir + "when_form.yaml", {});
  EXPECT_DOUBLE_EQ(r.root.at_path("encoder.gain")->as_double(), 4.5);
  EXPECT_EQ(r.root.at_path("encoder.when"), nullptr);
  const auto swapped = resolve_config(kDir + "when_form.yaml", {"encoder=test_throws"});
  EXPECT_EQ(swapped.root.at_path("encoder.plugin")->text(), "test_throws");
  EXPECT_DOUBLE_EQ(swapped.root.at_path("encoder.gain")->as_double(), 9.0);
  // test_other.yaml names the plugin test_good: its `when` entry applies.
  const auto other = resolve_config(kDir + "when_form.yaml", {"encoder=test_other"});
  EXPECT_DOUBLE_EQ(other.root.at_path("encoder.gain")->as_double(), 4.5);
  // A command-line override still wins over the `when` value.
  const auto over = resolve_config(kDir + "when_form.yaml", {"encoder.gain=1.5"});
  EXPECT_DOUBLE_EQ(over.root.at_path("encoder.gain")->as_double(), 1.5);
  try {
    resolve_config(kDir + "when_bad.yaml", {});
    ADD_FAILURE() << "no error for a scalar when entry";
  } catch (const skillab::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("when_bad.yaml:5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("encoder.when.test_good"), std::string::npos) << e.what();
  }
}

// A group override on the command line swaps the whole section: every key is the other group
// file's, read from that file, and nothing of the group the experiment chose is left.
TEST(Compose, GroupOverrideSwapsSection) {
  const auto chosen = resolve_config(kDir + "swap.yaml", {});
  const skillab::ConfigNode* before = chosen.root.find("encoder");
  ASSERT_NE(before, nullptr);
  EXPECT_NE(before->find("offset"), nullptr);  // test_extra.yaml's own key
  const auto r = resolve_config(kDir + "swap.yaml", {"encoder=test_other"});
  const skillab::ConfigNode* enc = r.root.find("encoder");
  ASSERT_NE(enc, nullptr);
  std::vector<std::string> keys;
  for (const auto& e : enc->entries()) keys.push_back(e.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"plugin", "gain"}));
  EXPECT_EQ(enc->find("plugin")->text(), "test_good");
  EXPECT_DOUBLE_EQ(enc->find("gain")->as_double(), 2.0);
  EXPECT_NE(enc->find("gain")->loc().describe().find("test_other.yaml:2"), std::string::npos)
      << enc->find("gain")->loc().describe();
}

// key=value, +key=value, ++key=value, ~key and ~key=value each do what Hydra's syntax says.
TEST(Compose, EveryOverrideForm) {
  const auto r =
      resolve_config(kDir + "good.yaml",
                     {"encoder.gain=0.25", "+extra.added=[4, 5]", "++extra.nested.a=9",
                      "++extra.fresh={k: v}", "~extra.list", "~extra.nested.b=two", "seed=11"});
  EXPECT_DOUBLE_EQ(r.root.at_path("encoder.gain")->as_double(), 0.25);
  EXPECT_EQ(r.root.at_path("extra.added")->items().size(), 2u);
  EXPECT_EQ(r.root.at_path("extra.nested.a")->as_int(), 9);
  EXPECT_EQ(r.root.at_path("extra.fresh.k")->text(), "v");
  EXPECT_EQ(r.root.at_path("extra.list"), nullptr);
  EXPECT_EQ(r.root.at_path("extra.nested.b"), nullptr);
  EXPECT_EQ(r.root.find("seed")->as_int(), 11);
  EXPECT_EQ(r.root.at_path("extra.added")->loc().describe(), "override `+extra.added=[4, 5]`");
}

// Setting a key that does not exist is an error that suggests the near key and the + form.
TEST(Compose, SetMissingKeySuggests) {
  const std::string e = error_of([] { resolve_config(kDir + "good.yaml", {"encoder.gian=2"}); });
  EXPECT_NE(e.find("override `encoder.gian=2`"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'encoder.gain'"), std::string::npos) << e;
  EXPECT_NE(e.find("+encoder.gian"), std::string::npos) << e;
}

// Adding an existing key, deleting a missing one, or deleting with the wrong value are errors.
TEST(Compose, OverrideErrors) {
  EXPECT_NE(
      error_of([] { resolve_config(kDir + "good.yaml", {"+seed=3"}); }).find("already exists"),
      std::string::npos);
  EXPECT_NE(error_of([] { resolve_config(kDir + "good.yaml", {"~nothing"}); }).find("no key"),
            std::string::npos);
  EXPECT_NE(error_of([] { resolve_config(kDir + "good.yaml", {"~seed=8"}); }).find("is not 8"),
            std::string::npos);
  EXPECT_NE(error_of([] { resolve_config(kDir + "good.yaml", {"justaword"}); }).find("key=value"),
            std::string::npos);
  EXPECT_NE(error_of([] { resolve_config(kDir + "good.yaml", {"a..b=1"}); }).find("not a key path"),
            std::string::npos);
  EXPECT_NE(error_of([] { resolve_config(kDir + "good.yaml", {"seed.x=1"}); }).find("not a map"),
            std::string::npos);
}

// An unknown group choice names the file and line it came from, the near choice and the available
// ones.
TEST(Compose, UnknownGroupChoice) {
  const std::string e = error_of([] { resolve_config(kDir + "bad_group.yaml", {}); });
  EXPECT_NE(e.find("bad_group.yaml:1:10"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'test_good'"), std::string::npos) << e;
  EXPECT_NE(e.find("available:"), std::string::npos) << e;
}

// A group choice that is not a name (a path leaving the group's folder) is an error at the override
// or at the file, line and column that gave it, with the rule.
TEST(Compose, GroupChoiceMustBeAName) {
  std::string e =
      error_of([] { resolve_config(kDir + "good.yaml", {"encoder=../encoder/test_good"}); });
  EXPECT_NE(e.find("override `encoder=../encoder/test_good`"), std::string::npos) << e;
  EXPECT_NE(e.find("'../encoder/test_good' is not a valid encoder config name"), std::string::npos)
      << e;
  EXPECT_NE(e.find("start with a letter"), std::string::npos) << e;
  for (const char* bad : {"encoder=/tmp/x", "encoder=.hidden", "encoder=9lives", "encoder=a/b"})
    EXPECT_NE(error_of([&] { resolve_config(kDir + "good.yaml", {bad}); }).find("not a valid"),
              std::string::npos)
        << bad;
  const skillab::test::TempDir dir;
  const auto f = dir.write("exp.yaml", "seed: 1\ndefaults:\n  encoder: ../encoder/test_good\n");
  e = error_of([&] { resolve_config(f, {}); });
  EXPECT_NE(e.find("exp.yaml:3:12"), std::string::npos) << e;
  EXPECT_NE(e.find("not a valid encoder config name"), std::string::npos) << e;
  EXPECT_NO_THROW(resolve_config(kDir + "good.yaml", {"encoder=test_other"}));
}

// A config file that does not exist is an error naming it.
TEST(Compose, MissingFile) {
  const std::string e = error_of([] { resolve_config(kDir + "nope.yaml", {}); });
  EXPECT_NE(e.find("nope.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
}

// Relative plugin_paths are made absolute against the file that wrote them.
TEST(Compose, RelativePluginPathsBecomeAbsolute) {
  const auto r = resolve_config(kDir + "good.yaml", {"+plugin_paths=[rel/dir, /abs/dir]"});
  // An override has no file: its paths stay as written (relative to the working directory).
  EXPECT_EQ(r.root.find("plugin_paths")->items()[0].text(), "rel/dir");
  const auto r2 = resolve_config(std::string(TEST_DATA_DIR) + "/configs/experiment/paths.yaml", {});
  EXPECT_EQ(r2.root.find("plugin_paths")->items()[0].text(),
            std::string(TEST_DATA_DIR) + "/configs/experiment/my_plugins");
  EXPECT_EQ(r2.root.find("plugin_paths")->items()[1].text(), "/abs/plugins");
}

// A world file's sections lie over the plugin's group file and under the experiment's own values;
// its `when:` entries apply to whichever plugin is chosen, and it may name plugin sections only.
TEST(Compose, WorldGroupLiesBetweenGroupFileAndExperiment) {
  const auto r = resolve_config(kDir + "world_form.yaml", {});
  EXPECT_EQ(r.root.at_path("encoder.plugin")->text(), "test_good");
  EXPECT_DOUBLE_EQ(r.root.at_path("encoder.gain")->as_double(), 2.0);     // world over group file
  EXPECT_DOUBLE_EQ(r.root.at_path("encoder.offset")->as_double(), 0.25);  // experiment over world
  EXPECT_EQ(r.root.find("world"), nullptr);
  const auto swapped = resolve_config(kDir + "world_form.yaml", {"encoder=test_throws"});
  EXPECT_DOUBLE_EQ(swapped.root.at_path("encoder.gain")->as_double(), 8.0);
  const auto over = resolve_config(kDir + "world_form.yaml", {"encoder.gain=3.0"});
  EXPECT_DOUBLE_EQ(over.root.at_path("encoder.gain")->as_double(), 3.0);
  const std::string bad =
      error_of([] { resolve_config(kDir + "world_form.yaml", {"world=test_bad_world"}); });
  EXPECT_NE(bad.find("test_bad_world.yaml:3"), std::string::npos) << bad;
  EXPECT_NE(bad.find("plugin sections only, not 'curiosty'"), std::string::npos) << bad;
  const std::string missing =
      error_of([] { resolve_config(kDir + "world_form.yaml", {"world=nowhere"}); });
  EXPECT_NE(missing.find("no world config named 'nowhere'"), std::string::npos) << missing;
}
