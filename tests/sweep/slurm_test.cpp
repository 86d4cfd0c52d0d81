// The Slurm backend end to end: the test starts a private single-node Slurm cluster (its own
// munged, slurmctld and slurmd on free ports, state in a scratch directory), submits a sweep as a
// job array, waits for it, collects the results and checks they are the same table the local
// backend gives for the same sweep. Skipped, with the reason, when Slurm or munge is not installed
// or not running as root.
#include <grp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <thread>

#include "test_util.hpp"

namespace sw = skillab::sweep;
using sweeptest::csv;
using sweeptest::run_skillab;
using sweeptest::status_of;
using sweeptest::TempDir;

namespace {

std::string which(const std::string& name) {
  std::vector<std::string> dirs = {"/usr/sbin", "/usr/bin", "/sbin", "/usr/local/sbin",
                                   "/usr/local/bin"};
  if (const char* p = std::getenv("PATH")) {
    std::string s = p;
    for (std::size_t a = 0, b; a <= s.size(); a = b + 1) {
      b = s.find(':', a);
      if (b == std::string::npos) b = s.size();
      dirs.insert(dirs.begin(), s.substr(a, b - a));
    }
  }
  for (const auto& d : dirs)
    if (!d.empty() && ::access((d + "/" + name).c_str(), X_OK) == 0) return d + "/" + name;
  return "";
}

int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  int port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

pid_t read_pid(const fs::path& f) {
  std::ifstream in(f);
  long p = 0;
  in >> p;
  return static_cast<pid_t>(p);
}

// A private cluster: munged, slurmctld and slurmd, stopped (by their pid files) on destruction.
class Cluster {
 public:
  std::string conf;
  std::string error;  ///< why start() failed

  bool start(const fs::path& dir) {
    dir_ = dir;
    const std::string munged = which("munged"), ctld = which("slurmctld"), slurmd = which("slurmd");
    const passwd* mu = ::getpwnam("munge");
    if (!mu) return fail("no 'munge' user");
    // munged insists on its own key and directories (not writable by others).
    const fs::path m = dir / "munge";
    fs::create_directories(m);
    // The munge user must reach the socket: the scratch directories are made world-traversable.
    for (const fs::path& d : {dir.parent_path(), dir})
      fs::permissions(d, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                             fs::perms::others_read | fs::perms::others_exec);
    fs::permissions(dir, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                             fs::perms::others_read | fs::perms::others_exec);
    fs::permissions(m, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                           fs::perms::others_read | fs::perms::others_exec);
    {
      std::random_device rd;
      std::ofstream key(m / "key", std::ios::binary);
      for (int i = 0; i < 1024; ++i) key.put(static_cast<char>(rd() & 0xFF));
    }
    fs::permissions(m / "key", fs::perms::owner_read | fs::perms::owner_write);
    if (::chown(m.c_str(), mu->pw_uid, mu->pw_gid) != 0 ||
        ::chown((m / "key").c_str(), mu->pw_uid, mu->pw_gid) != 0)
      return fail("cannot chown the munge directory");
    socket_ = (m / "socket").string();
    std::string out;
    if (skillab::run_capture(
            {which("runuser"), "-u", "munge", "--", munged, "--socket=" + socket_,
             "--key-file=" + (m / "key").string(), "--pid-file=" + (m / "pid").string(),
             "--log-file=" + (m / "log").string(), "--seed-file=" + (m / "seed").string()},
            &out) != 0)
      return fail("munged did not start: " + out);
    munged_started_ = true;

    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    std::string h = host;
    h = h.substr(0, h.find('.'));
    for (const char* d : {"state", "spool", "log"}) fs::create_directories(dir / d);
    conf = (dir / "slurm.conf").string();
    std::ofstream c(conf);
    c << "ClusterName=skillabtest\nSlurmctldHost=" << h << "(127.0.0.1)\n"
      << "SlurmctldPort=" << free_port() << "\nSlurmdPort=" << free_port() << "\n"
      << "SlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\nCredType=cred/munge\n"
      << "AuthInfo=socket=" << socket_ << "\n"
      << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nMpiDefault=none\n"
      << "ReturnToService=2\nSchedulerType=sched/builtin\nSelectType=select/cons_tres\n"
      << "SelectTypeParameters=CR_Core\nJobCompType=jobcomp/none\n"
      << "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
      << "StateSaveLocation=" << (dir / "state").string() << "\n"
      << "SlurmdSpoolDir=" << (dir / "spool").string() << "\n"
      << "SlurmctldPidFile=" << (dir / "slurmctld.pid").string() << "\n"
      << "SlurmdPidFile=" << (dir / "slurmd.pid").string() << "\n"
      << "SlurmctldLogFile=" << (dir / "log" / "slurmctld.log").string() << "\n"
      << "SlurmdLogFile=" << (dir / "log" / "slurmd.log").string() << "\n"
      << "NodeName=" << h << " NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN\n"
      << "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n";
    c.close();
    ::setenv("SLURM_CONF", conf.c_str(), 1);
    if (skillab::run_capture({ctld, "-f", conf}, &out) != 0)
      return fail("slurmctld did not start: " + out);
    if (skillab::run_capture({slurmd, "-f", conf}, &out) != 0)
      return fail("slurmd did not start: " + out);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      std::string state;
      skillab::run_capture({which("sinfo"), "-h", "-o", "%T"}, &state);
      if (state.rfind("idle", 0) == 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return fail("the node did not become idle; see " + (dir / "log").string());
  }

  ~Cluster() {
    std::vector<pid_t> pids;
    for (const char* f : {"slurmd.pid", "slurmctld.pid"})
      if (const pid_t p = read_pid(dir_ / f); p > 1) pids.push_back(p);
    if (munged_started_)
      if (const pid_t p = read_pid(dir_ / "munge" / "pid"); p > 1) pids.push_back(p);
    for (const pid_t p : pids) ::kill(p, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    for (const pid_t p : pids)
      while (::kill(p, 0) == 0 && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ::unsetenv("SLURM_CONF");
  }

 private:
  bool fail(const std::string& why) {
    error = why;
    return false;
  }
  fs::path dir_;
  std::string socket_;
  bool munged_started_ = false;
};

// results.csv without the columns that differ between any two executions (wall time).
std::vector<std::vector<std::string>> comparable(const fs::path& results) {
  auto rows = csv(results);
  const std::size_t w = sweeptest::col(rows.at(0), "wall_seconds");
  for (auto& r : rows) r.erase(r.begin() + static_cast<std::ptrdiff_t>(w));
  return rows;
}

}  // namespace

// A sweep submitted as a job array runs every job as its own array task; collecting it gives the
// table the local backend gives for the same spec, failed runs included.
TEST(SweepSlurm, JobArrayMatchesLocalBackend) {
  for (const char* p : {"slurmctld", "slurmd", "sbatch", "sinfo", "munged", "runuser"})
    if (which(p).empty())
      GTEST_SKIP() << "Slurm backend test skipped: '" << p
                   << "' is not installed (apt-get install slurm-wlm munge)";
  if (::geteuid() != 0)
    GTEST_SKIP() << "Slurm backend test skipped: starting a private cluster needs root";
  TempDir t;
  sweeptest::fake_config(t.path);
  sweeptest::write(t.path / "spec.yaml",
                   "base: fake.yaml\n"
                   "zip: {fake.a: [1, 2, 3], fake.fail: [false, false, true]}\n"
                   "seeds: 2\n"
                   "resources: {cpus_per_task: 1, time: '00:05:00'}\n");
  Cluster cluster;
  ASSERT_TRUE(cluster.start(t.path / "cluster")) << cluster.error;

  const auto local = run_skillab({"sweep", (t.path / "spec.yaml").string(), "--out",
                                  (t.path / "local").string(), "--runner", FAKE_RUN, "--no-plots"});
  EXPECT_EQ(local.code, 1) << local.out;  // two runs fail on purpose

  const auto sub =
      run_skillab({"sweep", (t.path / "spec.yaml").string(), "--out", (t.path / "slurm").string(),
                   "--runner", FAKE_RUN, "--backend", "slurm"});
  ASSERT_EQ(sub.code, 0) << sub.out;
  EXPECT_NE(sub.out.find("submitted Slurm job array"), std::string::npos) << sub.out;
  const fs::path root = t.path / "slurm" / "spec";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  auto all_done = [&] {
    for (int i = 0; i < 6; ++i) {
      const std::string s = status_of(root / ("000" + std::to_string(i)));
      if (s == "missing" || s == "running") return false;
    }
    return true;
  };
  while (!all_done() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(all_done()) << "the array tasks did not finish in 90 s";
  // Let Slurm finish its bookkeeping before the cluster stops.
  while (std::chrono::steady_clock::now() < deadline) {
    std::string q;
    skillab::run_capture({which("squeue"), "-h"}, &q);
    if (q.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }

  const auto col = run_skillab({"sweep", "--collect", root.string(), "--no-plots"});
  ASSERT_EQ(col.code, 0) << col.out;
  EXPECT_NE(col.out.find("6 runs, 4 ok, 2 failed"), std::string::npos) << col.out;
  EXPECT_EQ(comparable(root / "results.csv"),
            comparable(t.path / "local" / "spec" / "results.csv"));
  EXPECT_EQ(sweeptest::read_text(root / "summary.csv").size() > 0, true);
  const auto st = skillab::load_json(root / "0001" / "status.json");
  EXPECT_NE(skillab::string_or(st, "slurm_job"), "") << "the run was not an array task";
  std::size_t logs = 0;
  for (const auto& e : fs::directory_iterator(root / "slurm"))
    logs += e.path().extension() == ".out";
  EXPECT_EQ(logs, 6u);
}
