// The mutable data of one experiment run (internal to the pipeline). In the MuJoCo sense this is
// the "data" beside the immutable "model": the settings (PipelineSettings) and the request are read
// by every stage and changed by none; everything a stage changes lives here, in one place, so what
// a stage reads and writes is visible from its signature.
//
// The stages, in order (each in its own file, declared in stages.hpp): setup.cpp, curiosity.cpp
// (with skill_builder.cpp on every freeze), evaluate.cpp, summary.cpp; run_log.cpp writes the CSV
// logs on the way.
#pragma once

#include <limits>

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "run_log.hpp"
#include "skillab/components.hpp"
#include "skillab/learner.hpp"
#include "skillab/pipeline/evaluation.hpp"
#include "skillab/pipeline/experiment.hpp"
#include "skillab/pipeline/misfa.hpp"
#include "skillab/pipeline/settings.hpp"
#include "skillab/pipeline/skill.hpp"
#include "skillab/pipeline/skill_options.hpp"
#include "skillab/pipeline/store.hpp"
#include "skillab/pipeline/world.hpp"
#include "skillab/rng.hpp"
#include "skillab/roadmap.hpp"

namespace skillab::pipeline {

using Clock = std::chrono::steady_clock;

/// Bookkeeping of a frozen (or loaded) module.
struct FrozenInfo {
  Module module;
  AbstractionMeta meta;
  std::string encoder_state, clusterer_state;
  bool loaded = false;
  int option = -1;  ///< option index in this run, -1 if its option is not part of the run
  std::int64_t gated_windows = 0;
  /// self_information of its training history when it froze (NaN: loaded, or not computed).
  double information = std::numeric_limits<double>::quiet_NaN();
};

/// A built (or loaded) skill and its evaluation.
struct SkillInfo {
  Skill skill;
  int frozen = -1;  ///< index into ExperimentState::frozen
  bool loaded = false;
  EpisodeStats stats, random_walk;
  int horizon = 0;
  bool evaluated = false;
};

/// The evaluation of one abstraction.
struct AbstractionEval {
  LabelMatch match;  ///< on a fresh run of the abstraction's option
  int option = -1;
  std::int64_t samples = 0;
  bool evaluated = false;
  LabelMatch walk;  ///< on a fresh random walk (when the option is not one)
  /// The scores of `match.expr` on that random walk (on the option's own run when it is one).
  LabelScore walk_score;
  bool walk_evaluated = false;
  /// self_information of its feature state on the evaluation run of its option (label-free).
  double information = std::numeric_limits<double>::quiet_NaN();
};

struct ExperimentState {
  /// Reads the seed and makes the components and the run's four random streams from `req`'s
  /// config (which must outlive the state).
  explicit ExperimentState(const RunRequest& req);

  // The declaration order is also the destruction order in reverse: every plugin object (world,
  // learner, modules) goes before `comps`, whose loader holds the plugin libraries.
  std::uint64_t seed;
  Components comps;
  // One stream per consumer, so that e.g. the evaluation's draws never shift the options'.
  Rng option_rng, agent_rng, noise_rng, eval_rng, recording_rng;
  /// The information test's stream: its fresh steps run in a world of their own (check_world), so
  /// testing a candidate never moves the learning run's robot or shifts its draws.
  Rng check_rng;
  Clock::time_point t0 = Clock::now();
  Clock::time_point last_progress{};

  // Made by setup.
  /// The options as the run uses them: the configured ones (settings.options), with each
  /// skill_biased_explore option bound to its skill's reward cell once the skill exists
  /// (bind_skill_options). The only part of the options that changes during a run.
  std::vector<OptionSpec> options;
  std::shared_ptr<RoadmapBuilder> roadmap_builder;
  Roadmap roadmap;
  std::unique_ptr<World> world;
  std::unique_ptr<World> check_world;  ///< made on the first information test
  std::shared_ptr<Learner> learner;
  ImageSpec spec;
  int cols = 10, rows = 5;
  std::string encoder_plugin, clusterer_plugin;

  // Φ (loaded modules first, then in freezing order), the skills and their evaluations.
  std::vector<FrozenInfo> frozen;
  std::vector<SkillInfo> skills;
  std::vector<AbstractionEval> evals;  ///< per frozen module, filled by evaluate

  // The adaptive module and the curiosity loop's bookkeeping.
  Module adaptive;
  int next_module_id = 1;
  int new_modules = 0;
  int restarts = 0;
  /// Fresh steps the information test observed (not trained on, not in samples.csv).
  std::int64_t check_samples = 0;
  int refusals =
      0;  ///< candidates replaced because their feature added nothing to the robot's state
  std::vector<std::deque<Transition>> logs;  ///< per option: the latest trained transitions
  std::deque<int> recent_option;  ///< option of each of the adaptive module's recent outputs
  /// curiosity.modules: per_stream: each option's candidate module and its recent options while
  /// another option's is the adaptive one (swapped in for that option's windows).
  std::vector<Module> stream_modules;
  std::vector<std::deque<int>> stream_recent;

  // The window of the current iteration.
  std::vector<Eigen::VectorXf> window;
  std::vector<StepRecord> records;
  bool window_continuous =
      false;  ///< the window's first step follows the previous one in the world
  int last_trained_option = -1;
  std::int64_t last_trained_step = -2;
  Eigen::VectorXd last_trained_y;

  // Counters for the summary.
  std::int64_t samples = 0;         ///< curiosity samples
  std::int64_t skill_samples = 0;   ///< samples for skill models
  std::int64_t eval_samples = 0;    ///< evaluation steps
  std::int64_t approach_steps = 0;  ///< unobserved moves of biased options
  std::int64_t iterations = 0;
  double epsilon = 1.0;
  std::vector<std::int64_t> chosen, chosen_after_first, gated_count;  ///< per option
  std::vector<double> stream_error;  ///< per option: mean error of its latest trained window
  /// per option: mean errors of its latest trained windows under the current adaptive module
  std::vector<std::deque<double>> window_errors;
  std::int64_t iterations_after_first = 0;
  double curiosity_seconds = 0.0;   ///< the curiosity loop's wall time, skill building excluded
  double skill_seconds = 0.0;       ///< building skills (model samples and the learner)
  double evaluation_seconds = 0.0;  ///< the evaluation stage

  CsvFile metrics, samples_csv;

  /// Per shuffled_frames option (by name): its recording, frames x I gray levels in 8 bits.
  std::map<std::string, std::vector<std::uint8_t>> recordings;
  /// Fills `x` with a frame drawn uniformly from shuffled_frames option `opt`'s recording, which
  /// is made on the first call: a random walk of opt.frames steps in a world of its own (plugin
  /// streams "recording/<name>"), from a random cell with the hand open.
  void shuffled_frame(const OptionSpec& opt, Eigen::VectorXf& x);

  /// The skill a skill option is made from, when it exists yet (nullptr otherwise).
  const SkillInfo* option_skill(const OptionSpec& o) const;
  /// One execution of option `o` (a chunk option runs its skill through the skill's abstraction).
  OptionExecution execution(const OptionSpec& o) const;
  /// Binds every skill_biased_explore option whose skill now exists to the skill's reward cell.
  void bind_skill_options();
  /// The frozen modules, for gating.
  std::vector<const Module*> frozen_modules() const;
  /// The option index of each frozen module (-1: not an option of this run).
  std::vector<int> frozen_options() const;
};

}  // namespace skillab::pipeline
