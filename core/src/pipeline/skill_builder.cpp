// The skill builder, run on every freeze: the eq. (6) model of the frozen module's option from its
// logged transitions and fresh steps under the frozen abstraction, solved by the learner into a
// skill (target option), which is saved (README, "Skills").
#include <algorithm>
#include <cmath>
#include <optional>

#include <spdlog/spdlog.h>

#include "skillab/encoder.hpp"
#include "stages.hpp"

namespace skillab::pipeline {

namespace {

// One practice episode of `skill` in the run's world from a random initiation state (a cell of
// `cells`, the hand drawn), its transitions added to `model`; returns its steps.
int practice_episode(const PipelineSettings& settings, ExperimentState& st, const FrozenInfo& f,
                     const Skill& skill, const std::vector<char>& cells, SkillModel& model,
                     int iteration) {
  std::vector<int> starts;
  for (int c = 0; c < static_cast<int>(cells.size()); ++c)
    if (cells[static_cast<std::size_t>(c)]) starts.push_back(c);
  if (starts.empty()) return 0;
  const int c = starts[st.option_rng.below(starts.size())];
  World& w = *st.world;
  w.reset({c % st.cols, c / st.cols}, st.option_rng.below(2) == 1);
  Eigen::VectorXd y = f.module.encoder->encode(w.observe());
  SkillChunk chunk(skill);  // the skill's policy until it terminates, as a chunk option runs it
  chunk.start(y);
  while (const std::optional<Action> a = chunk.next(w.cell(), w.hand().closed, w.hand().moved)) {
    StepRecord r;
    r.from = w.cell();
    r.hand_from = w.hand().closed;
    r.moved_from = w.hand().moved;
    r.action = static_cast<int>(*a);
    w.step(*a);
    Eigen::VectorXd y_next = f.module.encoder->encode(w.observe());
    r.to = w.cell();
    r.hand_to = w.hand().closed;
    r.moved_to = w.hand().moved;
    r.gt = w.truth();
    model.add(transition_of(r, y, y_next, chunk.steps() > 0));
    log_sample(settings, st, "skill", iteration, f.option, r.to, r.action, f.module.id, false,
               f.module.id, &y_next, NAN, NAN, r.gt);
    ++st.skill_samples;
    chunk.observe(y_next, r);
    y = std::move(y_next);
  }
  return chunk.steps();
}

}  // namespace

void build_skill_for(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st,
                     int fi, int iteration) {
  const SkillSettings& ss = settings.skills;
  FrozenInfo& f = st.frozen[static_cast<std::size_t>(fi)];
  const OptionSpec& opt = st.options[static_cast<std::size_t>(f.option)];
  if (is_recording(opt.kind)) {
    spdlog::warn("module {} encodes the noise stream '{}': no skill is built", f.module.id,
                 opt.name);
    return;
  }
  const int hands = !ss.hand_state ? 1 : ss.hand_motion ? 3 : 2;
  SkillModel model(AugmentedSpace{st.cols, st.rows, hands}, f.meta.quantizer,
                   ss.reward == "raw"         ? SkillReward::Raw
                   : ss.reward == "quantized" ? SkillReward::Quantized
                                              : SkillReward::Change,
                   ss.persistence);
  model.set_reward_prior(ss.reward_prior);
  std::int64_t logged = 0;
  for (const auto& t : st.logs[static_cast<std::size_t>(f.option)]) {
    model.add(t);
    ++logged;
  }
  st.logs[static_cast<std::size_t>(f.option)].clear();
  // Further samples of the option under the frozen abstraction.
  const int n = ss.extra_samples;
  Eigen::VectorXd y_prev;
  bool have_prev = false;
  int done = 0;
  std::vector<Eigen::VectorXf> frames(static_cast<std::size_t>(opt.timeout));
  std::vector<StepRecord> steps(static_cast<std::size_t>(opt.timeout));
  while (done < n) {
    const int walked = approach(*st.world, opt, st.option_rng);
    st.approach_steps += walked;
    if (walked > 0) have_prev = false;
    bool chained_next = have_prev;
    if (!have_prev) {
      y_prev = f.module.encoder->encode(st.world->observe());
      have_prev = true;
    }
    OptionExecution exec = st.execution(opt);
    exec.begin(*st.world);
    const int len = std::min(opt.timeout, n - done);
    run_option_steps(*st.world, exec, st.option_rng, len, frames.data(), steps.data());
    for (int t = 0; t < len; ++t) {
      const StepRecord& r = steps[static_cast<std::size_t>(t)];
      Eigen::VectorXd y = f.module.encoder->encode(frames[static_cast<std::size_t>(t)]);
      model.add(transition_of(r, y_prev, y, t > 0 || chained_next));
      log_sample(settings, st, "skill", iteration, f.option, r.to, r.action, f.module.id, false,
                 f.module.id, &y, NAN, NAN, r.gt);
      ++st.skill_samples;
      y_prev = std::move(y);
    }
    done += len;
  }
  model.finish();
  const std::vector<char> cells = option_cells(opt, st.cols, st.rows);
  SkillInfo k;
  k.skill = build_skill(model, *st.learner, ss.gamma, cells, ss.timeout, ss.terminal);
  // Practice: the policy's own episodes correct what the model got wrong where the policy goes.
  std::int64_t practiced = 0;
  for (int round = 0; round < ss.practice_rounds; ++round) {
    for (int e = 0; e < ss.practice_episodes; ++e)
      practiced += practice_episode(settings, st, f, k.skill, cells, model, iteration);
    model.finish();
    k.skill = build_skill(model, *st.learner, ss.gamma, cells, ss.timeout, ss.terminal);
  }
  k.skill.id = static_cast<int>(st.skills.size()) + 1;
  k.skill.abstraction = f.module.id;
  k.skill.option = opt.name;
  k.frozen = fi;
  spdlog::info(
      "built skill {} on abstraction {}: {} model samples ({} logged, {} new, {} practised)",
      k.skill.id, f.module.id, model.samples(), logged, n, practiced);
  save_skill(req.out_dir / "skills" / ("skill_" + std::to_string(k.skill.id)), k.skill, f.meta,
             f.encoder_state, f.clusterer_state);
  st.skills.push_back(std::move(k));
}

}  // namespace skillab::pipeline
