// Tests of overrides into lists (OmegaConf's index paths: `options.1.radius=2`): every override
// form on a list item, and the errors for an index the list does not have.
#include <gtest/gtest.h>

#include <functional>

#include "skillab/compose.hpp"
#include "skillab/pipeline/settings.hpp"
#include "test_util.hpp"

using skillab::ConfigError;
using skillab::resolve_config;

namespace {

const char* kExperiment =
    "seed: 1\n"
    "options:\n"
    "  - {name: walk, kind: random_walk, timeout: 20}\n"
    "  - {name: near, kind: biased_explore, center: [2, 2], radius: 1}\n"
    "extra:\n"
    "  list: [1, 2, 3]\n";

class OverrideList : public ::testing::Test {
 protected:
  skillab::ResolvedConfig resolve(const std::vector<std::string>& overrides) const {
    return resolve_config(file_, overrides);
  }
  std::string error_of(const std::vector<std::string>& overrides) const {
    try {
      resolve(overrides);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  }

  skillab::test::TempDir dir_{"skillab-override-list"};
  std::filesystem::path file_ = dir_.write("exp.yaml", kExperiment);
};

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

// A list item is reached by its index: set a key in it, add one, delete one, replace or delete a
// whole item; the new values carry the override as their source.
TEST_F(OverrideList, EveryFormReachesListItems) {
  const auto r = resolve({"options.1.radius=2", "+options.1.approach_hand=keep",
                          "~options.0.timeout", "++options.0.name=wander", "extra.list.2=9",
                          "~extra.list.0", "options.1.center.0=4"});
  const auto& opts = r.root.find("options")->items();
  ASSERT_EQ(opts.size(), 2u);
  EXPECT_EQ(opts[1].find("radius")->as_int(), 2);
  EXPECT_EQ(opts[1].find("radius")->loc().describe(), "override `options.1.radius=2`");
  EXPECT_EQ(opts[1].find("approach_hand")->text(), "keep");
  EXPECT_EQ(opts[1].find("center")->items()[0].as_int(), 4);
  EXPECT_EQ(opts[0].find("timeout"), nullptr);
  EXPECT_EQ(opts[0].find("name")->text(), "wander");
  const auto& list = r.root.at_path("extra.list")->items();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].as_int(), 2);
  EXPECT_EQ(list[1].as_int(), 9);
  // The pipeline reads the overridden item.
  const auto s = skillab::pipeline::read_settings(r.root);
  EXPECT_EQ(s.options[1].radius, 2);
  EXPECT_EQ(s.options[0].name, "wander");
}

// An index the list does not have is an error naming the override and the list's length; negative
// and non-numeric indices are refused; adding an item that exists, a misspelled key inside an item
// (with the near key) and a path through a scalar are errors as they are for maps.
TEST_F(OverrideList, BadIndicesAreErrors) {
  std::string e = error_of({"options.5.radius=2"});
  EXPECT_TRUE(has(e, "override `options.5.radius=2`") &&
              has(e, "'options' is a list of 2 items (indices 0 to 1): there is no item 5"))
      << e;
  e = error_of({"options.99999999999999999999999.radius=2"});
  EXPECT_TRUE(has(e, "there is no item 99999999999999999999999")) << e;
  e = error_of({"~extra.list.3"});
  EXPECT_TRUE(has(e, "'extra.list' is a list of 3 items (indices 0 to 2): there is no item 3"))
      << e;
  e = error_of({"options.-1.radius=2"});
  EXPECT_TRUE(has(e, "'-1' is not an index (negative indices are not supported)")) << e;
  e = error_of({"options.near.radius=2"});
  EXPECT_TRUE(has(e, "'near' is not an index (items are named by their index: options.0,")) << e;
  e = error_of({"+options.1={kind: noise}"});
  EXPECT_TRUE(has(e, "item 'options.1' already exists")) << e;
  e = error_of({"+options.2={kind: noise}"});
  EXPECT_TRUE(has(e, "there is no item 2")) << e;
  e = error_of({"options.1.radus=2"});
  EXPECT_TRUE(has(e, "no key 'options.1.radus' to override (did you mean 'options.1.radius'?)"))
      << e;
  e = error_of({"options.1.radius.x=2"});
  EXPECT_TRUE(has(e, "'options.1.radius' is a scalar, not a map or a list")) << e;
  e = error_of({"~options.1=3"});
  EXPECT_TRUE(has(e, "item 'options.1' is not 3; not deleted")) << e;
  e = error_of({"~extra.list.1=2", "~extra.list.5"});
  EXPECT_TRUE(has(e, "override `~extra.list.5`") && has(e, "a list of 2 items")) << e;
}

// A value put into a list item is checked like one from a file, at the override.
TEST_F(OverrideList, ValuesAreCheckedAtTheOverride) {
  const auto r = resolve({"options.1.radius=wide"});
  try {
    skillab::pipeline::read_settings(r.root);
    FAIL() << "a radius of 'wide' was accepted";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(has(e.what(), "override `options.1.radius=wide`")) << e.what();
  }
}
