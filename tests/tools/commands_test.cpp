// End-to-end tests of `skillab apply` and `skillab solve`: the program runs as a subprocess and its
// outputs are compared with the same plugins run in this process (apply) or with hand-derived
// values (solve); bad inputs exit 2 with a message naming the file and the row.
#include <gtest/gtest.h>

#include "support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "skillab/clusterer.hpp"
#include "skillab/config.hpp"
#include "skillab/loader.hpp"
#include "skillab/npy.hpp"
#include "skillab/rng.hpp"

namespace fs = std::filesystem;

namespace {

using skillab::test::skillab_binary;

struct Result {
  int code = -1;
  std::string output;
};

Result run(const std::string& args) {
  Result r;
  const std::string cmd = skillab_binary().string() + " " + args;
  const auto sh = skillab::test::run_shell(cmd);
  r.output = sh.output;
  r.code = sh.exit_code;
  return r;
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

class Commands : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(fs::exists(skillab_binary())) << skillab_binary(); }
  std::string file(const std::string& name, const std::string& content) const {
    std::ofstream(dir_ / name, std::ios::binary) << content;
    return (dir_ / name).string();
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  skillab::test::TempDir tmp_{"skillab-tools-test"};
  fs::path dir_ = tmp_.path;
};

// Rows of a 1-D two-state signal (A for 60 rows, then B for 60, then A again).
std::vector<double> two_state_rows(std::size_t& rows) {
  skillab::Rng rng(11);
  std::vector<double> v;
  for (int seg = 0; seg < 3; ++seg)
    for (int i = 0; i < 60; ++i) v.push_back((seg == 1 ? 1.0 : -1.0) + 0.03 * rng.normal());
  rows = v.size();
  return v;
}

// The same clusterer made in this process, to reproduce what the command must have computed.
std::shared_ptr<skillab::Clusterer> local_roc() {
  static skillab::PluginLoader loader;
  const skillab::ConfigNode section = skillab::ConfigNode::parse("{}", "<test>");
  skillab::PluginArgs args;
  args.config = &section;
  args.section = "clusterer";
  auto c = loader.create<skillab::Clusterer>("roc", args);
  c->initialize(1);
  return c;
}

}  // namespace

// With a clusterer only, apply trains on all rows and then writes each row, its nearest cluster and
// the distance, exactly as the same plugin run here gives them.
TEST_F(Commands, ApplyClustererFinalOutputs) {
  std::size_t rows;
  const auto x = two_state_rows(rows);
  skillab::write_npy(path("x.npy"), {rows, 1}, x.data(), skillab::NpyDtype::Float32);
  const std::string cfg = file("c.yaml", "clusterer: roc\n");
  const auto r = run("apply " + cfg + " --input " + path("x.npy") + " --output " + path("y.npy"));
  ASSERT_EQ(r.code, 0) << r.output;
  const auto y = skillab::read_npy(path("y.npy"));
  ASSERT_EQ(y.shape, (std::vector<std::size_t>{rows, 3}));
  auto roc = local_roc();
  std::vector<float> xf(x.begin(), x.end());
  for (std::size_t i = 0; i < rows; ++i) roc->update(Eigen::VectorXd::Constant(1, xf[i]));
  for (std::size_t i = 0; i < rows; ++i) {
    const Eigen::VectorXd v = Eigen::VectorXd::Constant(1, xf[i]);
    EXPECT_EQ(y.at(i, 0), xf[i]) << i;
    EXPECT_EQ(y.at(i, 1), roc->assign(v)) << i;
    EXPECT_EQ(y.at(i, 2), roc->distance(v)) << i;
  }
}

// With --online, each row carries the clusterer's winner, error and total error of its own update;
// the error jumps when state B first appears (row 60).
TEST_F(Commands, ApplyOnlineColumns) {
  std::size_t rows;
  const auto x = two_state_rows(rows);
  skillab::write_npy(path("x.npy"), {rows, 1}, x.data());
  const std::string cfg = file("c.yaml", "clusterer: roc\n");
  const auto r = run("apply " + cfg + " --input " + path("x.npy") + " --output " + path("y.npy") +
                     " --online");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto y = skillab::read_npy(path("y.npy"));
  ASSERT_EQ(y.shape, (std::vector<std::size_t>{rows, 4}));
  auto roc = local_roc();
  for (std::size_t i = 0; i < rows; ++i) {
    const auto s = roc->update(Eigen::VectorXd::Constant(1, x[i]));
    EXPECT_EQ(y.at(i, 0), x[i]);
    EXPECT_EQ(y.at(i, 1), s.winner);
    EXPECT_EQ(y.at(i, 2), s.error);
    EXPECT_EQ(y.at(i, 3), s.total_error);
  }
  EXPECT_EQ(y.at(0, 1), -1.0);
  EXPECT_GT(y.at(60, 2), 1.5);
  EXPECT_LT(y.at(59, 2), 0.3);
}

// Overrides reach the plugin: max_clusters=1 is out of range and exits 2 naming the override.
TEST_F(Commands, ApplyOverrides) {
  std::size_t rows;
  const auto x = two_state_rows(rows);
  skillab::write_npy(path("x.npy"), {rows, 1}, x.data());
  const std::string cfg = file("c.yaml", "clusterer: roc\n");
  const auto r = run("apply " + cfg + " clusterer.max_clusters=1 --input " + path("x.npy") +
                     " --output " + path("y.npy"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "clusterer.max_clusters=1")) << r.output;
  const auto ok = run("apply " + cfg + " clusterer=online_kmeans --input " + path("x.npy") +
                      " --output " + path("y.npy"));
  EXPECT_EQ(ok.code, 0) << ok.output;
}

// With an encoder (if the incsfa plugin is built) the output has J + 2 finite columns.
TEST_F(Commands, ApplyWithEncoder) {
  const fs::path so = skillab_binary().parent_path().parent_path() /
                      "lib/skillab/plugins/skillab_encoder_incsfa.so";
  if (!fs::exists(so) || !fs::exists(fs::path(SKILLAB_SOURCE_DIR) / "configs/encoder/incsfa.yaml"))
    GTEST_SKIP() << "the incsfa encoder is not built";
  skillab::Rng rng(3);
  const std::size_t rows = 400, cols = 5;
  std::vector<double> x(rows * cols);
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < cols; ++j)
      x[i * cols + j] = std::sin(0.05 * i * (j + 1)) + 0.01 * rng.normal();
  skillab::write_npy(path("x.npy"), {rows, cols}, x.data());
  const std::string cfg = file("c.yaml", "encoder: incsfa\nclusterer: roc\n");
  const auto r = run("apply " + cfg + " --input " + path("x.npy") + " --output " + path("y.npy"));
  ASSERT_EQ(r.code, 0) << r.output;
  const auto y = skillab::read_npy(path("y.npy"));
  EXPECT_EQ(y.shape[0], rows);
  EXPECT_GE(y.shape[1], 3u);
}

// An encoder asked for more outputs than the input has columns exits 2 naming output_dim, where it
// was set and the column count, and writes nothing (it used to return repeated features).
TEST_F(Commands, ApplyOutputDimBeyondColumns) {
  const fs::path so = skillab_binary().parent_path().parent_path() /
                      "lib/skillab/plugins/skillab_encoder_incsfa.so";
  if (!fs::exists(so) || !fs::exists(fs::path(SKILLAB_SOURCE_DIR) / "configs/encoder/incsfa.yaml"))
    GTEST_SKIP() << "the incsfa encoder is not built";
  skillab::Rng rng(5);
  const std::size_t rows = 200, cols = 3;
  std::vector<double> x(rows * cols);
  for (auto& v : x) v = rng.normal();
  skillab::write_npy(path("x.npy"), {rows, cols}, x.data());
  const std::string cfg = file("c.yaml", "encoder: incsfa\n");
  auto r = run("apply " + cfg + " encoder.output_dim=5 --input " + path("x.npy") + " --output " +
               path("y.npy"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "encoder.output_dim is 5 (override `encoder.output_dim=5`)") &&
              has(r.output, "more than the 3 columns of " + path("x.npy")))
      << r.output;
  EXPECT_FALSE(fs::exists(path("y.npy")));
  r = run("apply " + cfg + " encoder.output_dim=3 --input " + path("x.npy") + " --output " +
          path("y.npy"));
  EXPECT_EQ(r.code, 0) << r.output;
}

// Bad inputs exit 2 with a message naming the file (and the row for a bad value).
TEST_F(Commands, ApplyBadInputs) {
  const std::string cfg = file("c.yaml", "clusterer: roc\n");
  std::vector<double> v(20, 0.5);
  std::string bytes = skillab::format_npy({10, 2}, v.data());
  const double nan = std::nan("");
  std::memcpy(bytes.data() + bytes.size() - 8 * 5, &nan, 8);  // element 15 = row 7, column 1
  const std::string bad = file("bad.npy", bytes);
  auto r = run("apply " + cfg + " --input " + bad + " --output " + path("y.npy"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, bad) && has(r.output, "row 7, column 1") && has(r.output, "NaN"))
      << r.output;
  const std::string cut = file("cut.npy", skillab::format_npy({10, 2}, v.data()).substr(0, 200));
  r = run("apply " + cfg + " --input " + cut + " --output " + path("y.npy"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, cut) && has(r.output, "truncated")) << r.output;
  const std::string cube = file("cube.npy", skillab::format_npy({2, 2, 5}, v.data()));
  r = run("apply " + cfg + " --input " + cube + " --output " + path("y.npy"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "expected a 2-D array")) << r.output;
  r = run("apply " + cfg + " --input " + path("missing.npy") + " --output " + path("y.npy"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "missing.npy")) << r.output;
  r = run("apply " + cfg + " --output " + path("y.npy"));
  EXPECT_EQ(r.code, 2) << r.output;
  const std::string none = file("none.yaml", "seed: 1\n");
  r = run("apply " + none + " --input " + cube + " --output " + path("y.npy"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "neither an encoder nor a clusterer")) << r.output;
  EXPECT_FALSE(fs::exists(path("y.npy")));
}

namespace {
// The internal MDP of the paper's eq. (5) with N = 2 and R(0, stay) = 1, R(1, switch) = 0.5.
void write_internal(const std::string& p, const std::string& r) {
  const std::vector<double> P = {1, 0, 0, 1, /* state 1 */ 0, 1, 1, 0};
  const std::vector<double> R = {1, 0, 0, 0.5};
  skillab::write_npy(p, {2, 2, 2}, P.data());
  skillab::write_npy(r, {2, 2}, R.data());
}
std::vector<std::vector<double>> read_csv(const std::string& path, std::string& header) {
  std::ifstream in(path);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}
}  // namespace

// solve writes the hand-derived policy (stay in 0, switch from 1) and Q values for both learners,
// and --gamma changes them as the closed form says.
TEST_F(Commands, SolveInternalMdp) {
  write_internal(path("P.npy"), path("R.npy"));
  const std::string cfg = file("l.yaml", "learner: lspi\n");
  for (const std::string extra : {"", " learner=value_iteration"}) {
    for (const double g : {0.9, 0.5}) {
      const auto r =
          run("solve " + cfg + extra + " --transitions " + path("P.npy") + " --rewards " +
              path("R.npy") + " --gamma " + std::to_string(g) + " --output " + path("policy.csv"));
      ASSERT_EQ(r.code, 0) << r.output;
      std::string header;
      const auto rows = read_csv(path("policy.csv"), header);
      EXPECT_EQ(header, "state,action,q0,q1");
      ASSERT_EQ(rows.size(), 2u);
      const double v0 = 1 / (1 - g), v1 = 0.5 + g * v0;
      EXPECT_EQ(rows[0][1], 0);
      EXPECT_EQ(rows[1][1], 1);
      EXPECT_NEAR(rows[0][2], v0, 1e-9) << extra;
      EXPECT_NEAR(rows[0][3], g * v1, 1e-9) << extra;
      EXPECT_NEAR(rows[1][2], g * v1, 1e-9) << extra;
      EXPECT_NEAR(rows[1][3], v1, 1e-9) << extra;
    }
  }
}

// Malformed models exit 2: a row of P not summing to 1 (named by state and action), mismatched
// shapes, γ outside [0, 1), an all-zero row unless --allow-no-data.
TEST_F(Commands, SolveBadInputs) {
  const std::string cfg = file("l.yaml", "learner: lspi\n");
  write_internal(path("P.npy"), path("R.npy"));
  std::vector<double> P = {1, 0, 0, 1, 0.5, 0.2, 1, 0};
  skillab::write_npy(path("Pbad.npy"), {2, 2, 2}, P.data());
  const std::string out = " --output " + path("policy.csv");
  auto r = run("solve " + cfg + " --transitions " + path("Pbad.npy") + " --rewards " +
               path("R.npy") + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "Pbad.npy") && has(r.output, "state 1, action 0") &&
              has(r.output, "0.7"))
      << r.output;
  r = run("solve " + cfg + " --transitions " + path("R.npy") + " --rewards " + path("R.npy") + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "expected a 3-D array")) << r.output;
  const std::vector<double> R3 = {1, 2, 3};
  skillab::write_npy(path("R3.npy"), {1, 3}, R3.data());
  r = run("solve " + cfg + " --transitions " + path("P.npy") + " --rewards " + path("R3.npy") +
          out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "R3.npy") && has(r.output, "(states, actions) = (2, 2)")) << r.output;
  r = run("solve " + cfg + " --transitions " + path("P.npy") + " --rewards " + path("R.npy") +
          " --gamma 1" + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "gamma")) << r.output;
  P = {1, 0, 0, 1, 0, 0, 1, 0};
  skillab::write_npy(path("Pzero.npy"), {2, 2, 2}, P.data());
  r = run("solve " + cfg + " --transitions " + path("Pzero.npy") + " --rewards " + path("R.npy") +
          out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "--allow-no-data")) << r.output;
  EXPECT_FALSE(fs::exists(path("policy.csv")));
  r = run("solve " + cfg + " --transitions " + path("Pzero.npy") + " --rewards " + path("R.npy") +
          " --allow-no-data" + out);
  EXPECT_EQ(r.code, 0) << r.output;
  const std::string no_learner = file("n.yaml", "clusterer: roc\n");
  r = run("solve " + no_learner + " --transitions " + path("P.npy") + " --rewards " +
          path("R.npy") + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "learner")) << r.output;
}

// Rewards that overflow the values (R = 1e308) make no solution: both learners exit 2 with a
// message naming the non-finite Q value and write no output, instead of "converged" and Q = inf or
// nan.
TEST_F(Commands, SolveNonFiniteSolutionFails) {
  const std::string cfg = file("l.yaml", "learner: lspi\n");
  write_internal(path("P.npy"), path("R.npy"));
  const std::vector<double> R = {1e308, 1e308, 1e308, 1e308};
  skillab::write_npy(path("Rbig.npy"), {2, 2}, R.data());
  for (const std::string extra : {"", " learner=value_iteration"}) {
    const auto r = run("solve " + cfg + extra + " --transitions " + path("P.npy") + " --rewards " +
                       path("Rbig.npy") + " --output " + path("big.csv"));
    EXPECT_EQ(r.code, 2) << extra << r.output;
    EXPECT_TRUE(has(r.output, "the solution is not finite: Q(state ") && has(r.output, "Rbig.npy"))
        << r.output;
    EXPECT_FALSE(has(r.output, "converged")) << r.output;
    EXPECT_FALSE(fs::exists(path("big.csv")));
  }
}
