// The run's durable points (internal to the pipeline): `checkpoint.bin` in the run directory,
// written after every freeze and when the curiosity stage ends, read by `skillab run --resume`.
// It holds everything the curiosity loop changes that its outputs do not already hold (the
// abstractions and skills are read back from abstractions/ and skills/), so the resumed run draws
// and computes exactly what the uninterrupted one would have from that point on.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "experiment_state.hpp"
#include "skillab/pipeline/misfa.hpp"

namespace skillab::pipeline {

/// The checkpoint's file name inside the run directory.
inline constexpr const char* kCheckpointFile = "checkpoint.bin";

/// The internal agent and where it stands: its states are the options in `active`.
struct Explorer {
  std::vector<int> active;
  std::unique_ptr<InternalAgent> agent;
  int state = 0;
  int prev_state = 0;
  int last_action = kStay;
};

/// Where in the curiosity loop a checkpoint was taken.
struct LoopPoint {
  std::int64_t next_iteration = 0;
  int stop_countdown = -1;
  bool done = false;     ///< the curiosity stage has ended: the run resumes with the evaluation
  double elapsed = 0.0;  ///< seconds of the curiosity loop so far (skill building included)
};

/// Writes the checkpoint (atomically: a kill while writing leaves the previous one). `ex` may be
/// null when `at.done`. Flushes the CSV logs first: the checkpoint records their lengths.
void write_checkpoint(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st,
                      const Explorer* ex, const LoopPoint& at);

/// Reads `dir`'s checkpoint and checks its integrity and that it was written under `config_yaml`
/// (the run's config.yaml), without restoring anything. Throws std::runtime_error naming the file
/// and what is wrong.
void check_checkpoint(const std::filesystem::path& dir, const std::string& config_yaml);

/// Restores the run's state from its checkpoint into `st` (after setup(), which made the world and
/// loaded `abstractions.load`) and `ex`, and cuts the CSV logs back to their checkpointed lengths.
/// Throws std::runtime_error on a corrupt or mismatched checkpoint.
LoopPoint restore_checkpoint(const RunRequest& req, const PipelineSettings& settings,
                             ExperimentState& st, Explorer& ex);

}  // namespace skillab::pipeline
