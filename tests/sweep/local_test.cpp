// The local backend end to end through the real `skillab sweep` program: each
// run in its own process and directory, a failing, crashing or misconfigured
// run recorded as failed while the others finish,
// --resume running only what is missing or failed, Ctrl-C stopping cleanly, and
// --dry-run listing. Runs use a stand-in for `skillab run` (--runner) whose
// results follow from its config.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "skillab/json.hpp"
#include "skillab/run_dir_lock.hpp"
#include "skillab/sweep/execute.hpp"
#include "test_util.hpp"

namespace sw = skillab::sweep;
using sweeptest::col;
using sweeptest::csv;
using sweeptest::run_skillab;
using sweeptest::status_of;
using sweeptest::TempDir;

namespace {

std::vector<std::string> base_args(const fs::path& cfg, const fs::path& out,
                                   const std::string& name) {
  return {"sweep", cfg.string(), "--out",  out.string(), "--name",
          name,    "--runner",   FAKE_RUN, "--no-plots"};
}

std::vector<std::string> plus(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

// A 2 x 3 sweep runs six processes into 0000..0005 with their config and
// overrides, and results.csv holds the swept values and the numbers each run
// computed (score = 10 a + seed).
TEST(SweepLocal, RunsEveryJobInItsDirectory) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const auto r =
      run_skillab(plus(base_args(cfg, t.path / "out", "s"),
                       {"-m", "fake.a=1,2", "seed=range(0,3)", "fake.b=0.25", "-j", "2"}));
  ASSERT_EQ(r.code, 0) << r.out;
  const fs::path root = t.path / "out" / "s";
  EXPECT_TRUE(fs::is_regular_file(root / "sweep.json"));
  for (int i = 0; i < 6; ++i) {
    const fs::path d = root / ("000" + std::to_string(i));
    EXPECT_EQ(status_of(d), "ok");
    EXPECT_TRUE(fs::is_regular_file(d / "config.yaml"));
    EXPECT_TRUE(fs::is_regular_file(d / "overrides.yaml"));
    EXPECT_TRUE(fs::is_regular_file(d / "console.log"));
  }
  EXPECT_NE(sweeptest::read_text(root / "0004" / "overrides.yaml").find("fake.a=2"),
            std::string::npos);
  // Two jobs at a time share the cores: when a job's share is one core it is told `threads=1`;
  // a larger share is left to the run's `threads: auto`.
  const bool told =
      sweeptest::read_text(root / "0004" / "overrides.yaml").find("threads=1") != std::string::npos;
  EXPECT_EQ(told, sw::threads_per_job(2) == 1);
  const auto rows = csv(root / "results.csv");
  ASSERT_EQ(rows.size(), 7u);
  const auto& h = rows[0];
  const std::size_t a = col(h, "fake.a"), seed = col(h, "seed"), score = col(h, "score"),
                    status = col(h, "status"), succ = col(h, "skills.0.success_rate");
  ASSERT_NE(score, std::string::npos);
  ASSERT_NE(succ, std::string::npos);
  EXPECT_EQ(col(h, "per_step.0"), std::string::npos) << "long arrays are not headline numbers";
  for (int i = 0; i < 6; ++i) {
    const auto& row = rows[static_cast<std::size_t>(i + 1)];
    EXPECT_EQ(row[a], i < 3 ? "1" : "2");
    EXPECT_EQ(row[seed], std::to_string(i % 3));
    EXPECT_EQ(row[status], "ok");
    EXPECT_EQ(row[score], std::to_string(10 * (i < 3 ? 1 : 2) + i % 3));
    EXPECT_EQ(row[succ], "0.25");
  }
  const auto summary = csv(root / "summary.csv");
  // score over seeds 0, 1, 2 for a = 1: 10, 11, 12 → mean 11, sample std 1.
  bool found = false;
  for (const auto& row : summary)
    if (row[0] == "1" && row[1] == "score") {
      found = true;
      EXPECT_EQ(row[3], "3");
      EXPECT_EQ(row[4], "11");
      EXPECT_EQ(row[5], "1");
    }
  EXPECT_TRUE(found);
  EXPECT_TRUE(fs::is_regular_file(root / "index.html"));
  // The same sweep again is refused, pointing at --resume.
  const auto again = run_skillab(
      plus(base_args(cfg, t.path / "out", "s"), {"fake.a=1,2", "seed=range(0,3)", "fake.b=0.25"}));
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.out.find("--resume"), std::string::npos) << again.out;
  // A different sweep under the same name is refused too.
  const auto other = run_skillab(plus(base_args(cfg, t.path / "out", "s"), {"fake.a=3,4"}));
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.out.find("different sweep"), std::string::npos) << other.out;
}

// A run that fails, one that crashes and one with a bad override are recorded
// as failed (with their exit code or signal and last message) while every other
// run finishes; the sweep exits 1.
TEST(SweepLocal, FailedRunsDoNotStopTheOthers) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const fs::path out = t.path / "out";
  // Jobs: 0 fail, 1 ok, 2 crash, 3 ok, 4 bad key, 5 ok.
  sweeptest::write(t.path / "spec.yaml",
                   "base: fake.yaml\n"
                   "zip:\n"
                   "  ++fake.fail: [true, false, false, false, false, false]\n"
                   "  ++fake.crash: [false, false, true, false, false, false]\n"
                   "  fake.a: [1, 2, 3, 4, '{oops: 1}', 6]\n");
  const auto r = run_skillab({"sweep", (t.path / "spec.yaml").string(), "--out", out.string(),
                              "--runner", FAKE_RUN, "--no-plots", "-j", "2"});
  EXPECT_EQ(r.code, 1) << r.out;
  const fs::path root = out / "spec";
  const char* want[] = {"failed", "ok", "failed", "ok", "failed", "ok"};
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(status_of(root / ("000" + std::to_string(i))), want[i]) << i;
  const auto s0 = skillab::load_json(root / "0000" / "status.json");
  EXPECT_EQ(skillab::number_or(s0, "exit_code", -1), 1);
  EXPECT_EQ(skillab::string_or(s0, "error"), "fake run failed as asked");
  const auto s2 = skillab::load_json(root / "0002" / "status.json");
  EXPECT_EQ(skillab::number_or(s2, "signal", 0), SIGABRT);
  const auto s4 = skillab::load_json(root / "0004" / "status.json");
  EXPECT_EQ(skillab::number_or(s4, "exit_code", -1), 2);
  EXPECT_NE(skillab::string_or(s4, "error").find("invalid config"), std::string::npos) << s4.dump();
  const auto rows = csv(root / "results.csv");
  EXPECT_EQ(rows[6][col(rows[0], "score")], "60");
}

// --resume runs only the jobs that are missing or failed: finished runs keep
// their files untouched.
TEST(SweepLocal, ResumeRunsOnlyMissingOrFailed) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const auto args = plus(base_args(cfg, t.path / "out", "r"), {"fake.a=1,2,3", "seed=range(0,2)"});
  ASSERT_EQ(run_skillab(plus(args, {"-j", "2"})).code, 0);
  const fs::path root = t.path / "out" / "r";
  // Job 1 never ran, job 4 failed; the others are ok and are marked so we can
  // see they stay.
  fs::remove_all(root / "0001");
  auto st = skillab::load_json(root / "0004" / "status.json");
  st["status"] = "failed";
  sweeptest::write(root / "0004" / "status.json", skillab::dump_json(st));
  for (const char* d : {"0000", "0002", "0003", "0005"}) sweeptest::write(root / d / "marker", "x");
  const auto r = run_skillab(plus(args, {"--resume", "-j", "2"}));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("running 2 of 6 jobs"), std::string::npos) << r.out;
  for (const char* d : {"0000", "0001", "0002", "0003", "0004", "0005"})
    EXPECT_EQ(status_of(root / d), "ok") << d;
  for (const char* d : {"0000", "0002", "0003", "0005"})
    EXPECT_TRUE(fs::exists(root / d / "marker")) << d << " was rerun";
  // Resuming the sweep by its directory works the same way, and with nothing
  // left runs nothing.
  const auto r2 = run_skillab({"sweep", root.string(), "--resume", "--no-plots"});
  EXPECT_EQ(r2.code, 0) << r2.out;
  EXPECT_NE(r2.out.find("nothing to run"), std::string::npos) << r2.out;
  EXPECT_EQ(csv(root / "results.csv").size(), 7u);
}

// SIGINT (Ctrl-C) stops the sweep: running jobs are killed and marked
// interrupted, finished ones stay ok, jobs not started stay missing, the exit
// code is 130, and --resume finishes the rest.
TEST(SweepLocal, InterruptStopsCleanly) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  // Job 0 is quick; jobs 1.. sleep 30 s.
  sweeptest::write(t.path / "spec.yaml",
                   "base: fake.yaml\nzip: {fake.sleep: [0, 30, 30, 30, 30]}\n");
  const fs::path root = t.path / "out" / "spec";
  std::vector<std::string> args = {SKILLAB_BIN,
                                   "sweep",
                                   (t.path / "spec.yaml").string(),
                                   "--out",
                                   (t.path / "out").string(),
                                   "--runner",
                                   FAKE_RUN,
                                   "--no-plots",
                                   "-j",
                                   "2"};
  const pid_t pid = skillab::spawn(skillab::CArgv(args));
  ASSERT_GE(pid, 0);
  // Wait until job 0 finished and jobs 1 and 2 run.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline &&
         !(status_of(root / "0000") == "ok" && status_of(root / "0001") == "running" &&
           status_of(root / "0002") == "running"))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGINT);
  int wst = 0;
  waitpid(pid, &wst, 0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(wst));
  EXPECT_EQ(WEXITSTATUS(wst), 130);
  EXPECT_LT(took, 10.0) << "the sweep waited for its runs instead of stopping them";
  EXPECT_EQ(status_of(root / "0000"), "ok");
  EXPECT_EQ(status_of(root / "0001"), "interrupted");
  EXPECT_EQ(status_of(root / "0002"), "interrupted");
  EXPECT_EQ(status_of(root / "0003"), "missing");
  EXPECT_TRUE(fs::is_regular_file(root / "results.csv"));
  // The interrupted ones are what --resume would run.
  const auto dry = run_skillab({"sweep", root.string(), "--dry-run"});
  EXPECT_NE(dry.out.find("4 job(s) missing or failed"), std::string::npos) << dry.out;
}

namespace {
// True while process `pid` exists and is not a zombie.
bool process_alive(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t paren = stat.rfind(')');
  return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] != 'Z';
}
}  // namespace

// A sweep killed with SIGKILL takes its running job with it (the job is not left running), the
// job's stale "running" status reads as interrupted, and --resume runs it to ok.
TEST(SweepLocal, JobsDieWithAKilledSweep) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const fs::path hold = t.path / "hold";
  sweeptest::write(hold, "x");
  const fs::path root = t.path / "out" / "k";
  std::vector<std::string> args = {
      SKILLAB_BIN, "sweep",    cfg.string(), "--out",      (t.path / "out").string(),     "--name",
      "k",         "--runner", FAKE_RUN,     "--no-plots", "++fake.hold=" + hold.string()};
  const pid_t sweep_pid = skillab::spawn(skillab::CArgv(args));
  ASSERT_GE(sweep_pid, 0);
  // Wait until the job runs and its status names its process.
  int job_pid = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline && job_pid == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (status_of(root / "0000") == "running")
      job_pid = static_cast<int>(
          skillab::number_or(skillab::load_json(root / "0000" / "status.json"), "pid", 0));
  }
  ASSERT_GT(job_pid, 0) << "the job's status.json never named its process";
  kill(sweep_pid, SIGKILL);
  int wst = 0;
  waitpid(sweep_pid, &wst, 0);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until && process_alive(job_pid))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const bool orphan = process_alive(job_pid);
  if (orphan) kill(job_pid, SIGKILL);
  EXPECT_FALSE(orphan) << "the job outlived its killed sweep";
  EXPECT_EQ(status_of(root / "0000"), "running");  // what the killed sweep left
  const auto c = run_skillab({"sweep", "--collect", root.string(), "--no-plots"});
  EXPECT_NE(c.out.find("1 interrupted, 0 running"), std::string::npos) << c.out;
  fs::remove(hold);
  const auto r = run_skillab({"sweep", root.string(), "--resume", "--no-plots"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("running 1 of 1 jobs"), std::string::npos) << r.out;
  EXPECT_EQ(status_of(root / "0000"), "ok");
}

// A job whose directory another run holds (its lock, skillab/run_dir_lock.hpp) is not started and
// its directory is left as it was, naming the holder; the other jobs run.
TEST(SweepLocal, HeldJobDirectoryIsLeftAlone) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const fs::path root = t.path / "out" / "h";
  const skillab::RunDirLock lock(root / "0001", "skillab run");
  sweeptest::write(root / "0001" / "run.log", "the other run's log\n");
  const auto r = run_skillab(plus(base_args(cfg, t.path / "out", "h"), {"fake.a=1,2,3"}));
  EXPECT_EQ(r.code, 1) << r.out;  // a job failed
  EXPECT_NE(r.out.find("job 0001 not started: output directory " + (root / "0001").string() +
                       " is in use by another run: process " + std::to_string(::getpid()) +
                       " (skillab run on host "),
            std::string::npos)
      << r.out;
  EXPECT_EQ(status_of(root / "0000"), "ok");
  EXPECT_EQ(status_of(root / "0002"), "ok");
  EXPECT_EQ(status_of(root / "0001"), "missing");
  EXPECT_EQ(sweeptest::read_text(root / "0001" / "run.log"), "the other run's log\n");
}

// --dry-run lists every job with its number and swept overrides, and runs
// nothing.
TEST(SweepLocal, DryRunListsJobs) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const auto r =
      run_skillab({"sweep", cfg.string(), "--out", (t.path / "out").string(), "--dry-run",
                   "curiosity.delta=0.2,0.3", "seed=range(0,2)", "simulator=grid"});
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("4 runs (curiosity.delta 2 x seed 2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("common:   simulator=grid"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0000  curiosity.delta=0.2  seed=0\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0003  curiosity.delta=0.3  seed=1\n"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(t.path / "out"));
  const auto bad = run_skillab({"sweep", cfg.string(), "--dry-run", "seed=range(3,3)"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("range() is empty"), std::string::npos) << bad.out;
}

// The Slurm backend with --no-submit writes a job array script with one task
// per job (only the pending ones under --resume), the resources of the spec and
// the flags, and the task command.
TEST(SweepLocal, SlurmScriptWithoutSubmitting) {
  TempDir t;
  sweeptest::fake_config(t.path);
  sweeptest::write(t.path / "spec.yaml",
                   "base: fake.yaml\ngrid: {fake.a: [1, 2, 3]}\nseeds: 2\n"
                   "resources: {partition: short, time: '00:10:00', mem: 1G, "
                   "max_parallel: 4}\n");
  const auto r = run_skillab({"sweep", (t.path / "spec.yaml").string(), "--out",
                              (t.path / "out").string(), "--backend", "slurm", "--no-submit",
                              "--cpus-per-task", "2", "--mem", "2G", "--runner", FAKE_RUN});
  ASSERT_EQ(r.code, 0) << r.out;
  const fs::path root = fs::weakly_canonical(t.path / "out" / "spec");
  const std::string script = sweeptest::read_text(root / "sweep.sbatch");
  EXPECT_NE(script.find("#SBATCH --array=0-5%4\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --partition=short\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --time=00:10:00\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --mem=2G\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << script;
  EXPECT_NE(script.find(" sweep " + root.string() + " --task-index \"$SLURM_ARRAY_TASK_ID\""),
            std::string::npos)
      << script;
  // One task by hand, as Slurm would run it; then --resume submits only the
  // other five.
  const auto task = run_skillab({"sweep", root.string(), "--task-index", "3"});
  EXPECT_EQ(task.code, 0) << task.out;
  EXPECT_EQ(status_of(root / "0003"), "ok");
  EXPECT_EQ(status_of(root / "0002"), "missing");
  const auto r2 =
      run_skillab({"sweep", root.string(), "--backend", "slurm", "--no-submit", "--resume"});
  ASSERT_EQ(r2.code, 0) << r2.out;
  EXPECT_NE(sweeptest::read_text(root / "sweep.sbatch").find("#SBATCH --array=0-2,4-5%4\n"),
            std::string::npos);
  const auto oob = run_skillab({"sweep", root.string(), "--task-index", "6"});
  EXPECT_EQ(oob.code, 2);
}

// Without --runner each job is this skillab's own `skillab run`: a config that `skillab run`
// rejects is recorded as failed with its exit code (2) and message, job by job.
TEST(SweepLocal, RunsTheRealSkillabRun) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const auto r = run_skillab({"sweep", cfg.string(), "--out", (t.path / "out").string(), "--name",
                              "real", "seed=range(0,2)", "--no-plots"});
  EXPECT_EQ(r.code, 1) << r.out;
  for (const char* d : {"0000", "0001"}) {
    const fs::path job = t.path / "out" / "real" / d;
    EXPECT_EQ(status_of(job), "failed");
    const auto st = skillab::load_json(job / "status.json");
    EXPECT_EQ(skillab::number_or(st, "exit_code", -1), 2);
    EXPECT_NE(skillab::string_or(st, "error").find("unknown key 'fake'"), std::string::npos)
        << st.dump();
  }
}

// A real sweep of the topple experiment on the grid world: two seeds, each a full `skillab run`,
// both ok, and results.csv carries the numbers of their summary.json (skipped when the grid-world
// plugins are not built).
TEST(SweepLocal, GridWorldTopple) {
  const fs::path plugins =
      fs::path(SKILLAB_BIN).parent_path().parent_path() / "lib" / "skillab" / "plugins";
  for (const char* p :
       {"skillab_simulator_grid.so", "skillab_renderer_sketch.so", "skillab_roadmap_grid_trm.so",
        "skillab_encoder_incsfa.so", "skillab_clusterer_roc.so", "skillab_learner_lspi.so"})
    if (!fs::exists(plugins / p)) GTEST_SKIP() << p << " is not built";
  const fs::path cfg = fs::path(SKILLAB_SOURCE_DIR) / "configs" / "experiment" / "topple.yaml";
  // Whether the experiment config is valid is the pipeline's own tests' concern; this one is the
  // sweep's.
  const auto valid = run_skillab(
      {"validate", cfg.string(), "simulator=grid", "renderer=sketch", "roadmap=grid_trm"});
  if (valid.code != 0)
    GTEST_SKIP() << "the grid-world topple config does not validate: " << valid.out;
  TempDir t;
  const auto r = run_skillab({"sweep", cfg.string(), "--out", (t.path / "out").string(), "--name",
                              "grid", "simulator=grid", "renderer=sketch", "roadmap=grid_trm",
                              "seed=range(0,2)", "-j", "2", "--no-plots"});
  ASSERT_EQ(r.code, 0) << r.out;
  const auto rows = csv(t.path / "out" / "grid" / "results.csv");
  ASSERT_EQ(rows.size(), 3u);
  const auto& h = rows[0];
  const std::size_t samples = col(h, "totals.samples"), status = col(h, "status");
  ASSERT_NE(samples, std::string::npos) << "summary.json has no totals.samples";
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][status], "ok");
    EXPECT_GT(std::stod(rows[i][samples]), 0.0);
  }
  EXPECT_TRUE(fs::is_regular_file(t.path / "out" / "grid" / "0001" / "summary.json"));
  EXPECT_TRUE(fs::is_regular_file(t.path / "out" / "grid" / "0001" / "config.yaml"));
}

// A job directory holding a file that neither a run nor the sweep writes is left as it was (the
// rule of `run --overwrite`): that job is not started, with a message naming the file; the others
// run.
TEST(SweepLocal, ForeignFilesInAJobDirectoryAreKept) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const fs::path root = t.path / "out" / "n";
  sweeptest::write(root / "0000" / "config.yaml", "seed: 0\n");
  sweeptest::write(root / "0000" / "summary.json", "{\"score\": 7}\n");
  sweeptest::write(root / "0000" / "notes.txt", "x\n");
  const auto r = run_skillab(plus(base_args(cfg, t.path / "out", "n"), {"fake.a=1,2,3"}));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("job 0000 not started: " + (root / "0000").string() +
                       " holds files that neither a run nor the sweep writes (notes.txt); nothing "
                       "was removed"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(sweeptest::read_text(root / "0000" / "notes.txt"), "x\n");
  EXPECT_EQ(sweeptest::read_text(root / "0000" / "summary.json"), "{\"score\": 7}\n");
  EXPECT_EQ(status_of(root / "0001"), "ok");
  EXPECT_EQ(status_of(root / "0002"), "ok");
}

// A job killed by a signal records the signal as its error, not the last line it printed.
TEST(SweepLocal, AKilledJobsErrorIsTheSignal) {
  TempDir t;
  const auto cfg = sweeptest::fake_config(t.path);
  const fs::path root = t.path / "out" / "k";
  const auto r =
      run_skillab(plus(base_args(cfg, t.path / "out", "k"), {"++fake.crash=true,false"}));
  EXPECT_EQ(r.code, 1) << r.out;
  const auto s0 = skillab::load_json(root / "0000" / "status.json");
  EXPECT_EQ(skillab::number_or(s0, "signal", 0), SIGABRT);
  EXPECT_EQ(skillab::string_or(s0, "error").rfind("killed by SIGABRT (signal 6)", 0), 0u)
      << s0.dump();
  EXPECT_EQ(status_of(root / "0001"), "ok");
}
