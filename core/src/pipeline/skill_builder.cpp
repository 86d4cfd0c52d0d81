// The skill builder, run on every freeze: the eq. (6) model of the frozen module's option from its
// logged transitions and fresh steps under the frozen abstraction, solved by the learner into a
// skill (target option), which is saved (README, "Skills").
#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>

#include "skillab/encoder.hpp"
#include "stages.hpp"

namespace skillab::pipeline {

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
  SkillInfo k;
  k.skill = build_skill(model, *st.learner, ss.gamma, option_cells(opt, st.cols, st.rows),
                        ss.timeout, ss.terminal);
  k.skill.id = static_cast<int>(st.skills.size()) + 1;
  k.skill.abstraction = f.module.id;
  k.skill.option = opt.name;
  k.frozen = fi;
  spdlog::info("built skill {} on abstraction {}: {} model samples ({} logged, {} new)", k.skill.id,
               f.module.id, model.samples(), logged, n);
  save_skill(req.out_dir / "skills" / ("skill_" + std::to_string(k.skill.id)), k.skill, f.meta,
             f.encoder_state, f.clusterer_state);
  st.skills.push_back(std::move(k));
}

}  // namespace skillab::pipeline
