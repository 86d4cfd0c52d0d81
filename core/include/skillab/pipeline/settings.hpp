// The pipeline's own configuration sections: `options`, `curiosity`, `skills`, `evaluation`,
// `abstractions` and `output`, read into typed, immutable settings (every key with its default and
// bounds).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skillab/config.hpp"
#include "skillab/pipeline/misfa.hpp"
#include "skillab/pipeline/pipeline_export.hpp"
#include "skillab/types.hpp"

namespace skillab::pipeline {

/// The kinds of exploratory option.
enum class OptionKind {
  RandomWalk,     ///< the six actions uniformly at random over the whole pose grid
  BiasedExplore,  ///< walk (unobserved) to a cell near `center`, then random-walk within `radius`
  Noise,  ///< "watching static": observations of seeded uniform noise; the robot does not move
  /// The robot's own rendered frames in random order: `frames` frames of a seeded random walk in a
  /// world of its own, recorded once, each observation drawn uniformly from them. The pixels are
  /// the world's, without its temporal structure; the robot does not move.
  ShuffledFrames,
};
/// Whether the option's observations are a recording that does not depend on the robot (noise,
/// shuffled frames): the robot does not move, no skill is built on its stream.
inline bool is_recording(OptionKind k) {
  return k == OptionKind::Noise || k == OptionKind::ShuffledFrames;
}

/// One exploratory option O^e_i.
struct OptionSpec {
  std::string name;
  OptionKind kind = OptionKind::RandomWalk;
  int timeout = 20;                ///< τ: steps per execution (the curiosity reward's window)
  GridCell center{2, 2};           ///< BiasedExplore: the cell it starts near
  int radius = 1;                  ///< BiasedExplore: Chebyshev radius of the region it explores
  bool approach_hand_open = true;  ///< BiasedExplore: open the hand before walking into the region
  /// BiasedExplore, `hand_rule: carry`: a hand closed outside the centre cell holds still until it
  /// opens; a hand closed in the centre cell moves with what it holds and opens only back there.
  bool carry = false;
  int after_modules =
      0;  ///< the option joins the internal state set once Φ holds this many modules
  /// Relative weights of the six actions (north, east, south, west, hand-close, hand-open); empty:
  /// uniform. A biased option that rarely opens the hand keeps a grasp longer.
  std::vector<double> action_weights;
  /// Skill reuse: the option is made from the run's `skill`-th skill (1: the first; skills loaded
  /// with `abstractions.load` count first, in load order, then those learned in the run) and joins
  /// the internal state set once that skill exists. 0: a configured option.
  int skill = 0;
  int frames = 2000;  ///< ShuffledFrames: how many frames are recorded
  /// skill_chunk_explore (kind RandomWalk): each execution first runs the skill's policy until it
  /// terminates, then random-walks for the rest of the τ steps.
  bool chunk = false;
  /// skill_chunk_explore: the cells of its skill's initiation set (row-major), filled once the
  /// skill exists; an execution that starts outside them first walks (unobserved) into one, as a
  /// biased option walks into its region. Empty: it starts wherever the robot is.
  std::vector<char> start_cells;
  /// skill_biased_explore (kind BiasedExplore): `center` is not configured but taken from the
  /// skill's reward model when the skill exists (bind_option_to_skill); false until then.
  bool bound = true;
  /// skill_biased_explore: its skill earned no reward in its model, so there is no cell to explore
  /// around; the option never joins (run.log and summary.json say so).
  bool unbindable = false;
  /// Whether `c` is in the option's region (its initiation set over S†).
  bool in_region(GridCell c) const;
};
/// The option's kind as written in the config (random_walk, biased_explore, noise,
/// skill_biased_explore, skill_chunk_explore).
std::string_view option_kind_label(const OptionSpec& option);

// The settings of the sections curiosity, skills, evaluation and output are declared once, in
// settings.cpp: each one's name, default, bounds or allowed values, unit and meaning. The reader,
// the default constructors below, configs/<section>/default.yaml (`skillab settings SECTION`) and
// the reference tables in docs/settings.md all come from that declaration.

/// Curious Dr. MISFA's parameters.
struct CuriositySettings {
  double delta;  ///< δ: freeze threshold on the smoothed estimation error
  /// A frozen module takes a window when its mean error is below this (0: no window gate).
  double gate_delta;
  /// A frozen module also takes every later window of the option it was frozen on (the option is
  /// assigned to it: that stream is encoded), whatever its error on the window.
  bool assign_options;
  /// Reward from the option's own stream (its previous trained window's mean estimation error minus
  /// this window's) instead of the window-summed decrease of the module's total error.
  bool stream_reward;
  /// Absolute learning progress on the option's own stream: |mean error of its older
  /// `progress_windows` trained windows − mean of its newer `progress_windows`| (0 until it has
  /// 2 x that many windows under the current adaptive module). Pure noise shows no progress in
  /// either direction; a learnable stream does until it is learned; forgetting is progress too.
  bool progress_reward;
  int progress_windows;
  /// The order in the stream (`reward: order`): how much slower the option's candidate's output
  /// is on the window than a signal in random order, window_order(); 0 for noise or frames in
  /// random order, near 1 for a stream whose slow feature the candidate has found.
  bool order_reward;
  /// One adaptive module for every stream (`modules: per_stream`, the default): each option's
  /// windows train a candidate module of its own, which freezes on its own stream alone, so an
  /// unlearnable stream cannot spoil a learnable one's module; false (`shared`, the paper): one
  /// adaptive module trains on whatever option runs. With one option the two are the same.
  bool per_stream_modules;
  /// A new module learns on the frames with what the frozen modules' outputs explain of them taken
  /// out (ResidualEncoder, residual_encoder.hpp): its slowest feature is the slowest thing they do
  /// not already say on its stream. A candidate made before a freeze starts over after it.
  bool residual;
  double eta;            ///< η of R^I ← (1 − η) R^I + η · reward
  double epsilon;        ///< initial ε of the ε-greedy internal policy
  double epsilon_decay;  ///< ε ← ε · decay per iteration
  /// ε never decays below this: the internal agent keeps trying every stream now and then, so a
  /// stream whose progress changes (a new module starts learning, or one stops) is noticed.
  double epsilon_min;
  /// On a freeze ε starts again at `epsilon` (true), or keeps decaying from where it is (false).
  bool epsilon_reset;
  double gamma;              ///< discount of the internal MDP
  double error_smoothing;    ///< rate of the moving average of ξ compared with δ
  std::int64_t min_samples;  ///< a module trains on at least this many samples before it can freeze
  int structure_window;      ///< recent outputs the two-cluster check looks at
  double min_share;          ///< each of the two main clusters holds at least this share of them
  double min_separation;     ///< and their centres are at least this far apart (feature units)
  double min_option_share;   ///< and at least this share of them came from one option
  double max_flip_rate;      ///< and consecutive outputs switch between the two at most this often
  double min_contrast;       ///< and that far apart relative to the outputs' mean distance to them
  /// And, last, the feature adds at least this much to what the robot knows (its own cell and
  /// hand command; see information_given_abstractions): self_information on
  /// `information_window` fresh steps of the candidate's option (observed, not trained on). A copy
  /// of the robot's own state or of a known abstraction is no new abstraction; a candidate that
  /// fails is replaced (0: no test).
  double min_information;
  /// What the robot knows in that test: its own cell and hand command (false), or those and the
  /// states of its frozen abstractions too (true: a copy of a known abstraction is refused).
  bool information_given_abstractions;
  int information_window;
  /// Where the two feature levels (for the tests above and the skill's quantizer) come from: the
  /// clusterer's two main centres, or the best two-group split of the recent outputs.
  LevelSource levels;
  std::int64_t restart_samples;  ///< an adaptive module that trained this long unfrozen is replaced
                                 ///< (0: never)
  std::int64_t max_samples;      ///< stop after this many curiosity samples
  int target_modules;    ///< stop once this many new modules are frozen (0: run to max_samples)
  int extra_iterations;  ///< iterations to keep running after the target is reached
  std::optional<GridCell> start;  ///< the hand's start cell (absent: drawn from the run seed)
  /// Every setting at its default (the declaration in settings.cpp).
  CuriositySettings();
};

/// Target-option (skill) construction.
struct SkillSettings {
  bool build;
  /// "threshold" (between the two main centres), "means" (the same, the centres first moved to
  /// the two means of the recent outputs, refine_two_means) or "sign"
  std::string quantizer;
  double
      hysteresis;  ///< threshold quantizer: band kept around the midpoint (share of half the gap)
  std::string reward;  ///< eq. (6) on the "raw" output, the "quantized" (−1/+1) output,
                       ///< or the raw output at feature-state "change"s only
  bool terminal;       ///< model the termination: feature-state changes end the option
  /// The robot's hand command (open / closed) is part of the skill's state (S† = cell x hand), so
  /// a skill can plan "close, then push". false: the cell alone (the paper's S†).
  bool hand_state;
  /// With hand_state: the closed hand is two states, closed on the spot and closed with the arm
  /// moved since (S† = cell x 3), so a skill can tell a hand that closed where it is from one that
  /// carries what it closed on. false: open / closed only.
  bool hand_motion;
  /// Pseudo-visits of zero reward per (s, a) in the mean eq. (6) reward (SkillModel).
  double reward_prior;
  int persistence;     ///< steps a new feature state must hold to count as a change (1: at once)
  int logged_samples;  ///< the option's latest logged (s, a, s', y) samples used for the model
  int extra_samples;   ///< further samples of the option under the frozen abstraction
  /// Practice: rounds of `practice_episodes` episodes of the skill's current policy (from random
  /// initiation states, the hand drawn), their transitions added to the model and the policy solved
  /// again after each round. Where the model promises a reward that a few noisy samples made up,
  /// the policy goes there, and the visits that earn nothing correct it. 0: no practice.
  int practice_rounds;
  int practice_episodes;
  double gamma;  ///< discount of the skill MDP
  int timeout;   ///< the skill terminates after this many steps without a feature change
  /// Every setting at its default (the declaration in settings.cpp).
  SkillSettings();
};

/// Evaluation against ground truth (after learning; never fed back).
struct EvaluationSettings {
  bool enabled;
  int samples;   ///< length of the fresh exploration run each abstraction is scored on
  int episodes;  ///< skill episodes from random initiation states (cell and hand drawn)
  /// Also score every abstraction on a fresh random walk when its option is not one.
  bool random_walk;
  int horizon;          ///< steps per episode (0: the skill's timeout)
  double min_minority;  ///< labels rarer than this in the run are not candidates for a match
  /// Every setting at its default (the declaration in settings.cpp).
  EvaluationSettings();
};

/// Abstractions and skills loaded at the start.
struct LoadSettings {
  std::vector<std::string> paths;
  std::vector<SourceLoc> locs;
};

struct OutputSettings {
  bool samples_csv;  ///< write samples.csv
  bool figures;      ///< run scripts/plot_run.py at the end
  /// Every setting at its default (the declaration in settings.cpp).
  OutputSettings();
};

/// The threads a run may use with `threads: auto` (the default): 2 when the process may run on two
/// cores or more (available_cpus(), process.hpp), else 1.
int default_threads();

struct PipelineSettings {
  /// Top-level key `threads`: 1 keeps everything on one thread; 2 draws the frames on a second
  /// thread while the physics steps (the results are the same bit for bit); more works as 2.
  /// 0 is `auto`: default_threads(), and the render thread only once the first frames show that
  /// drawing a frame takes long enough to be worth it (World::set_threads).
  int threads = 0;
  std::vector<OptionSpec> options;
  CuriositySettings curiosity;
  SkillSettings skills;
  EvaluationSettings evaluation;
  LoadSettings load;
  OutputSettings output;
};

/// The top-level keys the pipeline reads (besides the plugin sections, seed and plugin_paths).
const std::vector<std::string>& pipeline_sections();

/// The sections whose settings are declared in one table each: curiosity, skills, evaluation,
/// output.
SKILLAB_PIPELINE_EXPORT const std::vector<std::string>& declared_sections();
/// `section`'s keys with their values in `s`, one `key: value` line each in the declaration's
/// order; with `comments`, the default file's layout (the section's header, each key's meaning as
/// a comment): default_yaml(section) is settings_yaml(PipelineSettings{}, section, true). Throws
/// std::invalid_argument for a section not in declared_sections().
std::string settings_yaml(const PipelineSettings& s, std::string_view section, bool comments);
/// configs/<section>/default.yaml as the declaration writes it.
SKILLAB_PIPELINE_EXPORT std::string default_yaml(std::string_view section);
/// The markdown reference table of `section` (name, type, unit, default, allowed, meaning).
SKILLAB_PIPELINE_EXPORT std::string settings_reference(std::string_view section);

/// Reads and checks the pipeline's sections of a resolved config. Throws ConfigError.
PipelineSettings read_settings(const ConfigNode& root);

}  // namespace skillab::pipeline
