// sbatch job-array scripts and their submission (see slurm.hpp).
#include "skillab/sweep/slurm.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "skillab/io.hpp"
#include "skillab/sweep/execute.hpp"

namespace fs = std::filesystem;

namespace skillab::sweep {

// Single-quotes a word for sh.
static std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_-./=:,+@%") == std::string::npos)
    return s;
  std::string o = "'";
  for (const char c : s) {
    if (c == '\'')
      o += "'\\''";
    else
      o += c;
  }
  return o + "'";
}

// Slurm's --array list for job indices: "0-3,5,7-9" (sorted, duplicates
// removed).
static std::string array_ranges(std::vector<std::size_t> jobs) {
  std::sort(jobs.begin(), jobs.end());
  jobs.erase(std::unique(jobs.begin(), jobs.end()), jobs.end());
  std::string out;
  for (std::size_t i = 0; i < jobs.size();) {
    std::size_t j = i;
    while (j + 1 < jobs.size() && jobs[j + 1] == jobs[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(jobs[i]);
    if (j > i) out += "-" + std::to_string(jobs[j]);
    i = j + 1;
  }
  return out;
}

// The sbatch script for `jobs` of `sweep`; `skillab` is the program the tasks
// run.
static std::string sbatch_script(const Sweep& sweep, const std::vector<std::size_t>& jobs,
                                 const fs::path& skillab) {
  const Resources& r = sweep.resources;
  std::ostringstream o;
  o << "#!/bin/bash\n"
    << "# skillab sweep " << sweep.name << ": " << jobs.size() << " of " << sweep.jobs.size()
    << " runs as a Slurm job array, one task per run (task i runs job i of "
       "sweep.json).\n"
    << "# Written by `skillab sweep --backend slurm`; gather results with\n"
    << "#   skillab sweep --collect " << shell_quote(sweep.root.string()) << "\n";
  o << "#SBATCH --job-name=" << sweep.name << "\n";
  std::string array = array_ranges(jobs);
  if (r.max_parallel > 0) array += "%" + std::to_string(r.max_parallel);
  o << "#SBATCH --array=" << array << "\n";
  o << "#SBATCH --output=" << (sweep.root / "slurm" / "%A_%a.out").string() << "\n";
  o << "#SBATCH --chdir=" << sweep.root.string() << "\n";
  auto opt = [&](const char* name, const std::string& v) {
    if (!v.empty()) o << "#SBATCH --" << name << "=" << v << "\n";
  };
  opt("partition", r.partition);
  opt("time", r.time);
  opt("mem", r.mem);
  opt("account", r.account);
  opt("qos", r.qos);
  opt("gres", r.gres);
  opt("constraint", r.constraint);
  if (r.cpus_per_task > 0) opt("cpus-per-task", std::to_string(r.cpus_per_task));
  for (const auto& e : r.extra) o << "#SBATCH " << e << "\n";
  o << "\nexec " << shell_quote(skillab.string()) << " sweep " << shell_quote(sweep.root.string())
    << " --task-index \"$SLURM_ARRAY_TASK_ID\"\n";
  return o.str();
}

SlurmSubmission submit_slurm(const Sweep& sweep, const std::vector<std::size_t>& jobs,
                             const fs::path& skillab, bool submit, const std::string& sbatch) {
  if (jobs.empty()) throw std::runtime_error("no jobs to submit");
  for (const auto j : jobs)
    if (j > 4000000) throw std::runtime_error("job index too large for a Slurm array");
  SlurmSubmission s;
  fs::create_directories(sweep.root / "slurm");
  s.script = sweep.root / "sweep.sbatch";
  write_file_atomic(s.script, sbatch_script(sweep, jobs, skillab));
  fs::permissions(s.script, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
  if (!submit) return s;
  std::string out;
  const int code = run_capture({sbatch, "--parsable", s.script.string()}, &out);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  if (code != 0)
    throw std::runtime_error("sbatch failed (exit " + std::to_string(code) + ")" +
                             (code == 127 ? " - is Slurm installed and sbatch on PATH?" : "") +
                             (out.empty() ? "" : ": " + out));
  // --parsable prints "jobid" or "jobid;cluster".
  std::string id = out.substr(out.rfind('\n') == std::string::npos ? 0 : out.rfind('\n') + 1);
  id = id.substr(0, id.find(';'));
  s.job_id = id;
  const fs::path log_file = sweep.root / "slurm" / "submissions.txt";
  std::ofstream log(log_file, std::ios::app);
  log << utc_now() << " job " << id << " array " << array_ranges(jobs) << "\n";
  log.close();
  // The job is submitted either way: a record that could not be written is said, not fatal.
  if (!log)
    spdlog::warn("cannot write {}: job {} is submitted, but not recorded there", log_file.string(),
                 id);
  return s;
}

}  // namespace skillab::sweep
