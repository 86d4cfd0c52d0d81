// Skill reuse (after CCSA, Kompella et al. 2017): a learned skill gives the robot new exploratory
// options. skill_biased_explore starts near the cells where the skill's reward model found its
// reward; skill_chunk_explore runs the skill's policy, then explores from where it ended.
#pragma once

#include <algorithm>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "skillab/encoder.hpp"
#include "skillab/pipeline/settings.hpp"
#include "skillab/pipeline/skill.hpp"
#include "skillab/pipeline/world.hpp"
#include "skillab/rng.hpp"

namespace skillab::pipeline {

/// The reward the skill's model earned per cell: Σ over (s, a) of R(s, a) · visits(s, a), credited
/// to both cells of the transition (the cell the action starts in and the one it leads to; one
/// cell for the hand actions and for a move off the grid). Row-major over the skill's cols x rows
/// cells. A skill's reward is the feature change its abstraction encodes, and the event happened
/// between the two cells: the cell common to most rewarded transitions is where it happens (the
/// cup's cell for a topple, whether the feature changed as the hand moved in or, a step late or
/// with the arm in front of the cup, as it moved out). Crediting only the cell moved to put the
/// topple skill's centre one cell east of the cup on 3 of 20 bullet runs, the cell moved from on
/// 16 of 20; both cells found the cup's cell on all 20.
std::vector<double> earned_reward_by_cell(const Skill& skill);

/// The cell whose transitions earned the most reward (ties: the lowest index). Throws
/// std::runtime_error when the skill's model earned no reward at all.
GridCell skill_reward_cell(const Skill& skill);

/// The cells (row-major over the skill's cols x rows) with a state of the skill's initiation set:
/// where a chunk option made from the skill may start it. Empty when the set is empty.
std::vector<char> skill_start_cells(const Skill& skill);

/// `option` made from `skill`: a skill_biased_explore option gets the skill's reward cell as its
/// centre and is bound; any other option is returned as it is.
OptionSpec bind_option_to_skill(OptionSpec option, const Skill& skill);

/// The policy part of one skill_chunk_explore window: the skill's actions from where the robot is
/// until the skill terminates (its feature state changes under its persistence rule, or its
/// time-out), then none.
class SkillChunk {
 public:
  explicit SkillChunk(const Skill& skill)
      : skill_(&skill), tracker_(skill.quantizer, skill.persistence) {}
  /// Starts the chunk on the abstraction's output `y` for the current frame.
  void start(const Eigen::VectorXd& y) {
    start_state_ = state_ = tracker_.reset(y);
    steps_ = 0;
    running_ = true;
  }
  /// The skill's next action in `cell` with the hand command `hand_closed`; nullopt once the skill
  /// has terminated (or before start()).
  std::optional<Action> next(GridCell cell, bool hand_closed, bool moved = false) const {
    if (!running_) return std::nullopt;
    return skill_->act(cell, hand_closed, state_, moved);
  }
  /// Feeds the abstraction's output after the action next() gave.
  void observe(const Eigen::VectorXd& y) {
    if (!running_) return;
    state_ = tracker_.update(y);
    ++steps_;
    if (skill_->terminates(start_state_, state_, steps_)) running_ = false;
  }
  /// The same, with the step `r` the action made. The chunk also ends when the step brings the
  /// robot back to a state of the skill's it was in during this chunk (the same cell, hand command,
  /// motion and feature state): the policy is a function of that state, so from there it would go
  /// round the same loop until the time-out (a move into the grid's edge, east-west between two
  /// cells beside a lying cup, close-open on a cup the grasp does not move). Found on the grid
  /// world: a grasp skill's chunk pushed north at the top edge for 160,000 steps, a whole run.
  void observe(const Eigen::VectorXd& y, const StepRecord& r) {
    if (!running_) return;
    const AugmentedSpace& sp = skill_->space;
    if (steps_ == 0) {
      visited_.clear();
      visited_.push_back(sp.index(r.from, r.hand_from, state_, r.moved_from));
    }
    observe(y);
    if (!running_) return;
    const int s = sp.index(r.to, r.hand_to, state_, r.moved_to);
    if (std::find(visited_.begin(), visited_.end(), s) != visited_.end())
      running_ = false;
    else
      visited_.push_back(s);
  }
  bool running() const { return running_; }
  int steps() const { return steps_; }

 private:
  const Skill* skill_;
  FeatureTracker tracker_;
  int start_state_ = 0;
  int state_ = 0;
  int steps_ = 0;
  bool running_ = false;
  std::vector<int> visited_;  ///< the skill's states this chunk has been in
};

/// Whether `option` is a plain random walk (not a skill's chunk option, which is one after its
/// chunk).
inline bool is_random_walk(const OptionSpec& option) {
  return option.kind == OptionKind::RandomWalk && !option.chunk;
}

/// The actions of one execution of an exploratory option in a world: for skill_chunk_explore the
/// skill's policy first (its feature state read through the skill's abstraction), then the
/// option's own rule (option_action) for the rest. Biased options walk into their region before
/// (approach()), outside this.
class OptionExecution {
 public:
  /// `skill` and `abstraction` (the encoder of the skill's abstraction): required for a chunk
  /// option, ignored otherwise. Both must outlive the execution.
  OptionExecution(const OptionSpec& option, const Skill* skill, const Encoder* abstraction);
  /// Starts an execution from the world's current state (renders one frame for a chunk option).
  void begin(World& world);
  /// The next action in `world`.
  Action next(const World& world, Rng& rng) const;
  /// Feeds `frame`, the frame after the action, and the step `r` the action made to the chunk
  /// while it runs.
  void after_step(const Eigen::VectorXf& frame, const StepRecord& r);
  /// Whether the skill's chunk is still running.
  bool in_chunk() const { return chunk_ && chunk_->running(); }

 private:
  const OptionSpec* option_;
  const Encoder* abstraction_ = nullptr;
  std::optional<SkillChunk> chunk_;
};

/// Steps `world` `steps` times under `exec` (next(), then after_step()): the frame after step t
/// into frames[t] and the step into records[t]. While a skill's chunk runs, its policy looks at
/// every frame, so each is drawn at once; otherwise a frame is drawn on the world's render thread
/// (if it has one) while the next step's physics runs. Every frame is drawn when it returns.
void run_option_steps(World& world, OptionExecution& exec, Rng& rng, int steps,
                      Eigen::VectorXf* frames, StepRecord* records);

/// The skill model's transition of step `r` (cells, action, hand commands) with the abstraction's
/// outputs before and after it.
Transition transition_of(const StepRecord& r, Eigen::VectorXd y_from, Eigen::VectorXd y_to,
                         bool chained);

}  // namespace skillab::pipeline
