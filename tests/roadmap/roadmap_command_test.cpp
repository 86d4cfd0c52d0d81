// End-to-end tests of `skillab roadmap`: the coverage table and summary it prints, its exit codes,
// and that a second run loads the cache, --rebuild replaces it, and a corrupted cache is rebuilt
// with a warning.
#include <gtest/gtest.h>

#include "support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

fs::path bin_dir() { return skillab::test::skillab_binary().parent_path(); }

bool plugin_built(const std::string& file) {
  return fs::exists(bin_dir().parent_path() / "lib" / "skillab" / "plugins" / file);
}

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr
};

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

class RoadmapCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_ / "cache");
    ASSERT_TRUE(fs::exists(bin_dir() / "skillab"));
  }
  std::string config(const std::string& name, const std::string& yaml) const {
    std::ofstream(dir_ / name) << yaml;
    return (dir_ / name).string();
  }
  Result run(const std::string& args) const {
    Result r;
    const std::string cmd = "SKILLAB_CACHE_DIR='" + (dir_ / "cache").string() + "' '" +
                            (bin_dir() / "skillab").string() + "' roadmap " + args;
    const auto sh = skillab::test::run_shell(cmd);
    r.output = sh.output;
    r.code = sh.exit_code;
    return r;
  }
  std::vector<fs::path> cache_entries() const {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(dir_ / "cache")) out.push_back(e.path());
    return out;
  }
  skillab::test::TempDir tmp_{"skillab-roadmap-test"};
  fs::path dir_ = tmp_.path;
};

// The grid world's trivial roadmap: a 5-row table with every node exact, summary 50/50, exit 0.
TEST_F(RoadmapCommand, PrintsTheCoverageOfTheGridWorld) {
  if (!plugin_built("skillab_simulator_grid.so") || !plugin_built("skillab_roadmap_grid_trm.so"))
    GTEST_SKIP() << "grid / grid_trm not built";
  const auto cfg =
      config("grid.yaml", "seed: 0\nsimulator:\n  plugin: grid\nroadmap:\n  plugin: grid_trm\n");
  const Result r = run(cfg);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "10 x 5 nodes")) << r.output;
  EXPECT_TRUE(has(r.output, "summary: 50/50 nodes within 10 mm and 10 deg")) << r.output;
  for (const char* row : {"\n    4 ", "\n    0 "}) EXPECT_TRUE(has(r.output, row)) << r.output;
}

// The bullet humanoid with nes_trm: built once, loaded from the cache next time, replaced by
// --rebuild; a corrupted cache entry is rebuilt with a warning; a tolerance nothing meets exits 1;
// a bad key exits 2.
TEST_F(RoadmapCommand, BuildsLoadsAndRebuildsTheBulletRoadmap) {
  if (!plugin_built("skillab_simulator_bullet.so") || !plugin_built("skillab_roadmap_nes_trm.so"))
    GTEST_SKIP() << "bullet / nes_trm not built";
  const auto cfg = config("bullet.yaml",
                          "defaults:\n  roadmap: nes_trm\nseed: 0\nsimulator:\n  plugin: bullet\n");
  const Result first = run(cfg);
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_TRUE(has(first.output, ", built in ")) << first.output;
  EXPECT_TRUE(has(first.output, "summary: 50/50 nodes within 10 mm and 10 deg")) << first.output;
  ASSERT_EQ(cache_entries().size(), 1u);
  const fs::path entry = cache_entries()[0];

  const Result second = run(cfg);
  EXPECT_EQ(second.code, 0) << second.output;
  EXPECT_TRUE(has(second.output, "loaded from the cache")) << second.output;

  const Result rebuilt = run(cfg + " --rebuild");
  EXPECT_EQ(rebuilt.code, 0) << rebuilt.output;
  EXPECT_TRUE(has(rebuilt.output, ", built in ")) << rebuilt.output;
  ASSERT_EQ(cache_entries().size(), 1u);  // replaced, no leftover rebuild directory
  EXPECT_EQ(cache_entries()[0], entry);

  fs::resize_file(entry, fs::file_size(entry) / 2);
  const Result corrupt = run(cfg);
  EXPECT_EQ(corrupt.code, 0) << corrupt.output;
  EXPECT_TRUE(has(corrupt.output, "warning")) << corrupt.output;
  EXPECT_TRUE(has(corrupt.output, "rebuilding")) << corrupt.output;
  EXPECT_TRUE(has(corrupt.output, ", built in ")) << corrupt.output;

  const Result strict = run(cfg + " --tolerance-mm 1e-9");
  EXPECT_EQ(strict.code, 1) << strict.output;
  EXPECT_TRUE(has(strict.output, "!")) << strict.output;

  const Result bad = run(cfg + " roadmap.node_sigm=0.1");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_TRUE(has(bad.output, "node_sigma")) << bad.output;
}

}  // namespace
