// The Slurm backend: an sbatch job-array script with one array task per job.
// Task i runs `skillab sweep ROOT --task-index i`, which runs job i of the
// manifest in ROOT/sweep.json exactly as the local backend would (same
// directory, same status.json), so `skillab sweep --collect ROOT` gives the
// same tables whichever backend ran the jobs.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "skillab/sweep/spec.hpp"
#include "skillab/sweep/sweep_export.hpp"

namespace skillab::sweep {

struct SlurmSubmission {
  std::filesystem::path script;  ///< ROOT/sweep.sbatch
  std::string job_id;            ///< empty when not submitted
};

/// Writes ROOT/sweep.sbatch (and ROOT/slurm/ for the task logs); when `submit`,
/// runs `sbatch --parsable` on it and records the job id in
/// ROOT/slurm/submissions.txt. Throws std::runtime_error with sbatch's output
/// when the submission fails.
SKILLAB_SWEEP_EXPORT SlurmSubmission submit_slurm(const Sweep& sweep,
                                                  const std::vector<std::size_t>& jobs,
                                                  const std::filesystem::path& skillab, bool submit,
                                                  const std::string& sbatch = "sbatch");

}  // namespace skillab::sweep
