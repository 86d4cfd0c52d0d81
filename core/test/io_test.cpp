// Tests of the file helpers: whole-file writes and the binary state encoding.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "skillab/io.hpp"
#include "skillab/process.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

// An atomic write creates parent directories, replaces the old content, and leaves no temporary
// file.
TEST(Io, AtomicWriteReplacesWhole) {
  skillab::test::TempDir dir;
  const auto p = dir.path / "a" / "b.txt";
  skillab::write_file_atomic(p, "first");
  skillab::write_file_atomic(p, "second");
  EXPECT_EQ(skillab::read_file(p), "second");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(p.parent_path())) files += (void(e), 1);
  EXPECT_EQ(files, 1);
}

// Values written by the state helpers read back exactly, and a wrong tag or truncation is an error.
TEST(Io, StateRoundTripAndErrors) {
  std::stringstream s;
  skillab::write_header(s, "incsfa", 2);
  skillab::write_f64(s, -0.1);
  const double v[3] = {1.0, 2.5, -3.0};
  skillab::write_doubles(s, v, 3);
  skillab::read_header(s, "incsfa", 2);
  EXPECT_EQ(skillab::read_f64(s), -0.1);
  double w[3];
  skillab::read_doubles(s, w, 3);
  EXPECT_EQ(w[1], 2.5);

  std::stringstream wrong;
  skillab::write_header(wrong, "roc", 1);
  EXPECT_THROW(skillab::read_header(wrong, "incsfa", 2), std::runtime_error);
  std::stringstream truncated(std::string("\x03\x00", 2));
  EXPECT_THROW(skillab::read_u64(truncated), std::runtime_error);
}

// CSV fields are quoted only when they must be, with inner quotes doubled (RFC 4180): an option
// name with a comma, a quote or a newline stays one field.
TEST(Io, CsvFieldQuotesWhatWouldSplitARow) {
  EXPECT_EQ(skillab::csv_field("random_walk"), "random_walk");
  EXPECT_EQ(skillab::csv_field("a,b\"c"), "\"a,b\"\"c\"");
  EXPECT_EQ(skillab::csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(skillab::csv_field(""), "");
}

namespace {
// Whether process `pid` has ended (gone, or a zombie nobody has reaped yet).
bool process_ended(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  if (!in) return true;
  std::string line;
  std::getline(in, line);
  const std::size_t paren = line.rfind(')');
  return paren == std::string::npos || paren + 2 >= line.size() || line[paren + 2] == 'Z' ||
         line[paren + 2] == 'X';
}
}  // namespace

// A program started by run_capture (the figures' plotter) dies with its caller, also when the
// caller is killed with SIGKILL and cannot clean up.
TEST(Process, ACapturedProgramDiesWithAKilledCaller) {
  skillab::test::TempDir t;
  const fs::path pid_file = t.path / "pid";
  const pid_t caller = ::fork();
  ASSERT_GE(caller, 0);
  if (caller == 0) {
    skillab::run_capture({"/bin/sh", "-c",
                          "echo $$ > " + pid_file.string() + ".tmp && mv " + pid_file.string() +
                              ".tmp " + pid_file.string() + " && exec sleep 60"},
                         nullptr);
    ::_exit(0);
  }
  pid_t child = 0;
  for (int i = 0; i < 1000 && child == 0; ++i) {
    std::ifstream in(pid_file);
    if (!(in >> child)) child = 0;
    if (child == 0) ::usleep(10'000);
  }
  ::kill(caller, SIGKILL);
  int st = 0;
  ::waitpid(caller, &st, 0);
  ASSERT_GT(child, 0) << "the program did not start";
  bool ended = false;
  for (int i = 0; i < 500 && !ended; ++i) {
    ended = process_ended(child);
    if (!ended) ::usleep(10'000);
  }
  EXPECT_TRUE(ended) << "process " << child << " outlived its caller";
  if (!ended) ::kill(child, SIGKILL);
}

// terminate_children() ends the process group of every program run_capture is waiting for (a
// run stopped by SIGTERM stops its plotter), and run_capture returns 128 + the signal.
TEST(Process, TerminateChildrenEndsTheRunningPrograms) {
  int code = -1;
  const auto t0 = std::chrono::steady_clock::now();
  std::thread th([&] { code = skillab::run_capture({"/bin/sh", "-c", "sleep 60"}, nullptr); });
  ::usleep(200'000);
  skillab::terminate_children(SIGTERM);
  th.join();
  EXPECT_EQ(code, 128 + SIGTERM);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));
}

// A write that fails (here a file size limit, with SIGXFSZ ignored as skillab does) is an error
// naming the file, and the file's previous content stays as it was.
TEST(Io, AtomicWriteErrorNamesTheFileAndKeepsTheOld) {
  skillab::test::TempDir dir;
  const fs::path p = dir.path / "summary.json";
  skillab::write_file_atomic(p, "old");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) ::_exit(3);
    try {
      skillab::write_file_atomic(p, std::string(100000, 'x'));
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      ::_exit(m.rfind("cannot write " + p.string() + " (writing summary.json.tmp.", 0) == 0 &&
                      m.find("File too large") != std::string::npos
                  ? 0
                  : 2);
    }
    ::_exit(1);
  }
  int st = 0;
  ASSERT_EQ(::waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(WIFEXITED(st)) << "killed by signal " << WTERMSIG(st);
  EXPECT_EQ(WEXITSTATUS(st), 0) << "1: no error, 2: a message without the file or the reason";
  EXPECT_EQ(skillab::read_file(p), "old");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path)) files += (void(e), 1);
  EXPECT_EQ(files, 1);
}
