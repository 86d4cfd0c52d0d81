// Options made from learned skills: where a skill found its reward.
#include "skillab/pipeline/skill_options.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace skillab::pipeline {

std::vector<double> earned_reward_by_cell(const Skill& skill) {
  const AugmentedSpace& sp = skill.space;
  std::vector<double> earned(static_cast<std::size_t>(sp.cells()), 0.0);
  const int states =
      std::min<int>(sp.states(), static_cast<int>(skill.rewards.size()) / kNumActions);
  for (int s = 0; s < states; ++s) {
    const GridCell from = sp.cell(s);
    for (int a = 0; a < kNumActions; ++a) {
      const std::size_t i = static_cast<std::size_t>(s) * kNumActions + static_cast<std::size_t>(a);
      const double visits = i < skill.visits.size() ? static_cast<double>(skill.visits[i]) : 0.0;
      const double r = skill.rewards[i] * visits;
      if (!(r > 0.0)) continue;
      GridCell to = neighbour(from, static_cast<Action>(a));
      if (to.x < 0 || to.y < 0 || to.x >= sp.cols || to.y >= sp.rows) to = from;
      earned[static_cast<std::size_t>(from.y * sp.cols + from.x)] += r;
      if (!(to == from)) earned[static_cast<std::size_t>(to.y * sp.cols + to.x)] += r;
    }
  }
  return earned;
}

GridCell skill_reward_cell(const Skill& skill) {
  const std::vector<double> earned = earned_reward_by_cell(skill);
  std::size_t best = 0;
  for (std::size_t i = 1; i < earned.size(); ++i)
    if (earned[i] > earned[best]) best = i;
  if (earned.empty() || !(earned[best] > 0.0))
    throw std::runtime_error("skill " + std::to_string(skill.id) +
                             " earned no reward in its model: no cell to start near");
  const int cols = skill.space.cols;
  return {static_cast<int>(best) % cols, static_cast<int>(best) / cols};
}

std::vector<char> skill_start_cells(const Skill& skill) {
  const AugmentedSpace& sp = skill.space;
  std::vector<char> cells(static_cast<std::size_t>(sp.cells()), 0);
  for (std::size_t s = 0; s < skill.initiation.size(); ++s)
    if (skill.initiation[s]) {
      const GridCell c = sp.cell(static_cast<int>(s));
      cells[static_cast<std::size_t>(c.y * sp.cols + c.x)] = 1;
    }
  if (std::none_of(cells.begin(), cells.end(), [](char c) { return c != 0; })) return {};
  return cells;
}

OptionSpec bind_option_to_skill(OptionSpec option, const Skill& skill) {
  if (option.skill > 0 && !option.chunk && option.kind == OptionKind::BiasedExplore) {
    option.center = skill_reward_cell(skill);
    option.bound = true;
  }
  return option;
}

OptionExecution::OptionExecution(const OptionSpec& option, const Skill* skill,
                                 const Encoder* abstraction)
    : option_(&option), abstraction_(abstraction) {
  if (option.chunk) {
    if (!skill || !abstraction)
      throw std::logic_error("option '" + option.name + "' runs a skill that does not exist yet");
    chunk_.emplace(*skill);
  }
}

void OptionExecution::begin(World& world) {
  if (chunk_) chunk_->start(abstraction_->encode(world.observe()));
}

Action OptionExecution::next(const World& world, Rng& rng) const {
  if (chunk_ && chunk_->running())
    return *chunk_->next(world.cell(), world.hand().closed, world.hand().moved);
  return option_action(*option_, world.cell(), world.cols(), world.rows(), rng, &world.hand());
}

void OptionExecution::after_step(const Eigen::VectorXf& frame, const StepRecord& r) {
  if (chunk_ && chunk_->running()) chunk_->observe(abstraction_->encode(frame), r);
}

void run_option_steps(World& world, OptionExecution& exec, Rng& rng, int steps,
                      Eigen::VectorXf* frames, StepRecord* records) {
  for (int t = 0; t < steps; ++t) {
    StepRecord& r = records[t];
    r.from = world.cell();
    r.hand_from = world.hand().closed;
    r.moved_from = world.hand().moved;
    const Action a = exec.next(world, rng);
    world.step(a);
    r.action = static_cast<int>(a);
    world.observe_into(frames[t]);
    r.to = world.cell();
    r.hand_to = world.hand().closed;
    r.moved_to = world.hand().moved;
    if (exec.in_chunk()) {
      world.sync();
      exec.after_step(frames[t], r);
    }
    r.gt = world.truth();
  }
  world.sync();
}

Transition transition_of(const StepRecord& r, Eigen::VectorXd y_from, Eigen::VectorXd y_to,
                         bool chained) {
  Transition tn;
  tn.from = r.from;
  tn.action = static_cast<Action>(r.action);
  tn.to = r.to;
  tn.y_from = std::move(y_from);
  tn.y_to = std::move(y_to);
  tn.chained = chained;
  tn.hand_from = r.hand_from;
  tn.hand_to = r.hand_to;
  tn.moved_from = r.moved_from;
  tn.moved_to = r.moved_to;
  return tn;
}

}  // namespace skillab::pipeline
