// Tests of the run directory's rules (skillab/run_dir.hpp): what a run may remove, and what it
// refuses, spelled for the caller.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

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
