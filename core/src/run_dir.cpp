// A run's output directory (see run_dir.hpp).
#include "skillab/run_dir.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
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

bool is_atomic_temporary(const std::string& name, std::string* base) {
  const auto t = name.rfind(".tmp.");
  if (t == std::string::npos || t + 5 >= name.size() ||
      name.find_first_not_of("0123456789", t + 5) != std::string::npos)
    return false;
  if (base) *base = name.substr(0, t);
  return true;
}

bool is_run_output(const fs::path& name) {
  static const std::vector<std::string> names = {
      "config.yaml",     "overrides.yaml", "run.log",       "metrics.csv",  "samples.csv",
      "summary.json",    "report.html",    "figures",       "abstractions", "skills",
      kIncompleteMarker, kRunLockFile,     "checkpoint.bin"};
  const std::string n = name.string();
  if (std::find(names.begin(), names.end(), n) != names.end()) return true;
  // A run file being written when the run was killed: write_file_atomic's `<name>.tmp.<pid>`.
  if (std::string base; is_atomic_temporary(n, &base)) return is_run_output(base);
  return name.extension() == ".partial";
}

// "a, b/, c" (directories with a slash), at most `most` names, then "... (N in all)".
std::string names_of(const std::vector<fs::path>& paths, std::size_t most) {
  std::string s;
  for (std::size_t i = 0; i < paths.size() && i < most; ++i) {
    std::error_code ec;
    s += (i ? ", " : "") + paths[i].filename().string() +
         (fs::is_directory(paths[i], ec) ? "/" : "");
  }
  if (paths.size() > most) s += ", ... (" + std::to_string(paths.size()) + " in all)";
  return s;
}

std::vector<RunInput> run_inputs(const ConfigNode& root) {
  std::vector<RunInput> out;
  const ConfigNode* load = root.at_path("abstractions.load");
  if (!load) return out;
  auto add = [&](const ConfigNode& n) {
    if (n.is_scalar()) out.push_back({fs::path(n.text()), n.loc().describe()});
  };
  if (load->is_sequence())
    for (const auto& item : load->items()) add(item);
  else
    add(*load);
  return out;
}

namespace {

// Whether `p` lies inside `dir` (or is `dir`), both made absolute and normal first.
bool is_within(const fs::path& p, const fs::path& dir) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(fs::absolute(p, ec), ec);
  const fs::path d = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  auto ai = a.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++ai) {
    if (di->empty()) continue;  // a trailing separator
    if (ai == a.end() || *ai != *di) return false;
  }
  return true;
}

// What INCOMPLETE says of the run in `out`, for the message refusing the directory: a run whose
// marker is still there while nobody holds the directory's lock (the caller holds it) was
// interrupted, by a kill or a crash.
std::string incomplete_note(const fs::path& out, const RunDirNames& names) {
  std::error_code ec;
  if (!fs::exists(out / kIncompleteMarker, ec)) return "";
  // The command line can resume it (skillab run --resume); Python's skillab.run cannot.
  const std::string resume = names.out == "--out" ? "`skillab run --resume " + out.string() +
                                                        "` continues it from its last durable "
                                                        "point, or pass "
                                                  : "there is no resume here: pass ";
  return "; it did not complete (INCOMPLETE is there and no process holds its lock: it was "
         "interrupted, e.g. killed, or failed): " +
         resume + names.overwrite + " to run it again there";
}

}  // namespace

std::string removal_blocker(const fs::path& path) {
  std::error_code ec;
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    return parent.string() + ": " + std::strerror(errno) + " (it holds " +
           path.filename().string() + ")";
  const fs::file_status st = fs::symlink_status(path, ec);
  if (ec || !fs::is_directory(st)) return "";
  if (::access(path.c_str(), R_OK | W_OK | X_OK) != 0)
    return path.string() + ": " + std::strerror(errno);
  for (const auto& e : fs::directory_iterator(path, ec)) {
    const fs::file_status s = fs::symlink_status(e.path(), ec);
    if (fs::is_directory(s)) {
      std::string b = removal_blocker(e.path());
      if (!b.empty()) return b;
    }
  }
  if (ec) return path.string() + ": cannot list it: " + ec.message();
  return "";
}

void prepare_run_dir(const fs::path& out, bool overwrite, const RunDirNames& names,
                     const std::vector<RunInput>& inputs) {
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
  if (!overwrite) {
    const std::string note = incomplete_note(out, names);
    if (!note.empty())
      throw RunDirError("output directory " + out.string() + " already holds a run (" +
                        names_of(run_files) + ")" + note + ", or choose another " + names.out);
    throw RunDirError("output directory " + out.string() + " already holds a run (" +
                      names_of(run_files) + "); choose another " + names.out + " or pass " +
                      names.overwrite);
  }
  for (const auto& in : inputs)
    if (is_within(in.path, out))
      throw RunDirError(names.overwrite + ": the run loads " + in.path.string() + " (" + in.where +
                        ": abstractions.load), which lies in the output directory " + out.string() +
                        ": overwriting would delete what the run is about to load; nothing was "
                        "removed. Choose another " +
                        names.out + ", or copy the run away and load it from there");
  if (!other.empty())
    throw RunDirError(names.overwrite + ": " + out.string() +
                      " holds files that a run does not write (" + names_of(other) +
                      "); nothing was removed. Move them away or choose another " + names.out +
                      " (" + names.overwrite +
                      " removes only a run's own files: config.yaml, overrides.yaml, run.log, "
                      "metrics.csv, samples.csv, summary.json, report.html, figures/, "
                      "abstractions/, skills/, INCOMPLETE, *.partial)");
  // Everything is checked before the first file goes: a directory that cannot be changed stops
  // the overwrite with the old run whole.
  for (const auto& p : run_files) {
    const std::string blocker = removal_blocker(p);
    if (!blocker.empty())
      throw RunDirError(names.overwrite + ": cannot remove " + p.string() + " (" + blocker +
                        "); nothing was removed");
  }
  for (const auto& p : run_files) {
    fs::remove_all(p, ec);
    if (ec)
      throw std::runtime_error(names.overwrite + ": cannot remove " + p.string() + ": " +
                               ec.message());
  }
}

}  // namespace skillab
