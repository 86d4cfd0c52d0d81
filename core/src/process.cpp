// Starting other programs (see process.hpp).
#include "skillab/process.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <set>
#include <stdexcept>

// SKILLAB_SOURCE_CONFIG_DIR and SKILLAB_INSTALL_CONFIG_DIR come from core/CMakeLists.txt.
namespace fs = std::filesystem;

namespace skillab {

CArgv::CArgv(std::vector<std::string> a) : store(std::move(a)) {
  for (auto& s : store) ptrs.push_back(s.data());
  ptrs.push_back(nullptr);
}

[[noreturn]] void exec_child(const CArgv& argv, int out_fd, const sigset_t& mask, pid_t parent) {
  ::setpgid(0, 0);
  if (parent > 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(128 + SIGTERM);
  }
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  for (int s : {SIGCHLD, SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGQUIT}) ::sigaction(s, &dfl, nullptr);
  ::sigprocmask(SIG_SETMASK, &mask, nullptr);
  const int in = ::open("/dev/null", O_RDONLY);
  if (in >= 0) ::dup2(in, 0);
  ::dup2(out_fd, 1);
  ::dup2(out_fd, 2);
  ::execvp(argv.ptrs[0], argv.ptrs.data());
  const char* msg = "skillab: cannot execute ";
  [[maybe_unused]] ssize_t w = ::write(2, msg, std::strlen(msg));
  w = ::write(2, argv.ptrs[0], std::strlen(argv.ptrs[0]));
  w = ::write(2, ": ", 2);
  const char* e = std::strerror(errno);
  w = ::write(2, e, std::strlen(e));
  w = ::write(2, "\n", 1);
  ::_exit(127);
}

pid_t spawn(const CArgv& argv, int out_fd, const sigset_t* mask, pid_t parent) {
  sigset_t empty;
  sigemptyset(&empty);
  const int null_fd = out_fd < 0 ? ::open("/dev/null", O_WRONLY | O_CLOEXEC) : -1;
  const pid_t pid = ::fork();
  if (pid == 0) exec_child(argv, out_fd < 0 ? null_fd : out_fd, mask ? *mask : empty, parent);
  if (null_fd >= 0) ::close(null_fd);
  return pid;
}

namespace {

// The process groups of the programs run_capture() is waiting for (each child leads its own).
std::mutex g_children_mutex;
std::set<pid_t> g_children;

struct ChildEntry {
  pid_t pid;
  explicit ChildEntry(pid_t p) : pid(p) {
    const std::lock_guard<std::mutex> l(g_children_mutex);
    g_children.insert(pid);
  }
  ~ChildEntry() {
    const std::lock_guard<std::mutex> l(g_children_mutex);
    g_children.erase(pid);
  }
  ChildEntry(const ChildEntry&) = delete;
  ChildEntry& operator=(const ChildEntry&) = delete;
};

}  // namespace

void terminate_children(int sig) {
  const std::lock_guard<std::mutex> l(g_children_mutex);
  for (const pid_t pid : g_children) ::kill(-pid, sig);
}

int run_capture(const std::vector<std::string>& argv, std::string* output) {
  int pipefd[2];
  if (::pipe2(pipefd, O_CLOEXEC) != 0) return 127;
  // The child dies with this process (PR_SET_PDEATHSIG, also after a SIGKILL of it): a plotter
  // never outlives its run.
  const pid_t pid = spawn(CArgv(argv), pipefd[1], nullptr, ::getpid());
  if (pid < 0) {
    ::close(pipefd[0]);
    ::close(pipefd[1]);
    return 127;
  }
  // Its group, in case a signal arrives before the child has made it.
  ::setpgid(pid, pid);
  const ChildEntry entry(pid);
  ::close(pipefd[1]);
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(pipefd[0], buf, sizeof buf);
    if (n > 0) {
      if (output) output->append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(pipefd[0]);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return 1;
}

int available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

fs::path self_exe() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot resolve /proc/self/exe: " + ec.message());
  return p;
}

fs::path core_library_dir() {
  static const char marker = 0;  // an object of the library, whose file dladdr names
  Dl_info info{};
  if (::dladdr(&marker, &info) == 0 || !info.dli_fname) return {};
  std::error_code ec;
  const fs::path lib = fs::canonical(info.dli_fname, ec);
  return ec ? fs::path() : lib.parent_path();
}

fs::path find_script(const std::string& name) {
  std::vector<fs::path> dirs;
  if (const char* d = std::getenv("SKILLAB_SCRIPTS_DIR"); d && *d) dirs.emplace_back(d);
  if (*SKILLAB_SOURCE_CONFIG_DIR)
    dirs.push_back(fs::path(SKILLAB_SOURCE_CONFIG_DIR).parent_path() / "scripts");
  if (*SKILLAB_INSTALL_CONFIG_DIR)
    dirs.push_back(fs::path(SKILLAB_INSTALL_CONFIG_DIR).parent_path() / "scripts");
  try {
    dirs.push_back(self_exe().parent_path().parent_path() / "share" / "skillab" / "scripts");
  } catch (const std::exception&) {
  }
  if (const fs::path lib = core_library_dir(); !lib.empty())
    dirs.push_back(lib.parent_path() / "share" / "skillab" / "scripts");
  for (const auto& d : dirs) {
    std::error_code ec;
    if (fs::is_regular_file(d / name, ec)) return d / name;
  }
  return {};
}

}  // namespace skillab
