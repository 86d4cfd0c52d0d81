// The per-run data's construction, its two views of Φ and the options made from skills (see
// experiment_state.hpp).
#include "experiment_state.hpp"

#include <algorithm>

#include <spdlog/spdlog.h>

namespace skillab::pipeline {

ExperimentState::ExperimentState(const RunRequest& req)
    : seed(config_seed(req.config.root)),
      comps(req.config.root, seed, default_cache_dir()),
      option_rng(derive_seed(seed, "pipeline/options")),
      agent_rng(derive_seed(seed, "pipeline/agent")),
      noise_rng(derive_seed(seed, "pipeline/noise")),
      eval_rng(derive_seed(seed, "pipeline/evaluation")),
      recording_rng(derive_seed(seed, "pipeline/recording")),
      check_rng(derive_seed(seed, "pipeline/information_check")) {}

void ExperimentState::shuffled_frame(const OptionSpec& opt, Eigen::VectorXf& x) {
  auto it = recordings.find(opt.name);
  if (it == recordings.end()) {
    const auto t0 = Clock::now();
    World rec(comps.make<Simulator>("recording/" + opt.name),
              comps.make<Renderer>("recording/" + opt.name), cols, rows);
    rec.simulator().set_roadmap(roadmap);
    it = recordings.emplace(opt.name, record_random_walk(rec, opt.frames, recording_rng)).first;
    spdlog::info(
        "option '{}': recorded {} frames of a random walk to play in random order ({:.1f} s)",
        opt.name, opt.frames, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  play_recorded_frame(it->second, spec.size(), recording_rng, x);
}

std::vector<const Module*> ExperimentState::frozen_modules() const {
  std::vector<const Module*> p;
  for (const auto& f : frozen) p.push_back(&f.module);
  return p;
}

std::vector<int> ExperimentState::frozen_options() const {
  std::vector<int> o;
  for (const auto& f : frozen) o.push_back(f.option);
  return o;
}

const SkillInfo* ExperimentState::option_skill(const OptionSpec& o) const {
  return o.skill > 0 && o.skill <= static_cast<int>(skills.size())
             ? &skills[static_cast<std::size_t>(o.skill - 1)]
             : nullptr;
}

OptionExecution ExperimentState::execution(const OptionSpec& o) const {
  const SkillInfo* k = option_skill(o);
  return OptionExecution(
      o, k ? &k->skill : nullptr,
      k ? frozen[static_cast<std::size_t>(k->frozen)].module.encoder.get() : nullptr);
}

void ExperimentState::bind_skill_options() {
  for (auto& o : options) {
    const SkillInfo* k = option_skill(o);
    if (k && o.chunk && o.start_cells.empty()) o.start_cells = skill_start_cells(k->skill);
    if (o.bound || o.unbindable || !k) continue;
    const std::vector<double> earned = earned_reward_by_cell(k->skill);
    if (std::none_of(earned.begin(), earned.end(), [](double r) { return r > 0.0; })) {
      o.unbindable = true;
      spdlog::warn(
          "option '{}' is made from skill {}, which earned no reward in its model: there is "
          "no cell to explore around, so the option never joins",
          o.name, k->skill.id);
      continue;
    }
    o = bind_option_to_skill(o, k->skill);
    spdlog::info("option '{}' is made from skill {}: it explores within {} of cell ({}, {})",
                 o.name, k->skill.id, o.radius, o.center.x, o.center.y);
  }
}

}  // namespace skillab::pipeline
