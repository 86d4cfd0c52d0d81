// End-to-end tests of the skillab command: validate, config, plugins, run's checks, exit codes.
#include <gtest/gtest.h>

#include "test_util.hpp"

using skillab::test::run_skillab;

namespace {
const std::string kDir = std::string(TEST_DATA_DIR) + "/configs/experiment/";
const std::string kEnv = std::string("SKILLAB_PLUGIN_PATH=") + TEST_PLUGIN_DIR;
bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}
}  // namespace

// A valid config validates with exit 0.
TEST(Cli, ValidateGood) {
  const auto r = run_skillab("validate " + kDir + "valid.yaml", kEnv);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "valid")) << r.output;
}

// A misspelled top-level key fails with exit 2, its file:line:column and a suggestion.
TEST(Cli, ValidateMisspelledTopLevelKey) {
  const auto r = run_skillab("validate " + kDir + "typo_top.yaml", kEnv);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "typo_top.yaml:2:1")) << r.output;
  EXPECT_TRUE(has(r.output, "did you mean 'seed'")) << r.output;
}

// A misspelled key inside a plugin's section is caught by the plugin, with the location.
TEST(Cli, ValidateMisspelledPluginKey) {
  const auto r = run_skillab("validate " + kDir + "typo_plugin.yaml", kEnv);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "typo_plugin.yaml:4:3")) << r.output;
  EXPECT_TRUE(has(r.output, "did you mean 'gain'")) << r.output;
}

// An out-of-range value fails with exit 2 at its location; the same value from an override names
// it.
TEST(Cli, ValidateOutOfRange) {
  auto r = run_skillab("validate " + kDir + "range.yaml", kEnv);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "range.yaml:3:9")) << r.output;
  r = run_skillab("validate " + kDir + "valid.yaml encoder.gain=-3", kEnv);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "override `encoder.gain=-3`")) << r.output;
  EXPECT_TRUE(has(r.output, "out of range")) << r.output;
}

// A plugin that fails to load or throws exits 3 with the reason; a missing plugin also exits 3.
TEST(Cli, PluginFailuresExit3) {
  auto r = run_skillab("validate " + kDir + "throws.yaml", kEnv);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(has(r.output, "deliberate failure")) << r.output;
  r = run_skillab("validate " + kDir + "valid.yaml encoder.plugin=test_abi", kEnv);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(has(r.output, "ABI version")) << r.output;
  r = run_skillab("validate " + kDir + "missing_plugin.yaml", kEnv);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(has(r.output, "no encoder plugin named 'no_such_encoder'")) << r.output;
  r = run_skillab("validate " + kDir + "missing_path.yaml", kEnv);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(has(r.output, "does not exist")) << r.output;
}

// `config` prints the resolved YAML with overrides applied, and it parses back to the same thing.
TEST(Cli, ConfigPrintsResolved) {
  const auto r = run_skillab("config " + kDir + "valid.yaml encoder.gain=4 --seed 5", kEnv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "plugin: test_good")) << r.output;
  EXPECT_TRUE(has(r.output, "gain: 4")) << r.output;
  EXPECT_TRUE(has(r.output, "seed: 5")) << r.output;
  // The printed config is itself a valid, complete config.
  skillab::test::TempDir dir;
  const auto p = dir.write("resolved.yaml", r.output);
  const auto again = run_skillab("config " + p.string(), kEnv);
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(again.output, r.output);
}

// `plugins` lists what it found and why each broken candidate was rejected.
TEST(Cli, PluginsListing) {
  const auto r = run_skillab("plugins", kEnv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "test_good")) << r.output;
  EXPECT_TRUE(has(r.output, "rejected:")) << r.output;
  EXPECT_TRUE(has(r.output, "skillab_encoder_test_magic.so: bad magic")) << r.output;
}

// Bad usage exits 2; --help and --version exit 0 and say what they should.
TEST(Cli, UsageAndHelp) {
  EXPECT_EQ(run_skillab("").exit_code, 2);
  EXPECT_EQ(run_skillab("frobnicate").exit_code, 2);
  EXPECT_EQ(run_skillab("validate").exit_code, 2);
  const auto help = run_skillab("run --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_TRUE(has(help.output, "--out")) << help.output;
  EXPECT_TRUE(has(help.output, "--seed")) << help.output;
  const auto v = run_skillab("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_TRUE(has(v.output, "skillab 0.")) << v.output;
}

// `run` rejects a bad config before creating its output directory.
TEST(Cli, RunChecksBeforeWriting) {
  skillab::test::TempDir dir;
  const auto out = dir.path / "run";
  const auto r = run_skillab("run " + kDir + "typo_top.yaml --out " + out.string(), kEnv);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A --seed outside 0 .. 2^63 - 1 (too large, negative, not an integer) exits 2 with the valid
// range, and so does the seed= override; the largest seed is accepted.
TEST(Cli, SeedOutOfRange) {
  const std::string range = "a seed is an integer from 0 to 9223372036854775807";
  for (const std::string s : {"99999999999999999999", "-1", "1e3", "0x10", "''"}) {
    const auto r = run_skillab("validate " + kDir + "valid.yaml --seed " + s, kEnv);
    EXPECT_EQ(r.exit_code, 2) << s << ": " << r.output;
    EXPECT_TRUE(has(r.output, "--seed") && has(r.output, range)) << r.output;
    EXPECT_LT(r.output.size(), 400u) << r.output;
  }
  for (const std::string s : {"99999999999999999999", "-1", "1.5"}) {
    const auto r = run_skillab("validate " + kDir + "valid.yaml seed=" + s, kEnv);
    EXPECT_EQ(r.exit_code, 2) << s << ": " << r.output;
    EXPECT_TRUE(has(r.output, "override `seed=" + s + "`") && has(r.output, range)) << r.output;
  }
  EXPECT_EQ(
      run_skillab("validate " + kDir + "valid.yaml --seed 9223372036854775807", kEnv).exit_code, 0);
  EXPECT_EQ(run_skillab("validate " + kDir + "valid.yaml --seed 0", kEnv).exit_code, 0);
}

// An empty --out is an error (exit 2, naming the option), not the default directory under runs/.
TEST(Cli, EmptyOutIsRefused) {
  skillab::test::TempDir dir;
  const auto r =
      run_skillab("run " + kDir + "valid.yaml --out ''", "cd " + dir.path.string() + " && " + kEnv);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "--out") && has(r.output, "the path is empty")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "runs"));
  const auto s = run_skillab("sweep " + kDir + "valid.yaml --out '' --dry-run", kEnv);
  EXPECT_EQ(s.exit_code, 2) << s.output;
  EXPECT_TRUE(has(s.output, "the path is empty")) << s.output;
}

// A YAML alias bomb (nine levels of nine aliases) is refused at once with exit 2, naming the file,
// line and column, and the limit (it used to expand until memory ran out).
TEST(Cli, AliasBombExits2) {
  skillab::test::TempDir dir;
  std::string t = "l0: &l0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    t += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) t += (k ? ", *l" : "*l") + std::to_string(i - 1);
    t += "]\n";
  }
  const auto f = dir.write("bomb.yaml", t);
  const auto r = run_skillab("validate " + f.string(), kEnv);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, f.string() + ":7:")) << r.output;
  EXPECT_TRUE(has(r.output, "more than 1000000 nodes (the limit")) << r.output;
}
