// `skillab run` and `validate` with an encoder chain, on the grid world: the chain is made, trained
// and stored like any encoder, and a stored chain is refused by a run with another encoder or stage
// parameter (exit 2, naming what differs).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "skillab/npy.hpp"
#include "skillab/rng.hpp"
#include "support.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kGrid = " simulator=grid renderer=sketch roadmap=grid_trm";

std::string skillab_cmd(const std::string& args) {
  return "cd " SKILLAB_SOURCE_DIR " && " + skillab::test::skillab_binary().string() + " " + args;
}

using skillab::test::read_text;

class ChainRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("skillab_chain_run_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    const auto r = skillab::test::run_shell(
        skillab_cmd("run configs/experiment/topple_moving_head.yaml" + kGrid +
                    // The information test off: these tests need a stored chain state, and
                    // this short run's feature is too close to a pose feature to pass it.
                    " seed=0 curiosity.max_samples=12000 curiosity.min_information=0 "
                    "evaluation.samples=500 "
                    "evaluation.episodes=10 output.figures=false --out " +
                    dir_.string()));
    exit_code_ = r.exit_code;
    output_ = r.output;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static inline fs::path dir_;
  static inline int exit_code_ = -1;
  static inline std::string output_;
};

TEST_F(ChainRun, RunsAndRecordsTheChainsName) {
  // Shows: the moving-head config (whose default encoder is a chain) runs on the grid world, and
  // summary.json names the encoder by its stages.
  ASSERT_EQ(exit_code_, 0) << output_;
  EXPECT_NE(read_text(dir_ / "summary.json").find("\"chain(histogram,incsfa,kurtosis_select)\""),
            std::string::npos);
}

TEST_F(ChainRun, AStoredChainIsRefusedByAnotherEncoder) {
  // Shows: loading the run's abstractions under plain incsfa is a config error (exit 2) that names
  // both encoders.
  ASSERT_EQ(exit_code_, 0) << output_;
  ASSERT_TRUE(fs::exists(dir_ / "abstractions") && !fs::is_empty(dir_ / "abstractions"))
      << "the short run froze no abstraction, so there is nothing to refuse";
  const auto r = skillab::test::run_shell(
      skillab_cmd("validate configs/experiment/topple_moving_head.yaml" + kGrid +
                  " encoder=incsfa abstractions.load=" + dir_.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("chain(histogram,incsfa,kurtosis_select)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("'incsfa'"), std::string::npos) << r.output;
}

TEST_F(ChainRun, AStoredChainIsRefusedByAnotherStageParameter) {
  // Shows: the same chain with another incsfa parameter refuses the stored state, naming the stage
  // and the parameter (exit 2); with the same parameters it loads (exit 0).
  ASSERT_EQ(exit_code_, 0) << output_;
  ASSERT_TRUE(fs::exists(dir_ / "abstractions") && !fs::is_empty(dir_ / "abstractions"))
      << "the short run froze no abstraction, so there is nothing to refuse";
  const auto bad = skillab::test::run_shell(
      skillab_cmd("validate configs/experiment/topple_moving_head.yaml" + kGrid +
                  " encoder.incsfa.max_whitening_dim=5 abstractions.load=" + dir_.string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("stage 2 (incsfa)"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("max_whitening_dim"), std::string::npos) << bad.output;
  const auto good =
      skillab::test::run_shell(skillab_cmd("validate configs/experiment/topple_moving_head.yaml" +
                                           kGrid + " abstractions.load=" + dir_.string()));
  EXPECT_EQ(good.exit_code, 0) << good.output;
}

TEST(ChainValidate, ABadStageInAnOverrideIsAConfigError) {
  // Shows: a chain made a stage of a chain by an override is refused at the override (exit 2).
  const auto r =
      skillab::test::run_shell(skillab_cmd("validate configs/experiment/topple_moving_head.yaml" +
                                           kGrid + " 'encoder.stages=[histogram, chain]'"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cannot itself be a chain"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("override"), std::string::npos) << r.output;
}

TEST(ChainApply, StagesWritesEachStagesOutput) {
  // Shows: `skillab apply --stages DIR` writes one NPY per stage (60 rows; 2 x 4 histogram shares,
  // then IncSFA's one output), and the last stage's file equals the --output's encoder column.
  const fs::path dir =
      fs::temp_directory_path() / ("skillab_chain_apply_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream c(dir / "chain.yaml");
    c << "encoder:\n  plugin: chain\n  stages: [histogram, incsfa]\n  histogram: {bins: 4}\n"
         "  incsfa: {max_whitening_dim: 3}\n";
  }
  skillab::Rng rng(4);
  std::vector<double> x(60 * 20);
  for (double& v : x) v = rng.uniform();
  skillab::write_npy(dir / "x.npy", {60, 20}, x.data());
  const auto r = skillab::test::run_shell(
      skillab::test::skillab_binary().string() + " apply " + (dir / "chain.yaml").string() +
      " --input " + (dir / "x.npy").string() + " --output " + (dir / "y.npy").string() +
      " --stages " + (dir / "stages").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto h = skillab::read_npy(dir / "stages" / "stage1_histogram.npy", {2});
  const auto s = skillab::read_npy(dir / "stages" / "stage2_incsfa.npy", {2});
  const auto y = skillab::read_npy(dir / "y.npy", {2});
  ASSERT_EQ(h.shape, (std::vector<std::size_t>{60, 8}));
  ASSERT_EQ(s.shape, (std::vector<std::size_t>{60, 1}));
  ASSERT_EQ(y.shape, (std::vector<std::size_t>{60, 1}));
  EXPECT_EQ(s.data, y.data);
  for (std::size_t i = 0; i < 60; ++i) {
    double sum = 0;
    for (std::size_t b = 0; b < 4; ++b) sum += h.data[i * 8 + b];
    EXPECT_NEAR(sum, 1.0, 1e-12) << "row " << i;
  }
  fs::remove_all(dir);
}

}  // namespace
