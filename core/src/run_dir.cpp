// A run's output directory (see run_dir.hpp).
#include "skillab/run_dir.hpp"

#include <algorithm>
#include <ctime>

#include "skillab/config.hpp"
#include "skillab/run_dir_lock.hpp"

namespace fs = std::filesystem;

namespace skillab {

std::string local_time_text(const char* format) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

fs::path default_run_dir(const fs::path& config) {
  return fs::path("runs") / (config.stem().string() + "-" + local_time_text("%Y%m%d-%H%M%S"));
}

std::string overrides_yaml(const std::vector<std::string>& overrides) {
  ConfigNode list = ConfigNode::sequence();
  for (const auto& o : overrides) list.push_back(ConfigNode::scalar(o, {}, true));
  return overrides.empty() ? "[]\n" : list.to_yaml();
}

bool is_run_output(const fs::path& name) {
  static const std::vector<std::string> names = {"config.yaml", "overrides.yaml",  "run.log",
                                                 "metrics.csv", "samples.csv",     "summary.json",
                                                 "report.html", "figures",         "abstractions",
                                                 "skills",      kIncompleteMarker, kRunLockFile};
  const std::string n = name.string();
  if (std::find(names.begin(), names.end(), n) != names.end()) return true;
  return name.extension() == ".partial";
}

// "a, b/, c" (directories with a slash), at most `most` names, then "... (N in all)".
static std::string names_of(const std::vector<fs::path>& paths, std::size_t most = 5) {
  std::string s;
  for (std::size_t i = 0; i < paths.size() && i < most; ++i) {
    std::error_code ec;
    s += (i ? ", " : "") + paths[i].filename().string() +
         (fs::is_directory(paths[i], ec) ? "/" : "");
  }
  if (paths.size() > most) s += ", ... (" + std::to_string(paths.size()) + " in all)";
  return s;
}

void prepare_run_dir(const fs::path& out, bool overwrite, const RunDirNames& names) {
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw RunDirError(names.out + " " + out.string() + " exists and is not a directory");
  if (!fs::exists(out, ec)) {
    fs::create_directories(out);
    return;
  }
  std::vector<fs::path> run_files, other;
  // The lock file is the run's (RunDirLock, held by this process by now) and stays.
  for (const auto& e : fs::directory_iterator(out, ec))
    if (e.path().filename() != kRunLockFile)
      (is_run_output(e.path().filename()) ? run_files : other).push_back(e.path());
  if (ec) throw std::runtime_error("cannot list " + out.string() + ": " + ec.message());
  std::sort(run_files.begin(), run_files.end());
  std::sort(other.begin(), other.end());
  if (run_files.empty()) return;
  if (!overwrite)
    throw RunDirError("output directory " + out.string() + " already holds a run (" +
                      names_of(run_files) + "); choose another " + names.out + " or pass " +
                      names.overwrite);
  if (!other.empty())
    throw RunDirError(names.overwrite + ": " + out.string() +
                      " holds files that a run does not write (" + names_of(other) +
                      "); nothing was removed. Move them away or choose another " + names.out +
                      " (" + names.overwrite +
                      " removes only a run's own files: config.yaml, overrides.yaml, run.log, "
                      "metrics.csv, samples.csv, summary.json, report.html, figures/, "
                      "abstractions/, skills/, INCOMPLETE, *.partial)");
  for (const auto& p : run_files) {
    fs::remove_all(p, ec);
    if (ec)
      throw std::runtime_error(names.overwrite + ": cannot remove " + p.string() + ": " +
                               ec.message());
  }
}

}  // namespace skillab
