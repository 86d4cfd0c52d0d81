// Helpers shared by the sweep tests: scratch directories, files, and running
// the real skillab program.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "skillab/json.hpp"
#include "skillab/sweep/execute.hpp"
#include "support.hpp"

namespace fs = std::filesystem;

namespace sweeptest {

using skillab::test::TempDir;

inline void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

using skillab::test::read_text;

/// A minimal experiment config the fake runner understands.
inline fs::path fake_config(const fs::path& dir) {
  const fs::path f = dir / "fake.yaml";
  write(f,
        "seed: 0\nfake:\n  a: 1\n  b: 0.5\n  fail: false\n  crash: false\n  "
        "sleep: 0\n");
  return f;
}

struct Result {
  int code;
  std::string out;
};

/// Runs the skillab program (built beside the tests) with `args`.
inline Result run_skillab(std::vector<std::string> args) {
  args.insert(args.begin(), SKILLAB_BIN);
  Result r;
  r.code = skillab::run_capture(args, &r.out);
  return r;
}

/// Lines of a CSV file split into cells (no quoted commas in the cells this is
/// used on).
inline std::vector<std::vector<std::string>> csv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::string cell;
    bool q = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (q) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
          cell += '"';
          ++i;
        } else if (c == '"') {
          q = false;
        } else {
          cell += c;
        }
      } else if (c == '"') {
        q = true;
      } else if (c == ',') {
        cells.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

inline std::size_t col(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  return std::string::npos;
}

inline std::string status_of(const fs::path& job_dir) {
  const fs::path f = job_dir / "status.json";
  if (!fs::exists(f)) return "missing";
  return skillab::string_or(skillab::load_json(f), "status");
}

}  // namespace sweeptest
