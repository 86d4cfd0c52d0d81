// Starting other programs: the one fork-and-exec of skillab (sweep jobs, plot scripts, sbatch),
// the running program's path, and where the Python scripts are.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>
#include "skillab/export.hpp"

namespace skillab {

/// An argument vector and the null-terminated char* array execvp() wants.
struct SKILLAB_EXPORT CArgv {
  std::vector<std::string> store;
  std::vector<char*> ptrs;
  explicit CArgv(std::vector<std::string> a);
};

/// In the child after fork(), with only async-signal-safe calls: a process group of its own,
/// default signal handlers, signal mask `mask`, stdin from /dev/null, stdout and stderr to
/// `out_fd`, then execvp(argv). With `parent` > 0 the child gets SIGTERM when the parent dies
/// (PR_SET_PDEATHSIG), and exits at once if the parent is already gone. If the program cannot be
/// started it writes why to `out_fd` and exits 127.
[[noreturn]] void exec_child(const CArgv& argv, int out_fd, const sigset_t& mask, pid_t parent = 0);

/// Starts `argv` in the background: fork(), then exec_child() with `mask` (empty when null) and
/// `parent`, stdout and stderr to `out_fd` (/dev/null when < 0). Returns the child's pid, or -1
/// when fork() failed.
SKILLAB_EXPORT pid_t spawn(const CArgv& argv, int out_fd = -1, const sigset_t* mask = nullptr,
                           pid_t parent = 0);

/// Runs a program to completion with stdout and stderr captured into `output` (may be null;
/// stdin from /dev/null). Returns its exit code, 128 + signal if it was killed, or 127 if it
/// could not be started. The program runs in a process group of its own and gets SIGTERM when
/// this process dies (PR_SET_PDEATHSIG: also after a SIGKILL), so it never outlives its caller.
SKILLAB_EXPORT int run_capture(const std::vector<std::string>& argv, std::string* output);

/// Sends `sig` to the process group of every program run_capture() is running now (a run stopped
/// by SIGINT or SIGTERM ends its plotter with it). Not async-signal-safe: call it from a thread.
SKILLAB_EXPORT void terminate_children(int sig);

/// Number of CPUs this process may run on (its affinity mask: a Slurm task's or taskset's share,
/// not the whole machine's); at least 1.
SKILLAB_EXPORT int available_cpus();

/// Absolute path of the running program (/proc/self/exe). Throws std::runtime_error.
SKILLAB_EXPORT std::filesystem::path self_exe();

/// The directory of the core library this code runs from (libskillab.so: build/lib in the build
/// tree, <prefix>/lib after an install, wherever the program or the Python module loading it is);
/// empty if it cannot be found. What is installed beside it is found from here whatever prefix it
/// was installed into.
std::filesystem::path core_library_dir();

/// scripts/<name>, looked for in $SKILLAB_SCRIPTS_DIR, the source tree, the install prefix,
/// share/skillab/scripts beside the running program and beside the core library; empty if
/// absent.
SKILLAB_EXPORT std::filesystem::path find_script(const std::string& name);

}  // namespace skillab
