// `skillab run --resume` on the grid continual run: SIGKILLs at points drawn from a seeded
// generator (after the 1st, 2nd or 3rd freeze, or in the evaluation), each resumed until the run
// completes, give the same files byte for byte as an uninterrupted run of the same seed (all but
// run.log, summary.json and report.html, which hold the wall times); and a resume that cannot go
// on (a complete run, no checkpoint, another config, a truncated or altered checkpoint) exits 2
// with a message saying why, changing nothing.
#include <gtest/gtest.h>

#include "skillab/process.hpp"
#include "skillab/rng.hpp"
#include "support.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

using skillab::test::read_text;

fs::path bin_dir() { return skillab::test::skillab_binary().parent_path(); }

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

int count_of(const std::string& s, const std::string& part) {
  int n = 0;
  for (auto p = s.find(part); p != std::string::npos; p = s.find(part, p + 1)) ++n;
  return n;
}

const std::string kContinual =
    std::string(SKILLAB_SOURCE_DIR) + "/configs/experiment/continual.yaml";
const std::vector<std::string> kArgs = {"simulator=grid", "renderer=sketch", "roadmap=grid_trm",
                                        "output.figures=false", "seed=0"};

// Every regular file under `dir` but the lock, with its content.
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "run.lock")
      out[fs::relative(e.path(), dir).string()] = read_text(e.path());
  return out;
}

// Expects `got` to hold every file of `want` with the same bytes, but the three that hold wall
// times.
void expect_same_files(const std::map<std::string, std::string>& want,
                       const std::map<std::string, std::string>& got, const std::string& after) {
  for (const auto& [name, bytes] : want) {
    if (name == "run.log" || name == "summary.json" || name == "report.html") continue;
    ASSERT_TRUE(got.count(name)) << name << " is missing after " << after;
    EXPECT_TRUE(got.at(name) == bytes) << name << " differs after " << after;
  }
}

class Resume : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!skillab::test::grid_plugins_built())
      GTEST_SKIP() << "the grid-world plugins are not built";
    fs::create_directories(dir_ / "cache");
  }

  std::vector<std::string> argv(const std::vector<std::string>& tail) const {
    std::vector<std::string> a = {"/usr/bin/env", "SKILLAB_CACHE_DIR=" + (dir_ / "cache").string(),
                                  (bin_dir() / "skillab").string(), "run"};
    a.insert(a.end(), tail.begin(), tail.end());
    a.emplace_back("--no-progress");
    return a;
  }
  std::vector<std::string> fresh(const fs::path& out) const {
    std::vector<std::string> t = {kContinual};
    t.insert(t.end(), kArgs.begin(), kArgs.end());
    t.insert(t.end(), {"--out", out.string()});
    return t;
  }

  skillab::test::ShellResult shell(const std::vector<std::string>& tail) const {
    std::string cmd;
    for (const auto& a : argv(tail)) cmd += "'" + a + "' ";
    return skillab::test::run_shell(cmd);
  }

  // Starts `skillab run` with `tail`; SIGKILLs it once run.log holds `marker` `times` times
  // (counted after `skip` bytes of the log), `delay_ms` later. Returns false if it ended first.
  bool kill_at(const std::vector<std::string>& tail, const fs::path& out, const std::string& marker,
               int times, int delay_ms, std::size_t skip) const {
    const pid_t pid = skillab::spawn(skillab::CArgv(argv(tail)));
    EXPECT_GT(pid, 0);
    int st = 0;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < until) {
      if (::waitpid(pid, &st, WNOHANG) == pid) return false;
      const std::string log = read_text(out / "run.log");
      if (log.size() > skip && count_of(log.substr(skip), marker) >= times) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &st, 0);
    return WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL;
  }

  skillab::test::TempDir tmp_{"skillab-resume-test"};
  fs::path dir_ = tmp_.path;
};

}  // namespace

TEST_F(Resume, KilledRunsResumeToTheUninterruptedFiles) {
  const fs::path ref = dir_ / "ref";
  const auto r = shell(fresh(ref));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string ref_log = read_text(ref / "run.log");
  ASSERT_EQ(count_of(ref_log, "froze module"), 3) << "the reference run no longer makes 3 modules";
  EXPECT_FALSE(fs::exists(ref / "checkpoint.bin")) << "a complete run keeps no checkpoint";
  const auto want = files_of(ref);

  // Three kills, each at a stage and delay drawn from the seeded stream: after the k-th freeze's
  // log line (the checkpoint follows once its skill is built), or after the curiosity stage.
  skillab::Rng rng(20261224);
  for (int k = 0; k < 3; ++k) {
    const fs::path out = dir_ / ("k" + std::to_string(k));
    const int stage = rng.integer(1, 4);
    const int delay = rng.integer(0, 400);
    const std::string marker = stage <= 3 ? "froze module" : "] curiosity: ";
    const bool killed = kill_at(fresh(out), out, marker, stage <= 3 ? stage : 1, delay, 0);
    SCOPED_TRACE("kill " + std::to_string(k) + ": stage " + std::to_string(stage) + ", " +
                 std::to_string(delay) + " ms after its marker");
    int resumes = 0;
    if (killed) {
      ASSERT_TRUE(fs::exists(out / "INCOMPLETE"));
      if (!fs::exists(out / "checkpoint.bin")) {
        // Killed before the first durable point was written: the resume says to run it again.
        const auto n = shell({"--resume", out.string()});
        EXPECT_EQ(n.exit_code, 2) << n.output;
        EXPECT_TRUE(has(n.output, "holds no checkpoint") && has(n.output, "--overwrite"))
            << n.output;
        auto tail = fresh(out);
        tail.emplace_back("--overwrite");
        ASSERT_EQ(shell(tail).exit_code, 0);
      } else {
        // Killed once more while resuming, half of the time, then resumed to the end.
        if (rng.bernoulli(0.5)) {
          const std::size_t skip = read_text(out / "run.log").size();
          kill_at({"--resume", out.string()}, out, "resumed from", 1, rng.integer(50, 800), skip);
          ++resumes;
        }
        // What a kill leaves half-written (write_file_atomic's `<name>.tmp.<pid>`, here planted
        // where a kill during a freeze would leave one) is gone once the run completes.
        std::ofstream(out / "samples.csv.tmp.4242424") << "half";
        if (fs::exists(out / "abstractions"))
          std::ofstream(out / "abstractions" / "encoder.bin.tmp.4242425") << "half";
        const auto res = shell({"--resume", out.string()});
        ASSERT_EQ(res.exit_code, 0) << res.output;
        ++resumes;
        EXPECT_TRUE(has(read_text(out / "run.log"), "resumed from"));
      }
    }
    EXPECT_FALSE(fs::exists(out / "INCOMPLETE"));
    const auto got = files_of(out);
    expect_same_files(want, got, std::to_string(resumes) + " resumes");
    EXPECT_EQ(got.size(), want.size());
  }
}

TEST_F(Resume, RefusesWhatItCannotContinue) {
  // Killed once its second freeze is logged: the first freeze's checkpoint is there.
  const fs::path out = dir_ / "run";
  ASSERT_TRUE(kill_at(fresh(out), out, "froze module", 2, 0, 0));
  ASSERT_TRUE(fs::exists(out / "checkpoint.bin"));
  const auto before = files_of(out);

  // Another config, or overrides without one.
  std::vector<std::string> other = {"--resume", out.string(), kContinual};
  other.insert(other.end(), kArgs.begin(), kArgs.end());
  other.back() = "seed=1";  // kArgs' seed
  auto r = shell(other);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "resolves to another config than the run's config.yaml")) << r.output;
  r = shell({"--resume", out.string(), "--seed", "0"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "a run resumes with its own config")) << r.output;
  EXPECT_TRUE(files_of(out) == before) << "a refused resume changed the run's files";

  // A truncated, an altered and a foreign checkpoint: refused before anything changes.
  const std::string good = read_text(out / "checkpoint.bin");
  for (int kind = 0; kind < 3; ++kind) {
    std::string bad = good;
    if (kind == 0) bad.resize(bad.size() / 2);
    if (kind == 1) bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x10);
    if (kind == 2) bad = "not a checkpoint";
    std::ofstream(out / "checkpoint.bin", std::ios::binary | std::ios::trunc) << bad;
    auto expect = before;
    expect["checkpoint.bin"] = bad;
    r = shell({"--resume", out.string()});
    EXPECT_EQ(r.exit_code, 2) << kind << r.output;
    EXPECT_TRUE(has(r.output, "checkpoint.bin: corrupt or truncated checkpoint") &&
                has(r.output, "nothing was changed"))
        << kind << r.output;
    EXPECT_TRUE(files_of(out) == expect) << kind << ": a refused resume changed the run's files";
  }
  // No checkpoint: the run is to be started again.
  fs::remove(out / "checkpoint.bin");
  r = shell({"--resume", out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "holds no checkpoint") && has(r.output, "--overwrite")) << r.output;

  // The good checkpoint back: the run completes, and a complete run is not resumed.
  std::ofstream(out / "checkpoint.bin", std::ios::binary | std::ios::trunc) << good;
  r = shell({"--resume", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "checkpoint.bin"));
  r = shell({"--resume", out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "the run is complete")) << r.output;
}

TEST_F(Resume, AResidualRunFindsTheGraspResumesAndLoads) {
  // Shows, on grid seed 5 with curiosity.residual (20 whitening dimensions for the residual
  // module): the second module, learned with the topple module's output taken out, is the grasp
  // by the world's own labels (it is "cup away from home" without residual, see findings.md); a
  // kill after the first freeze (the adaptive module is then residual) resumes to the same files;
  // and a new run loads the residual abstraction, its earlier module with it.
  const std::string curious = std::string(SKILLAB_SOURCE_DIR) + "/configs/experiment/curious.yaml";
  const auto tail = [&](const fs::path& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> t = {curious,
                                  "simulator=grid",
                                  "renderer=sketch",
                                  "roadmap=grid_trm",
                                  "output.figures=false",
                                  "seed=5",
                                  "curiosity.residual=true",
                                  "+encoder.residual.max_whitening_dim=20"};
    t.insert(t.end(), extra.begin(), extra.end());
    t.insert(t.end(), {"--out", out.string()});
    return t;
  };
  const fs::path ref = dir_ / "residual_ref";
  const auto r = shell(tail(ref));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string summary = read_text(ref / "summary.json");
  const std::string log = read_text(ref / "run.log");
  ASSERT_EQ(count_of(log, "froze module"), 2) << log;
  // Abstraction 2's evaluation: named by its best label, cup_grasped alone.
  const auto second = summary.find("\"id\": 2");
  ASSERT_NE(second, std::string::npos) << summary;
  const auto label = summary.find("\"matched_label\": ", second);
  ASSERT_NE(label, std::string::npos);
  EXPECT_EQ(summary.substr(label + 17, 13), "\"cup_grasped\"") << summary.substr(second, 600);

  const fs::path out = dir_ / "residual_killed";
  {
    // Killed 200 ms after the first checkpoint (written once the first freeze's skill is built).
    const pid_t pid = skillab::spawn(skillab::CArgv(argv(tail(out))));
    ASSERT_GT(pid, 0);
    int st = 0;
    bool ended = false;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!fs::exists(out / "checkpoint.bin") && std::chrono::steady_clock::now() < until)
      if (::waitpid(pid, &st, WNOHANG) == pid) {
        ended = true;
        break;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    ASSERT_FALSE(ended) << "the run ended before its first checkpoint";
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &st, 0);
    ASSERT_TRUE(WIFSIGNALED(st)) << "the run ended within 200 ms of its first checkpoint";
  }
  ASSERT_TRUE(fs::exists(out / "checkpoint.bin"));
  const auto res = shell({"--resume", out.string()});
  ASSERT_EQ(res.exit_code, 0) << res.output;
  expect_same_files(files_of(ref), files_of(out), "the resume");

  // Loading both abstractions (the second residual over the first) into a run that learns no more.
  const fs::path loaded = dir_ / "residual_loaded";
  const auto l = shell(tail(loaded, {"curiosity.max_samples=200", "curiosity.min_samples=0",
                                     "abstractions.load=" + ref.string()}));
  ASSERT_EQ(l.exit_code, 0) << l.output;
  EXPECT_TRUE(has(read_text(loaded / "run.log"), "loaded abstraction 2 (option 'explore_cup')"))
      << read_text(loaded / "run.log");
}
