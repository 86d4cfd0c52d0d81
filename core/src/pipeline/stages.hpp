// The stages of an experiment run (internal to the pipeline), in the order run_experiment()
// (experiment.cpp) calls them. Each reads the request and the settings, which it never changes, and
// changes only the ExperimentState it is given.
#pragma once

#include <string>
#include <vector>

#include "experiment_state.hpp"
#include "skillab/pipeline/settings.hpp"
#include "skillab/pipeline/store.hpp"

namespace skillab::pipeline {

// setup.cpp ---------------------------------------------------------------------------------------

/// Abstractions and skills read from `abstractions.load`, checked against this run's plugins and
/// image size (also by `skillab validate`).
struct Loaded {
  std::vector<StoredAbstraction> abstractions;
  std::vector<Module> modules;
  std::vector<StoredSkill> skills;
  std::vector<int> skill_module;  ///< index into modules
};
/// Throws ConfigError naming the first mismatch.
Loaded load_abstractions(Components& comps, const PipelineSettings& s, const ImageSpec& spec);

/// Makes the world, the roadmap and the learner, loads the abstractions and skills into Φ and opens
/// the run logs.
void setup(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st);

// curiosity.cpp -----------------------------------------------------------------------------------

/// Curious Dr. MISFA until its stopping rule: freezes modules (saving each, with a skill built on
/// it by build_skill_for) and fills the counters and metrics.csv / samples.csv.
void curiosity(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st);

// skill_builder.cpp -------------------------------------------------------------------------------

/// Builds and saves the skill (target option) of frozen module `frozen_index` from its option's
/// logged transitions and `skills.extra_samples` new steps under the frozen abstraction. A module
/// on a noise stream gets none.
void build_skill_for(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st,
                     int frozen_index, int iteration);

// evaluate.cpp ------------------------------------------------------------------------------------

/// The evaluation stage (after learning; never fed back): scores every abstraction against the
/// ground-truth labels on fresh runs (evaluation.csv) and runs every skill's episodes against the
/// random walk. The scoring itself is in evaluation.cpp.
void evaluate(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st);

// summary.cpp -------------------------------------------------------------------------------------

/// Commits the CSV logs and writes summary.json.
void write_outputs(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st);

/// The summary's one-sentence outcome (what was frozen and built, or that nothing was).
std::string outcome(const PipelineSettings& settings, const ExperimentState& st);

}  // namespace skillab::pipeline
