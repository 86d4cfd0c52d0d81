// End-to-end tests of `skillab run` on the grid world: --overwrite removes the old run's files (or
// refuses), INCOMPLETE marks a directory until its run has finished, run.log is written as the run
// goes, SIGINT / SIGTERM end a run with a line in its log and exit 130 / 143, and a second run into
// the directory of one that is going is refused (its lock).
#include <gtest/gtest.h>

#include "skillab/process.hpp"
#include "support.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

fs::path bin_dir() { return skillab::test::skillab_binary().parent_path(); }

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

using skillab::test::read_text;

const std::string kTopple = std::string(SKILLAB_SOURCE_DIR) + "/configs/experiment/topple.yaml";
const std::vector<std::string> kGrid = {"simulator=grid", "renderer=sketch", "roadmap=grid_trm",
                                        "output.figures=false"};

class RunCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!skillab::test::grid_plugins_built())
      GTEST_SKIP() << "the grid-world plugins are not built";
    fs::create_directories(dir_ / "cache");
  }

  // `skillab run` with the grid world and `extra`, to completion.
  // Runs in dir_ (where the default runs/ would be).
  skillab::test::ShellResult run(const std::string& extra) const {
    std::string cmd = "cd " + dir_.string() + " && SKILLAB_CACHE_DIR=" + (dir_ / "cache").string() +
                      " " + (bin_dir() / "skillab").string() + " run " + kTopple;
    for (const auto& g : kGrid) cmd += " " + g;
    return skillab::test::run_shell(cmd + " " + extra);
  }

  // Starts `skillab run` (grid world, never freezing a module, so it runs until stopped) into
  // `out`, stdout and stderr to /dev/null; returns its pid.
  pid_t start_endless(const fs::path& out) const {
    std::vector<std::string> args = {"/usr/bin/env",
                                     "SKILLAB_CACHE_DIR=" + (dir_ / "cache").string(),
                                     (bin_dir() / "skillab").string(), "run", kTopple};
    for (const auto& g : kGrid) args.push_back(g);
    for (const char* a : {"curiosity.delta=1e-12", "curiosity.max_samples=1000000000", "--out"})
      args.emplace_back(a);
    args.push_back(out.string());
    return skillab::spawn(skillab::CArgv(args));
  }

  skillab::test::TempDir tmp_{"skillab-run-test"};
  fs::path dir_ = tmp_.path;
};

// Waits until `file` holds `part` (up to `seconds`).
bool wait_for(const fs::path& file, const std::string& part, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (has(read_text(file), part)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace

// --overwrite removes the previous run's files first: a stale abstraction, figure and partial file
// do not survive into the new run, and the finished run leaves no INCOMPLETE.
TEST_F(RunCommand, OverwriteRemovesTheOldRun) {
  const fs::path out = dir_ / "run";
  auto r = run("--out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "INCOMPLETE"));
  EXPECT_TRUE(has(read_text(out / "run.log"), "run directory")) << read_text(out / "run.log");
  // A stale run: an abstraction this run does not make, a figure, a partial file.
  fs::create_directories(out / "abstractions" / "abstraction_2");
  std::ofstream(out / "abstractions" / "abstraction_2" / "meta.json") << "{}";
  fs::create_directories(out / "figures");
  std::ofstream(out / "figures" / "abstraction_9.png") << "stale";
  std::ofstream(out / "metrics.csv.partial") << "stale";
  r = run("--out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "already holds a run") && has(r.output, "--overwrite")) << r.output;
  r = run("seed=3 --overwrite --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "abstractions" / "abstraction_2"));
  EXPECT_FALSE(fs::exists(out / "figures" / "abstraction_9.png"));
  EXPECT_FALSE(fs::exists(out / "metrics.csv.partial"));
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(has(read_text(out / "config.yaml"), "seed: 3"));
}

// --overwrite refuses a directory that holds files a run does not write, names them, and removes
// nothing.
TEST_F(RunCommand, OverwriteRefusesForeignFiles) {
  const fs::path out = dir_ / "mixed";
  fs::create_directories(out / "data");
  std::ofstream(out / "config.yaml") << "seed: 0\n";
  std::ofstream(out / "notes.txt") << "mine";
  const auto r = run("--overwrite --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "data/, notes.txt") && has(r.output, "nothing was removed"))
      << r.output;
  EXPECT_TRUE(fs::exists(out / "config.yaml"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
}

// An empty --out is an error before anything is written (not runs/<config>-<date>).
TEST_F(RunCommand, EmptyOutIsRefused) {
  const auto r = run("--out ''");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "--out: the path is empty")) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "runs"));
}

// While a run goes its log is on disk (flushed line by line) and INCOMPLETE marks the directory;
// SIGTERM ends it with exit 143, SIGINT with 130, each with a last log line saying it was
// interrupted and INCOMPLETE saying so.
// --threads N is the override threads=N: it is recorded in overrides.yaml and the run reports the
// threads it used; a value that is neither auto nor a count is refused with exit 2, naming it.
TEST_F(RunCommand, ThreadsOptionIsTheOverride) {
  const fs::path out = dir_ / "threads";
  const auto r = run("--no-progress --threads 2 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(read_text(out / "overrides.yaml"), "threads=2"));
  EXPECT_TRUE(has(read_text(out / "summary.json"), "\"threads\": 2"));
  const auto bad = run("--no-progress --threads many --out " + (dir_ / "bad").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(has(bad.output, "threads: expected auto or a number of threads")) << bad.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

TEST_F(RunCommand, SignalsEndTheRunWithALogLine) {
  for (const int sig : {SIGTERM, SIGINT}) {
    const fs::path out = dir_ / ("sig" + std::to_string(sig));
    const pid_t pid = start_endless(out);
    ASSERT_GT(pid, 0);
    const bool logged = wait_for(out / "run.log", "run directory", 60);
    EXPECT_TRUE(logged) << "run.log stayed empty while the run went on";
    EXPECT_TRUE(has(read_text(out / "INCOMPLETE"), "has not completed"));
    ::kill(pid, sig);
    int st = 0;
    const auto t0 = std::chrono::steady_clock::now();
    ::waitpid(pid, &st, 0);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(WIFEXITED(st)) << "killed by signal " << (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    EXPECT_EQ(WEXITSTATUS(st), 128 + sig);
    EXPECT_LT(took, 10.0);
    const std::string log = read_text(out / "run.log");
    const std::string name = sig == SIGTERM ? "SIGTERM" : "SIGINT";
    EXPECT_TRUE(has(log, "run interrupted by " + name)) << log;
    EXPECT_TRUE(has(read_text(out / "INCOMPLETE"), "interrupted by " + name))
        << read_text(out / "INCOMPLETE");
  }
}

namespace {

// Every regular file under `dir` (relative path) with its content.
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read_text(e.path());
  return out;
}

}  // namespace

// A run holds its directory: while it goes (stopped with SIGSTOP, so its files stand still) a
// second run into it, with or without --overwrite, exits 2 naming the directory and the first
// run's process and start time, and changes nothing; once the first is killed with SIGKILL the
// kernel has released the lock and a new run takes the directory.
TEST_F(RunCommand, SecondRunIntoARunningOnesDirectoryIsRefused) {
  const fs::path out = dir_ / "held";
  const pid_t pid = start_endless(out);
  ASSERT_GT(pid, 0);
  const bool started = wait_for(out / "run.log", "joins the internal state set", 60);
  ::kill(pid, SIGSTOP);
  ASSERT_TRUE(started) << read_text(out / "run.log");
  const std::string lock = read_text(out / "run.lock");
  EXPECT_TRUE(has(lock, "pid " + std::to_string(pid) + "\n") && has(lock, "program skillab run") &&
              has(lock, "started 20"))
      << lock;
  const auto before = files_of(out);
  for (const char* flag : {"", "--overwrite "}) {
    const auto r = run(std::string(flag) + "seed=2 --no-progress --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << flag << r.output;
    EXPECT_TRUE(
        has(r.output, "output directory " + out.string() + " is in use by another run: process " +
                          std::to_string(pid) + " (skillab run on host ") &&
        has(r.output, ", started 20") && has(r.output, "(kill " + std::to_string(pid) + ")"))
        << r.output;
    EXPECT_TRUE(files_of(out) == before) << "the refused run changed the first run's files";
  }
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
  auto r = run("--no-progress --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "already holds a run")) << r.output;
  // The killed run's INCOMPLETE is named as an interrupted run, with the way out.
  EXPECT_TRUE(has(r.output, "it did not complete") && has(r.output, "interrupted") &&
              has(r.output, "pass --overwrite to run it again there"))
      << r.output;
  r = run("--no-progress --overwrite --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "INCOMPLETE"));
  EXPECT_FALSE(has(read_text(out / "run.lock"), "pid " + std::to_string(pid) + "\n"));
}

// Cells and delays beyond int range are refused by `validate` and `run` with exit 2 and the
// override named (they used to wrap: a segfault, or a cell silently (0, 0)); nothing is written.
TEST_F(RunCommand, IntegersBeyondIntRangeExitTwo) {
  for (const std::string ov :
       {"simulator.cup.home=[3000000000,2]", "simulator.tray.cell=[2147483648,0]",
        "simulator.tray.cell=[4294967296,0]",
        "simulator.interactor.delay=[2147483648,2147483648]"}) {
    std::string cmd = (bin_dir() / "skillab").string() + " validate " + kTopple;
    for (const auto& g : kGrid) cmd += " " + g;
    const auto v = skillab::test::run_shell(cmd + " '" + ov + "'");
    EXPECT_EQ(v.exit_code, 2) << ov << v.output;
    EXPECT_TRUE(has(v.output, "override `" + ov + "`") && has(v.output, "is out of range"))
        << v.output;
    const fs::path out = dir_ / "big";
    const auto r = run("'" + ov + "' --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << ov << r.output;
    EXPECT_FALSE(fs::exists(out)) << ov;
  }
}

// --overwrite refuses to delete the run the same config loads (abstractions.load inside --out):
// exit 2, and every file of that run is still there.
TEST_F(RunCommand, OverwriteNeverDeletesWhatTheRunLoads) {
  const fs::path base = dir_ / "base", self = dir_ / "self";
  auto r = run("--no-progress --out " + base.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  fs::copy(base, self, fs::copy_options::recursive);
  fs::remove(self / "run.lock");
  const auto before = files_of(self);
  for (const std::string& load : {self.string(), (self / "abstractions").string()}) {
    r = run("abstractions.load=" + load + " --no-progress --overwrite --out " + self.string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_TRUE(has(r.output, "overwriting would delete what the run is about to load") &&
                has(r.output, "nothing was removed"))
        << r.output;
    auto now = files_of(self);
    now.erase("run.lock");
    EXPECT_TRUE(now == before) << "files of the loaded run were removed";
  }
}

// A write error on the run's CSV logs (a file size limit, `ulimit -f`) ends the run with exit 1 and
// a message naming the file; INCOMPLETE stays and the truncated table keeps its temporary name.
// Without SIGXFSZ ignored the run used to die with 153 and no word.
TEST_F(RunCommand, WriteErrorsEndTheRunWithAMessage) {
  const fs::path out = dir_ / "limited";
  fs::create_directories(out);
  std::string cmd = "cd " + dir_.string() +
                    " && export SKILLAB_CACHE_DIR=" + (dir_ / "cache").string() +
                    " && ulimit -f 1500 && " + (bin_dir() / "skillab").string() + " run " + kTopple;
  for (const auto& g : kGrid) cmd += " " + g;
  // No module freezes (nothing else is large); samples.csv outgrows the limit at about 20000 rows.
  cmd += " curiosity.delta=1e-12 curiosity.max_samples=30000";
  const auto r =
      skillab::test::run_shell("bash -c '" + cmd + " --no-progress --out " + out.string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(has(r.output, "cannot write samples.csv") && has(r.output, "File too large"))
      << r.output;
  EXPECT_TRUE(fs::exists(out / "INCOMPLETE"));
  EXPECT_TRUE(has(read_text(out / "INCOMPLETE"), "did not complete"))
      << read_text(out / "INCOMPLETE");
  EXPECT_FALSE(fs::exists(out / "samples.csv"));
  EXPECT_TRUE(fs::exists(out / "samples.csv.partial"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

// `skillab render --out` of a finished run is refused (its config.yaml stays); with --overwrite
// the run's files are removed first and the render is written.
TEST_F(RunCommand, RenderRefusesARunDirectory) {
  const fs::path out = dir_ / "finished";
  auto r = run("--no-progress --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string config = read_text(out / "config.yaml");
  std::string cmd = "cd " + dir_.string() + " && SKILLAB_CACHE_DIR=" + (dir_ / "cache").string() +
                    " " + (bin_dir() / "skillab").string() + " render " + kTopple;
  for (const auto& g : kGrid) cmd += " " + g;
  cmd += " seed=5 --steps 3 --no-video --no-progress --out " + out.string();
  r = skillab::test::run_shell(cmd);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "holds a run") && has(r.output, "--overwrite")) << r.output;
  EXPECT_EQ(read_text(out / "config.yaml"), config);
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  r = skillab::test::run_shell(cmd + " --overwrite");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "labels.csv"));
  EXPECT_TRUE(has(read_text(out / "config.yaml"), "seed: 5"));
}

// A saved skill made on an abstraction the loaded run does not hold is an error naming the skill
// and the ids there are (it used to be dropped without a word); validate and run exit 2.
TEST_F(RunCommand, ASkillWithoutItsAbstractionIsAnError) {
  const fs::path base = dir_ / "base";
  auto r = run("--no-progress --out " + base.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(base / "skills" / "skill_1" / "skill.json"));
  // The skill and its own copy of the abstraction say 5; the run's abstractions/ holds 1.
  for (const fs::path& f : {base / "skills" / "skill_1" / "skill.json",
                            base / "skills" / "skill_1" / "abstraction" / "abstraction.json"}) {
    std::string text = read_text(f);
    const std::string key = f.filename() == "skill.json" ? "\"abstraction\": 1," : "\"id\": 1,";
    const std::size_t at = text.find(key);
    ASSERT_NE(at, std::string::npos) << f << text.substr(0, 300);
    text.replace(at, key.size(), key.substr(0, key.size() - 2) + "5,");
    std::ofstream(f, std::ios::trunc) << text;
  }
  r = run("abstractions.load=" + base.string() + " --no-progress --out " + (dir_ / "g").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output,
                  "skill_1 is made on abstraction 5, which is not among the abstractions "
                  "loaded from " +
                      base.string() + " (ids: 1)"))
      << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "g"));
}

TEST_F(RunCommand, ABadResidualEncoderSettingStopsValidateAndRun) {
  // Shows: a typo in encoder.residual (read only by residual modules, made after the first freeze)
  // is refused by `skillab validate` and by `skillab run` before anything runs: exit 2, the key
  // named, no run directory left half made.
  const std::string bad = " curiosity.residual=true +encoder.residual.max_whitening=20";
  std::string validate =
      "cd " + dir_.string() + " && " + (bin_dir() / "skillab").string() + " validate " + kTopple;
  for (const auto& g : kGrid) validate += " " + g;
  const auto v = skillab::test::run_shell(validate + bad);
  EXPECT_EQ(v.exit_code, 2) << v.output;
  EXPECT_TRUE(has(v.output, "encoder.residual") && has(v.output, "max_whitening_dim")) << v.output;
  const auto r = run(bad + " --out " + (dir_ / "bad").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "encoder.residual")) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad" / "summary.json"));
  // Without curiosity.residual the map is not read: validate accepts it (a run warns so).
  const auto w = skillab::test::run_shell(validate + " +encoder.residual.max_whitening_dim=20");
  EXPECT_EQ(w.exit_code, 0) << w.output;
}
