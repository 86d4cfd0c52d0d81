// Tests of the run directory's rules (skillab/run_dir.hpp): what a run may remove, and what it
// refuses, spelled for the caller.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "skillab/config.hpp"
#include "skillab/run_dir.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using skillab::test::TempDir;

namespace {

std::string message_of(const fs::path& out, bool overwrite, const skillab::RunDirNames& names) {
  try {
    skillab::prepare_run_dir(out, overwrite, names);
  } catch (const skillab::RunDirError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A run's own files (and *.partial) are run outputs; anything else is not.
TEST(RunDir, WhatARunWrites) {
  for (const char* n :
       {"config.yaml", "summary.json", "figures", "skills", "INCOMPLETE", "metrics.csv.partial"})
    EXPECT_TRUE(skillab::is_run_output(n)) << n;
  for (const char* n : {"notes.txt", "data", "summary.json.bak"})
    EXPECT_FALSE(skillab::is_run_output(n)) << n;
}

// A new directory is made; a previous run is refused without overwrite (named in the caller's
// spelling), refused with it while other files are there (and nothing is removed), and removed
// with it once only a run's files are left.
TEST(RunDir, RefusesThenOverwritesOnlyARun) {
  TempDir t;
  const fs::path out = t.path / "run";
  const skillab::RunDirNames py{"out", "overwrite=True"};
  EXPECT_EQ(message_of(out, false, py), "");
  EXPECT_TRUE(fs::is_directory(out));
  t.write("run/summary.json", "{}");
  t.write("run/figures/a.png", "x");
  t.write("run/notes.txt", "mine");
  const std::string refused = message_of(out, false, py);
  EXPECT_NE(refused.find("already holds a run (figures/, summary.json)"), std::string::npos)
      << refused;
  EXPECT_NE(refused.find("pass overwrite=True"), std::string::npos) << refused;
  const std::string other = message_of(out, true, py);
  EXPECT_NE(other.find("notes.txt"), std::string::npos) << other;
  EXPECT_NE(other.find("nothing was removed"), std::string::npos) << other;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  fs::remove(out / "notes.txt");
  EXPECT_EQ(message_of(out, true, {}), "");
  EXPECT_TRUE(fs::is_directory(out));
  EXPECT_TRUE(fs::is_empty(out));
  t.write("file", "x");
  EXPECT_NE(message_of(t.path / "file", false, {}).find("--out"), std::string::npos);
}

// Overwriting a run whose abstractions the new run loads (abstractions.load inside --out) is
// refused before anything is removed.
TEST(RunDir, OverwriteRefusesToDeleteWhatTheRunLoads) {
  TempDir t;
  const fs::path out = t.path / "self";
  t.write("self/config.yaml", "seed: 0\n");
  t.write("self/abstractions/abstraction_1/abstraction.json", "{}");
  for (const fs::path& load : {out, out / "abstractions", out / "abstractions/abstraction_1",
                               t.path / "self/../self/abstractions"}) {
    std::string e;
    try {
      skillab::prepare_run_dir(out, true, {}, {{load, "override `abstractions.load=x`"}});
    } catch (const skillab::RunDirError& err) {
      e = err.what();
    }
    EXPECT_NE(e.find("would delete what the run is about to load; nothing was removed"),
              std::string::npos)
        << load << ": " << e;
    EXPECT_NE(e.find("override `abstractions.load=x`"), std::string::npos) << e;
    EXPECT_TRUE(fs::exists(out / "abstractions/abstraction_1/abstraction.json"));
    EXPECT_TRUE(fs::exists(out / "config.yaml"));
  }
  // A path beside the output directory (a common prefix of the name is not inside) is fine.
  t.write("selfish/abstractions/abstraction_1/abstraction.json", "{}");
  EXPECT_NO_THROW(skillab::prepare_run_dir(out, true, {}, {{t.path / "selfish", "F:1:1"}}));
  EXPECT_FALSE(fs::exists(out / "config.yaml"));
}

// abstractions.load is read from the config tree as a path or a list of paths, with its location.
TEST(RunDir, RunInputsAreTheLoadedPaths) {
  const auto one =
      skillab::run_inputs(skillab::ConfigNode::parse("abstractions: {load: runs/a}\n", "F"));
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].path, fs::path("runs/a"));
  EXPECT_EQ(one[0].where, "F:1:22");
  const auto two =
      skillab::run_inputs(skillab::ConfigNode::parse("abstractions: {load: [a, b]}\n", "F"));
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1].path, fs::path("b"));
  EXPECT_TRUE(skillab::run_inputs(skillab::ConfigNode::parse("seed: 1\n", "F")).empty());
}

// A run directory with a directory this process may not change is refused by --overwrite before
// anything is removed (as an unprivileged user: root may remove anything).
TEST(RunDir, OverwriteChecksEverythingIsRemovableFirst) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(77);
    char tmpl[] = "/tmp/skillab-rundir-XXXXXX";
    if (!::mkdtemp(tmpl)) ::_exit(78);
    const fs::path root = tmpl, out = root / "run";
    auto write = [](const fs::path& p) {
      fs::create_directories(p.parent_path());
      std::ofstream(p) << "x";
    };
    write(out / "config.yaml");
    write(out / "abstractions/abstraction_1/abstraction.json");
    write(out / "skills/skill_1/skill.json");
    fs::permissions(out / "skills/skill_1", fs::perms::owner_read | fs::perms::owner_exec);
    int code = 0;
    try {
      skillab::prepare_run_dir(out, true);
      code = 1;  // no error
    } catch (const skillab::RunDirError& e) {
      const std::string m = e.what();
      if (m.find("cannot remove") == std::string::npos || m.find("skill_1") == std::string::npos ||
          m.find("nothing was removed") == std::string::npos)
        code = 2;
    } catch (...) {
      code = 3;  // the old behaviour: a std::runtime_error after removing
    }
    if (!fs::exists(out / "config.yaml") || !fs::exists(out / "abstractions")) code = 4;
    fs::permissions(out / "skills/skill_1", fs::perms::owner_all);
    std::error_code ec;
    fs::remove_all(root, ec);
    ::_exit(code);
  }
  int st = 0;
  ASSERT_EQ(::waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(WIFEXITED(st));
  if (WEXITSTATUS(st) == 77) GTEST_SKIP() << "cannot drop root privileges";
  EXPECT_EQ(WEXITSTATUS(st), 0) << "1: no error, 2: a wrong message, 3: another error, 4: files "
                                   "were removed";
}

// A directory left by a killed run (INCOMPLETE there, its lock free) is refused with a message
// saying that the run did not complete, with the hint to pass --overwrite.
TEST(RunDir, AnInterruptedRunIsNamedSo) {
  TempDir t;
  t.write("run/config.yaml", "seed: 0\n");
  t.write("run/INCOMPLETE", "This run has not completed: `skillab run` started it (process 1)\n");
  const std::string e = message_of(t.path / "run", false, {});
  EXPECT_NE(e.find("it did not complete"), std::string::npos) << e;
  EXPECT_NE(e.find("interrupted"), std::string::npos) << e;
  EXPECT_NE(e.find("pass --overwrite to run it again"), std::string::npos) << e;
}
