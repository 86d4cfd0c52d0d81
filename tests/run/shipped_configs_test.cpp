// Every experiment file shipped in configs/experiment/ is valid as it stands (the bullet world it
// names) and with the grid world swapped in, as its header says it may be run: `skillab validate`
// exits 0 for each. A shipped file that a plugin's new key check refuses fails here, not in a
// user's hands.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "support.hpp"

namespace fs = std::filesystem;

namespace {

bool plugins_built(const fs::path& bin, const std::vector<std::string>& names) {
  for (const auto& p : names)
    if (!fs::exists(bin.parent_path().parent_path() / "lib" / "skillab" / "plugins" / p))
      return false;
  return true;
}

std::vector<fs::path> experiment_files() {
  std::vector<fs::path> out;
  for (const auto& e :
       fs::directory_iterator(fs::path(SKILLAB_SOURCE_DIR) / "configs" / "experiment"))
    if (e.path().extension() == ".yaml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

// Each shipped experiment validates on its own world and on the grid world.
TEST(ShippedConfigs, EveryExperimentValidatesOnBothWorlds) {
  const fs::path bin = skillab::test::skillab_binary();
  if (!plugins_built(bin, {"skillab_simulator_bullet.so", "skillab_renderer_osmesa.so",
                           "skillab_roadmap_nes_trm.so", "skillab_simulator_grid.so",
                           "skillab_renderer_sketch.so", "skillab_roadmap_grid_trm.so"}))
    GTEST_SKIP() << "the bullet- and grid-world plugins are not both built";
  const std::vector<fs::path> files = experiment_files();
  ASSERT_GE(files.size(), 5u);  // topple, grasp, curious, continual, topple_moving_head
  skillab::test::TempDir dir{"skillab-shipped"};
  for (const auto& f : files) {
    for (const std::string world : {"", " simulator=grid renderer=sketch roadmap=grid_trm"}) {
      const auto r = skillab::test::run_shell("cd " + dir.path.string() + " && " + bin.string() +
                                              " validate " + f.string() + world);
      EXPECT_EQ(r.exit_code, 0) << f.filename() << world << ":\n" << r.output;
    }
  }
}
