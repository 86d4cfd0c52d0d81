// Running sweep jobs as child processes (see execute.hpp).
#include "skillab/sweep/execute.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>

#include <spdlog/spdlog.h>

#include "skillab/io.hpp"
#include "skillab/process.hpp"
#include "skillab/run_dir_lock.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace skillab::sweep {

namespace {

std::string hostname() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

// Last non-empty line of a file (ANSI colour codes removed), at most 300
// characters.
std::string last_line(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = size > 8192 ? size - 8192 : 0;
  in.seekg(from);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string line;
  std::istringstream ss(text);
  for (std::string l; std::getline(ss, l);) {
    std::string clean;
    for (std::size_t i = 0; i < l.size(); ++i) {
      if (l[i] == '\033') {
        while (i < l.size() && !std::isalpha(static_cast<unsigned char>(l[i]))) ++i;
        continue;
      }
      if (l[i] != '\r') clean += l[i];
    }
    if (clean.find_first_not_of(" \t") != std::string::npos) line = clean;
  }
  if (line.size() > 300) line = line.substr(0, 297) + "...";
  return line;
}

const char* signal_name(int sig) {
  const char* d = ::sigabbrev_np(sig);
  return d ? d : "?";
}

void noop_handler(int) {}

// A job's directory may be cleared for its run only when it holds nothing but what a run and the
// sweep write there (the rule of `skillab run --overwrite`); anything else stops the job with the
// directory as it was.
void check_job_dir(const fs::path& dir) {
  std::vector<fs::path> other, own;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const fs::path n = e.path().filename();
    if (n == kStatusFile || n == kConsoleFile || is_run_output(n))
      own.push_back(e.path());
    else
      other.push_back(e.path());
  }
  if (ec) throw std::runtime_error("cannot list " + dir.string() + ": " + ec.message());
  std::sort(other.begin(), other.end());
  if (!other.empty())
    throw RunDirError(dir.string() + " holds files that neither a run nor the sweep writes (" +
                      names_of(other) +
                      "); nothing was removed. Move them away, or choose another --out or --name");
  for (const auto& p : own)
    if (const std::string b = removal_blocker(p); !b.empty())
      throw RunDirError("cannot clear " + dir.string() + " for its run: cannot remove " +
                        p.string() + " (" + b + "); nothing was removed");
}

// Blocks the signals the loop waits for and restores everything on destruction.
class SignalScope {
 public:
  SignalScope() {
    sigemptyset(&set_);
    for (int s : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) sigaddset(&set_, s);
    ::sigprocmask(SIG_BLOCK, &set_, &old_mask_);
    struct sigaction sa {};
    sa.sa_handler = noop_handler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_NOCLDSTOP;
    ::sigaction(SIGCHLD, &sa, &old_chld_);
  }
  ~SignalScope() {
    ::sigaction(SIGCHLD, &old_chld_, nullptr);
    ::sigprocmask(SIG_SETMASK, &old_mask_, nullptr);
  }
  const sigset_t& set() const { return set_; }
  const sigset_t& old_mask() const { return old_mask_; }

 private:
  sigset_t set_{}, old_mask_{};
  struct sigaction old_chld_ {};
};

struct Running {
  std::size_t job;
  Clock::time_point start;
  RunStatus status;
  bool killed = false;
};

}  // namespace

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string format_duration(double s) {
  if (!(s >= 0)) return "?";
  const long long t = static_cast<long long>(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%llds", t);
  return buf;
}

json RunStatus::to_json() const {
  json j = json::object();
  j["status"] = status;
  j["exit_code"] = exit_code >= 0 ? json(exit_code) : json();
  j["signal"] = signal ? json(signal) : json();
  j["wall_seconds"] = wall_seconds;
  j["started"] = started;
  j["finished"] = finished;
  j["host"] = host;
  if (!slurm_job.empty()) j["slurm_job"] = slurm_job;
  if (pid > 0) j["pid"] = pid;
  if (!error.empty()) j["error"] = error;
  return j;
}

RunStatus RunStatus::from_json(const json& j) {
  RunStatus s;
  s.status = string_or(j, "status", "missing");
  s.exit_code = static_cast<int>(number_or(j, "exit_code", -1));
  s.signal = static_cast<int>(number_or(j, "signal", 0));
  s.wall_seconds = number_or(j, "wall_seconds", 0);
  s.started = string_or(j, "started");
  s.finished = string_or(j, "finished");
  s.host = string_or(j, "host");
  s.error = string_or(j, "error");
  s.slurm_job = string_or(j, "slurm_job");
  s.pid = static_cast<int>(number_or(j, "pid", 0));
  return s;
}

bool job_process_alive(const RunStatus& s, const fs::path& job_dir) {
  if (s.pid <= 0 || s.host != hostname()) return false;
  if (::kill(s.pid, 0) != 0 && errno == ESRCH) return false;
  // The number may belong to another process by now, or to a zombie: the job's own process has
  // its directory on its command line (`RUNNER run --out DIR ...`).
  std::ifstream in("/proc/" + std::to_string(s.pid) + "/cmdline", std::ios::binary);
  if (!in) return true;
  std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return cmdline.find(job_dir.string()) != std::string::npos;
}

RunStatus read_status(const Sweep& sweep, std::size_t i) {
  const fs::path dir = sweep.job_dir(i);
  const fs::path f = dir / kStatusFile;
  std::error_code ec;
  if (!fs::is_regular_file(f, ec)) return {};
  RunStatus s;
  try {
    s = RunStatus::from_json(load_json(f));
  } catch (const std::exception&) {
    return {};
  }
  // "running" written by a sweep that died: its process is gone, so the job is not finished.
  if (s.status == "running" && s.pid > 0 && s.host == hostname() && !job_process_alive(s, dir)) {
    s.status = "interrupted";
    s.error = "its process (" + std::to_string(s.pid) +
              ") is gone: the sweep that ran it was stopped or killed";
  }
  return s;
}

void write_status(const fs::path& job_dir, const RunStatus& status) {
  write_file_atomic(job_dir / kStatusFile, dump_json(status.to_json()));
}

std::vector<std::size_t> pending_jobs(const Sweep& sweep) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < sweep.jobs.size(); ++i)
    if (read_status(sweep, i).status != "ok") out.push_back(i);
  return out;
}

// The command line of job `i`. `threads` > 0 adds `threads=<threads>` before the job's own
// overrides (so a sweep that sets `threads` itself keeps its value).
static std::vector<std::string> job_argv(const Sweep& sweep, std::size_t i, int threads) {
  std::vector<std::string> a = {sweep.runner.string(),     "run",           "--out",
                                sweep.job_dir(i).string(), "--no-progress", sweep.base.string()};
  if (threads > 0) a.push_back("threads=" + std::to_string(threads));
  for (const auto& o : sweep.jobs.at(i).overrides) a.push_back(o);
  return a;
}

int threads_per_job(int workers) { return std::max(1, available_cpus() / std::max(1, workers)); }

RunReport run_jobs(const Sweep& sweep, const std::vector<std::size_t>& jobs,
                   const RunOptions& opt) {
  RunReport rep;
  const int workers = std::max(1, opt.workers);
  // Jobs that run side by side share the cores: each gets its share, so they do not fight over
  // them (a run's render thread helps only on a core of its own).
  const int job_threads = threads_per_job(std::min<int>(workers, static_cast<int>(jobs.size())));
  const SignalScope signals;
  const Clock::time_point t0 = Clock::now();
  std::map<pid_t, Running> running;
  std::size_t next = 0, finished = 0;
  bool stopping = false;
  Clock::time_point kill_deadline{};
  const std::string host = hostname();
  const pid_t self = ::getpid();
  std::string slurm_job;
  if (const char* a = std::getenv("SLURM_ARRAY_JOB_ID")) {
    slurm_job = a;
    if (const char* t = std::getenv("SLURM_ARRAY_TASK_ID")) slurm_job += std::string("_") + t;
  } else if (const char* j = std::getenv("SLURM_JOB_ID")) {
    slurm_job = j;
  }
  bool line_drawn = false;

  auto clear_line = [&] {
    if (line_drawn) std::fputs("\r\033[K", stderr);
    line_drawn = false;
  };
  auto draw = [&] {
    if (!opt.progress) return;
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::size_t waiting = jobs.size() - next;
    std::string eta = "?";
    if (finished > 0)
      eta = format_duration(el / static_cast<double>(finished) *
                            static_cast<double>(jobs.size() - finished));
    std::fprintf(stderr,
                 "\r\033[Ksweep %s: %zu/%zu done, %zu running, %zu failed, %zu waiting, "
                 "%s elapsed, ETA %s%s",
                 sweep.name.c_str(), finished, jobs.size(), running.size(),
                 rep.failed + rep.interrupted, waiting, format_duration(el).c_str(),
                 stopping ? "stopping" : eta.c_str(), stopping ? "" : "");
    std::fflush(stderr);
    line_drawn = true;
  };
  auto start_job = [&](std::size_t i) {
    const fs::path dir = sweep.job_dir(i);
    // The job's directory is cleared under its lock (skillab/run_dir_lock.hpp), so a run that
    // holds it (started by hand, or by another sweep on the same directory) loses nothing: the
    // job is not started. The lock is released before the job's `skillab run` takes it again.
    try {
      const RunDirLock lock(dir, "skillab sweep (clearing job " + sweep.jobs[i].dir + ")");
      check_job_dir(dir);
      clear_run_dir(dir);
    } catch (const RunDirError& e) {
      clear_line();
      spdlog::error("job {} not started: {}", sweep.jobs[i].dir, e.what());
      ++finished;
      ++rep.failed;
      rep.last_exit_code = 2;
      return;
    }
    RunStatus st;
    st.status = "running";
    st.started = utc_now();
    st.host = host;
    st.slurm_job = slurm_job;
    write_status(dir, st);
    // A share of 2 or more is left to the run's own `threads: auto`.
    const CArgv argv(job_argv(sweep, i, job_threads == 1 ? 1 : 0));
    const int fd =
        ::open((dir / kConsoleFile).c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error("cannot write " + (dir / kConsoleFile).string());
    const pid_t pid = spawn(argv, fd, &signals.old_mask(), self);
    if (pid < 0) {
      ::close(fd);
      throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
    }
    ::setpgid(pid, pid);
    ::close(fd);
    st.pid = static_cast<int>(pid);
    write_status(dir, st);
    running[pid] = Running{i, Clock::now(), st, false};
  };
  auto signal_all = [&](int sig) {
    for (auto& [pid, r] : running) {
      ::kill(-pid, sig);
      r.killed = true;
    }
  };
  auto reap = [&] {
    for (;;) {
      int st = 0;
      const pid_t pid = ::waitpid(-1, &st, WNOHANG);
      if (pid <= 0) break;
      auto it = running.find(pid);
      if (it == running.end()) continue;
      Running r = it->second;
      running.erase(it);
      // The run may have left processes in its group behind.
      ::kill(-pid, SIGKILL);
      RunStatus s = r.status;
      s.finished = utc_now();
      s.wall_seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
      if (WIFEXITED(st)) {
        s.exit_code = WEXITSTATUS(st);
        s.status = s.exit_code == 0 ? "ok" : "failed";
        rep.last_exit_code = s.exit_code;
      } else if (WIFSIGNALED(st)) {
        s.signal = WTERMSIG(st);
        s.status = "failed";
        rep.last_exit_code = 128 + s.signal;
      }
      if (s.status != "ok" && stopping && r.killed) s.status = "interrupted";
      const fs::path dir = sweep.job_dir(r.job);
      if (s.status != "ok") {
        s.error = last_line(dir / kConsoleFile);
        if (s.status == "interrupted" && s.error.empty()) s.error = "stopped by the sweep";
        // A job killed by a signal it did not handle: the reason first (its last line is what it
        // was doing, not why it ended).
        if (s.status == "failed" && s.signal)
          s.error = std::string("killed by SIG") + signal_name(s.signal) + " (signal " +
                    std::to_string(s.signal) + ")" +
                    (s.error.empty() ? "" : "; its last line: " + s.error);
      }
      write_status(dir, s);
      ++finished;
      if (s.status == "ok")
        ++rep.ok;
      else if (s.status == "interrupted")
        ++rep.interrupted;
      else
        ++rep.failed;
      std::string what = s.status;
      if (s.status == "failed")
        what += s.signal ? std::string(" (signal ") + signal_name(s.signal) + ")"
                         : " (exit " + std::to_string(s.exit_code) + ")";
      if (opt.progress) {
        if (s.status != "ok") {
          clear_line();
          std::fprintf(stderr, "job %s %s after %s: %s\n", sweep.jobs[r.job].dir.c_str(),
                       what.c_str(), format_duration(s.wall_seconds).c_str(), s.error.c_str());
        }
      } else if (opt.log_each) {
        const std::string msg = fmt::format("job {} {} in {:.1f} s [{}/{}]{}{}",
                                            sweep.jobs[r.job].dir, what, s.wall_seconds, finished,
                                            jobs.size(), s.error.empty() ? "" : ": ", s.error);
        if (s.status == "ok")
          spdlog::info("{}", msg);
        else
          spdlog::warn("{}", msg);
      }
    }
  };

  while ((!stopping && next < jobs.size()) || !running.empty()) {
    while (!stopping && next < jobs.size() && static_cast<int>(running.size()) < workers)
      start_job(jobs[next++]);
    draw();
    timespec ts{0, 500'000'000};
    if (!opt.progress && !stopping) ts = {5, 0};
    siginfo_t info{};
    const int sig = ::sigtimedwait(&signals.set(), &info, &ts);
    if (sig == SIGINT || sig == SIGTERM || sig == SIGHUP) {
      if (!stopping) {
        stopping = true;
        rep.stopped = true;
        rep.stop_signal = sig;
        kill_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(opt.kill_grace_seconds));
        clear_line();
        spdlog::warn("{} received: stopping {} running job(s); {} not started", signal_name(sig),
                     running.size(), jobs.size() - next);
        signal_all(SIGTERM);
      } else {
        signal_all(SIGKILL);
      }
    }
    reap();
    if (stopping && Clock::now() > kill_deadline) signal_all(SIGKILL);
  }
  clear_line();
  rep.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return rep;
}

}  // namespace skillab::sweep
