// The curiosity stage: Curious Dr. MISFA's loop (README, "One iteration of Curious Dr. MISFA").
// Each iteration runs the current internal state's option for one window, lets a frozen module
// take it (gating) or trains the adaptive module on it, updates R^I, freezes the adaptive module
// when the freezing decision (curiosity_rules.hpp) says so, and picks the next option.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>

#include <spdlog/spdlog.h>

#include "checkpoint.hpp"
#include "skillab/clusterer.hpp"
#include "skillab/encoder.hpp"
#include "skillab/pipeline/curiosity_rules.hpp"
#include "skillab/pipeline/option_reach.hpp"
#include "skillab/pipeline/skill.hpp"
#include "skillab/residual_encoder.hpp"
#include "stages.hpp"

namespace skillab::pipeline {

namespace {

// A new adaptive module (the next id, fresh plugin instances); the bookkeeping that belongs to the
// adaptive module starts over with it.
Module new_adaptive(const PipelineSettings& settings, ExperimentState& st) {
  Module m;
  m.id = st.next_module_id;
  const std::string stream = "module" + std::to_string(m.id);
  if (settings.curiosity.residual && !st.frozen.empty()) {
    std::vector<std::shared_ptr<Encoder>> earlier;
    for (const auto& f : st.frozen) earlier.push_back(f.module.encoder);
    m.encoder = std::make_shared<ResidualEncoder>(st.comps.make_residual_encoder(stream),
                                                  std::move(earlier));
  } else {
    m.encoder = st.comps.make<Encoder>(stream);
  }
  m.clusterer = st.comps.make<Clusterer>("module" + std::to_string(m.id));
  m.encoder->initialize(st.spec.size());
  m.clusterer->initialize(m.encoder->output_dim());
  st.recent_option.clear();
  st.window_errors.assign(settings.options.size(), {});
  return m;
}

// A new candidate in place of the adaptive module (refused, or trained too long without
// freezing): nothing it trained on is its predecessor's, so its next window starts a fresh series.
void replace_adaptive(const PipelineSettings& settings, ExperimentState& st) {
  st.adaptive = new_adaptive(settings, st);
  st.last_trained_option = -1;
  st.last_trained_step = -2;
}

// Runs `opt` for one window of frames.size() steps of world `w` into `frames` / `records` (after a
// biased option's unobserved approach, drawn from `rng`): a moving option's steps, or, for a
// recording (the robot does not move), frames from `recorded`. Returns the steps the approach
// walked (0: the window follows the previous one).
int run_window(World& w, const OptionSpec& opt, ExperimentState& st, Rng& rng,
               const std::function<void(Eigen::VectorXf&)>& recorded,
               std::vector<Eigen::VectorXf>& frames, std::vector<StepRecord>& records) {
  const int tau = static_cast<int>(frames.size());
  const int walked = approach(w, opt, rng);
  if (!is_recording(opt.kind)) {
    OptionExecution exec = st.execution(opt);
    exec.begin(w);
    run_option_steps(w, exec, rng, tau, frames.data(), records.data());
    return walked;
  }
  for (std::size_t t = 0; t < frames.size(); ++t) {
    StepRecord& r = records[t];
    Eigen::VectorXf& x = frames[t];
    r.from = r.to = w.cell();
    r.hand_from = r.hand_to = w.hand().closed;
    r.moved_from = r.moved_to = w.hand().moved;
    r.action = -1;
    if (x.size() != st.spec.size()) x.resize(st.spec.size());
    recorded(x);
    r.gt = w.truth();
  }
  return walked;
}

// Runs the chosen option for one window of τ steps of the learning run into st.window /
// st.records.
void execute_window(const OptionSpec& opt, ExperimentState& st) {
  st.window.resize(static_cast<std::size_t>(opt.timeout));
  st.records.resize(static_cast<std::size_t>(opt.timeout));
  const int walked = run_window(
      *st.world, opt, st, st.option_rng,
      [&](Eigen::VectorXf& x) {
        if (opt.kind == OptionKind::Noise)
          fill_noise(x, st.noise_rng);
        else
          st.shuffled_frame(opt, x);
      },
      st.window, st.records);
  st.approach_steps += walked;
  st.window_continuous = walked == 0;
}

// A window taken by frozen module `g.module`: logged with that module's outputs, nothing trains.
void record_gated_window(const PipelineSettings& settings, ExperimentState& st, std::int64_t it,
                         int oi, const GateResult& g,
                         const std::vector<std::vector<Eigen::VectorXd>>& gate_outputs) {
  FrozenInfo& f = st.frozen[static_cast<std::size_t>(g.module)];
  ++f.gated_windows;
  ++st.gated_count[static_cast<std::size_t>(oi)];
  for (std::size_t t = 0; t < st.window.size(); ++t) {
    const auto& r = st.records[t];
    log_sample(settings, st, "curiosity", it, oi, r.to, r.action, f.module.id, false, f.module.id,
               &gate_outputs[static_cast<std::size_t>(g.module)][t], NAN, NAN, r.gt);
    ++st.samples;
  }
}

// Trains the adaptive module on the window of option `oi` that started at sample `first_step`,
// logs the window's transitions for the option's skill model, and returns the curiosity reward.
// What the robot knows at each recorded step, for the information test: its own cell and hand
// command and the feature state of every abstraction in `outputs` (its outputs on the step's
// frame), as one index. A candidate must add information to all of it.
std::vector<int> known_states(int cols, const std::vector<FrozenInfo>& frozen,
                              const std::vector<StepRecord>& records,
                              const std::vector<std::vector<Eigen::VectorXd>>& outputs) {
  std::vector<int> known;
  known.reserve(records.size());
  const std::size_t phi = std::min<std::size_t>(outputs.size(), 12);
  for (std::size_t t = 0; t < records.size(); ++t) {
    const auto& r = records[t];
    int k = self_state_index(r.to, cols, r.hand_to);
    for (std::size_t m = 0; m < phi; ++m) {
      const auto& ys = outputs[m];
      k = 2 * k + (t < ys.size() ? frozen[m].meta.quantizer.state(ys[t]) : 0);
    }
    known.push_back(k);
  }
  return known;
}

// The information test on fresh steps: the candidate's option runs for `information_window`
// steps (observed, not trained on) in a world of its own with its own random stream, and the
// candidate's feature state on them, under its final encoder, is compared with what the robot knows
// (known_states). Its own training outputs would not do: they come from an encoder that changed
// while it learned, and that drift reads as information a copy does not have. A world of its own
// keeps the test from moving the learning run's robot or shifting its draws. NaN when the levels
// cannot be found.
double fresh_information(const CuriositySettings& cs, ExperimentState& st, const OptionSpec& opt,
                         const Module& candidate) {
  Eigen::VectorXd low, high;
  if (!feature_levels(candidate, cs.levels, low, high).ok)
    return std::numeric_limits<double>::quiet_NaN();
  if (!st.check_world) {
    st.check_world =
        std::make_unique<World>(st.comps.make<Simulator>("information_check"),
                                st.comps.make<Renderer>("information_check"), st.cols, st.rows);
    st.check_world->simulator().set_roadmap(st.roadmap);
  }
  World& w = *st.check_world;
  Rng& rng = st.check_rng;
  w.reset({static_cast<int>(rng.below(static_cast<std::uint64_t>(st.cols))),
           static_cast<int>(rng.below(static_cast<std::uint64_t>(st.rows)))});
  const auto tau = static_cast<std::size_t>(opt.timeout);
  std::vector<Eigen::VectorXf> frames(tau);
  std::vector<StepRecord> records(tau);
  std::vector<int> q, known;
  std::vector<char> follows;
  std::vector<std::vector<Eigen::VectorXd>> phi(cs.information_given_abstractions ? st.frozen.size()
                                                                                  : 0);
  const auto recorded = st.recordings.find(opt.name);
  while (static_cast<int>(q.size()) < cs.information_window) {
    const bool continuous =
        run_window(
            w, opt, st, rng,
            [&](Eigen::VectorXf& x) {
              if (opt.kind == OptionKind::Noise || recorded == st.recordings.end())
                fill_noise(x, rng);
              else
                play_recorded_frame(recorded->second, st.spec.size(), rng, x);
            },
            frames, records) == 0 &&
        !q.empty();
    for (std::size_t m = 0; m < phi.size(); ++m) {
      phi[m].clear();
      for (const auto& x : frames) phi[m].push_back(st.frozen[m].module.encoder->encode(x));
    }
    const std::vector<int> k = known_states(st.cols, st.frozen, records, phi);
    for (std::size_t t = 0; t < tau; ++t) {
      const Eigen::VectorXd y = candidate.encoder->encode(frames[t]);
      follows.push_back(t > 0 || continuous);
      q.push_back(squared_distance(y, high) < squared_distance(y, low) ? 1 : 0);
      known.push_back(k[t]);
    }
    st.check_samples += static_cast<std::int64_t>(tau);
  }
  return self_information(q, known, follows);
}

double train_on_window(const PipelineSettings& settings, ExperimentState& st, std::int64_t it,
                       int oi, std::int64_t first_step) {
  const auto& cs = settings.curiosity;
  const OptionSpec& opt = st.options[static_cast<std::size_t>(oi)];
  // The time difference is taken across a switch of option (a switch is a fast change, so
  // "which stream" cannot become the slowest feature), but not across a gap (gated windows, an
  // approach).
  // With a module per stream, the module's previous sample is its own stream's last trained one.
  const bool continues = st.window_continuous && st.last_trained_step == first_step - 1 &&
                         (!cs.per_stream_modules || st.last_trained_option == oi);
  const bool same_stream = continues && st.last_trained_option == oi;
  // The order in the window as the candidate sees it before training on it: out of sample, under
  // one fixed encoder (after training on the window, even noise looks ordered along the direction
  // the module just fitted to it; while it learns, its output drifts within the window).
  double order = 0.0;
  if (cs.order_reward) {
    std::vector<Eigen::VectorXd> fixed;
    fixed.reserve(st.window.size());
    for (const auto& x : st.window) fixed.push_back(st.adaptive.encoder->encode(x));
    order = window_order(fixed);
  }
  TrainResult tr =
      train_window(st.adaptive, st.window, continues, cs.error_smoothing, cs.structure_window);
  double reward = tr.reward;
  // The window's mean estimation error, for the rewards measured on the option's own stream.
  double error_sum = 0.0;
  for (const auto& s : tr.steps) error_sum += s.error;
  const double window_error =
      tr.steps.empty() ? 0.0 : error_sum / static_cast<double>(tr.steps.size());
  if (cs.stream_reward) {
    // Progress on this option's own stream: its previous trained window's mean estimation
    // error minus this window's (0 on its first window).
    double& prev = st.stream_error[static_cast<std::size_t>(oi)];
    reward = std::isfinite(prev) ? prev - window_error : 0.0;
    prev = window_error;
  }
  if (cs.order_reward) reward = order;
  if (cs.progress_reward) {
    auto& h = st.window_errors[static_cast<std::size_t>(oi)];
    h.push_back(window_error);
    while (h.size() > 2 * static_cast<std::size_t>(cs.progress_windows)) h.pop_front();
    reward = absolute_progress(h, cs.progress_windows);
  }
  auto& log = st.logs[static_cast<std::size_t>(oi)];
  for (std::size_t t = 0; t < st.window.size(); ++t) {
    const auto& r = st.records[t];
    st.recent_option.push_back(oi);
    while (static_cast<int>(st.recent_option.size()) > cs.structure_window)
      st.recent_option.pop_front();
    if (!is_recording(opt.kind) && settings.skills.logged_samples > 0) {
      const bool has_prev = t > 0 || same_stream;
      if (has_prev) {
        const bool chained =
            !log.empty() && ((log.back().to == r.from && t > 0) || (t == 0 && same_stream));
        Transition tn =
            transition_of(r, t > 0 ? tr.outputs[t - 1] : st.last_trained_y, tr.outputs[t], chained);
        log.push_back(std::move(tn));
        while (static_cast<int>(log.size()) > settings.skills.logged_samples) log.pop_front();
      }
    }
    log_sample(settings, st, "curiosity", it, oi, r.to, r.action, st.adaptive.id, true, -1,
               &tr.outputs[t], tr.steps[t].total_error, tr.smoothed[t], r.gt);
    ++st.samples;
  }
  st.last_trained_option = oi;
  st.last_trained_step = st.samples - 1;
  st.last_trained_y = tr.outputs.back();
  return reward;
}

// Freezes the adaptive module: it joins Φ with the option that gave most of its recent training
// samples, is saved, gets a skill, and a new adaptive module starts.
void freeze(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st,
            int iteration) {
  const auto& cs = settings.curiosity;
  FrozenInfo f;
  f.option = main_option(st.recent_option, st.options.size()).option;
  f.module = std::move(st.adaptive);
  f.module.id = st.next_module_id;  // per-stream candidates are numbered when they freeze
  Eigen::VectorXd low, high;
  const FreezeCheck fc = feature_levels(f.module, cs.levels, low, high);
  const auto centers = f.module.clusterer->centers();
  Quantizer q;
  q.kind = settings.skills.quantizer == "sign" ? Quantizer::Kind::Sign : Quantizer::Kind::Threshold;
  if (fc.ok) {
    q.low = low;
    q.high = high;
    if (settings.skills.quantizer == "means") refine_two_means(f.module.recent, q.low, q.high);
    q.hysteresis = settings.skills.hysteresis;
  }
  AbstractionMeta& m = f.meta;
  m.id = f.module.id;
  m.option = st.options[static_cast<std::size_t>(f.option)].name;
  m.encoder_plugin = st.encoder_plugin;
  m.clusterer_plugin = st.clusterer_plugin;
  m.input_dim = st.spec.size();
  m.output_dim = f.module.encoder->output_dim();
  m.image = st.spec;
  m.quantizer = q;
  m.centers = centers;
  m.samples_until_frozen = st.samples;
  m.trained_samples = f.module.trained;
  m.iteration_frozen = iteration;
  m.smoothed_error = f.module.smoothed_error;
  {
    std::ostringstream es, css;
    f.module.encoder->save(es);
    f.module.clusterer->save(css);
    f.encoder_state = es.str();
    f.clusterer_state = css.str();
  }
  // Keep only what gating needs of the frozen module.
  f.module.recent.clear();
  spdlog::info(
      "froze module {} at sample {} (iteration {}): option '{}', {} trained samples, smoothed "
      "error {:.3f} "
      "< δ {}, clusters {:.0f}% / {:.0f}% apart {:.2f} (contrast {:.1f}, flips {:.3f})",
      m.id, st.samples, iteration, m.option, m.trained_samples, m.smoothed_error, cs.delta,
      100 * fc.low_share, 100 * fc.high_share, fc.separation, fc.contrast, fc.flip_rate);
  save_abstraction(req.out_dir / "abstractions" / ("abstraction_" + std::to_string(m.id)), m,
                   f.encoder_state, f.clusterer_state);
  st.frozen.push_back(std::move(f));
  ++st.new_modules;
  ++st.next_module_id;
  if (settings.skills.build) {
    const auto tk = Clock::now();
    build_skill_for(req, settings, st, static_cast<int>(st.frozen.size()) - 1, iteration);
    st.skill_seconds += std::chrono::duration<double>(Clock::now() - tk).count();
  }
  st.adaptive = new_adaptive(settings, st);
  st.last_trained_option = -1;
  // Residual candidates take out every frozen module: the other streams' candidates, made before
  // this freeze, start over with the new one among them.
  if (settings.curiosity.residual)
    for (std::size_t o = 0; o < st.stream_modules.size(); ++o)
      if (st.stream_modules[o].encoder) {
        st.stream_modules[o] = new_adaptive(settings, st);
        st.stream_recent[o].clear();
      }
}

// After a freeze: options that became available join (R^I kept); when an option was assigned and
// leaves, the internal agent starts over on the remaining states. Returns false when no option is
// left.
bool update_active(const PipelineSettings& settings, ExperimentState& st, Explorer& ex) {
  const auto& cs = settings.curiosity;
  st.bind_skill_options();  // a skill built on this freeze makes its options available
  const ActiveChange c = change_active_options(
      ex.active,
      wanted_options(st.options, st.frozen_options(), cs.assign_options, st.skills.size()));
  for (int i : c.joined)
    spdlog::info("option '{}' joins the internal state set",
                 st.options[static_cast<std::size_t>(i)].name);
  for (int i : c.left)
    spdlog::info("option '{}' is assigned to module {}: it leaves the internal state set",
                 st.options[static_cast<std::size_t>(i)].name, st.frozen.back().module.id);
  if (c.active.empty()) return false;
  if (c.restart()) {
    const int cur = ex.active[static_cast<std::size_t>(ex.state)];
    ex.active = c.active;
    ex.agent =
        std::make_unique<InternalAgent>(static_cast<int>(ex.active.size()), cs.eta, cs.gamma);
    const auto it = std::find(ex.active.begin(), ex.active.end(), cur);
    ex.state = it != ex.active.end() ? static_cast<int>(it - ex.active.begin())
                                     : static_cast<int>(st.agent_rng.below(ex.active.size()));
    ex.prev_state = ex.state;
    ex.last_action = kStay;
  } else {
    ex.active = c.active;
    for (std::size_t k = 0; k < c.joined.size(); ++k) ex.agent->add_state();
  }
  ex.agent->solve(*st.learner);
  return true;
}

// The loop's start: the records, the internal states and the agent, the robot's start cell.
// Returns false when there is nothing to explore.
bool start_curiosity(const PipelineSettings& settings, ExperimentState& st, Explorer& ex) {
  const auto& opts = st.options;
  const auto& cs = settings.curiosity;
  st.chosen.assign(opts.size(), 0);
  st.chosen_after_first.assign(opts.size(), 0);
  st.gated_count.assign(opts.size(), 0);
  st.stream_error.assign(opts.size(), NAN);
  st.logs.assign(opts.size(), {});

  // Internal states: the options available now (after_modules ≤ |Φ|), in config order, without
  // the options assigned to a frozen module (with assign_options: their stream is encoded).
  st.bind_skill_options();
  ex.active = wanted_options(opts, st.frozen_options(), cs.assign_options, st.skills.size());
  for (std::size_t i = 0; i < opts.size(); ++i)
    if (option_assigned(static_cast<int>(i), st.frozen_options(), cs.assign_options))
      spdlog::info("option '{}' is assigned to a loaded abstraction: it is not explored",
                   opts[i].name);
  for (int i : ex.active)
    spdlog::info("option '{}' joins the internal state set",
                 opts[static_cast<std::size_t>(i)].name);
  if (ex.active.empty()) {
    spdlog::warn(
        "every option is assigned to a loaded abstraction: curiosity has nothing to explore "
        "(curiosity.assign_options: false explores them again)");
    return false;
  }
  ex.agent = std::make_unique<InternalAgent>(static_cast<int>(ex.active.size()), cs.eta, cs.gamma);
  ex.agent->solve(*st.learner);

  GridCell start = cs.start.value_or(
      GridCell{static_cast<int>(st.option_rng.below(static_cast<std::uint64_t>(st.cols))),
               static_cast<int>(st.option_rng.below(static_cast<std::uint64_t>(st.rows)))});
  if (!st.world->contains(start))
    throw ConfigError("curiosity.start: cell (" + std::to_string(start.x) + ", " +
                      std::to_string(start.y) + ") is off the " + std::to_string(st.cols) + " x " +
                      std::to_string(st.rows) + " grid");
  st.world->reset(start);
  // Per stream: no module is adaptive between iterations; each option's is made on its first
  // window.
  st.adaptive = cs.per_stream_modules ? Module{} : new_adaptive(settings, st);
  st.stream_modules.clear();
  st.stream_modules.resize(opts.size());
  st.stream_recent.assign(opts.size(), {});
  st.epsilon = cs.epsilon;

  ex.state = static_cast<int>(st.agent_rng.below(ex.active.size()));
  ex.prev_state = ex.state;
  ex.last_action = kStay;
  return true;
}

}  // namespace

void curiosity(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st) {
  const auto& opts = st.options;
  const auto& cs = settings.curiosity;
  Explorer ex;
  // A resumed run goes on from its checkpoint (checkpoint.hpp): after a freeze, or after the loop.
  LoopPoint at;
  if (req.resume) {
    at = restore_checkpoint(req, settings, st, ex);
    if (at.done) return;
  } else if (!start_curiosity(settings, st, ex)) {
    write_checkpoint(req, settings, st, nullptr, {0, -1, true, 0.0});
    return;
  }
  int stop_countdown = at.stop_countdown;  // iterations left once the target is reached (-1: not)
  std::vector<std::vector<Eigen::VectorXd>> gate_outputs;
  const auto tc = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(at.elapsed));

  for (std::int64_t it = at.next_iteration;; ++it) {
    const int oi = ex.active[static_cast<std::size_t>(ex.state)];
    const OptionSpec& opt = opts[static_cast<std::size_t>(oi)];
    if (cs.per_stream_modules) {
      // This option's candidate module becomes the adaptive one for its window.
      std::swap(st.adaptive, st.stream_modules[static_cast<std::size_t>(oi)]);
      std::swap(st.recent_option, st.stream_recent[static_cast<std::size_t>(oi)]);
      if (!st.adaptive.encoder) st.adaptive = new_adaptive(settings, st);
    }
    const std::int64_t first_step = st.samples;
    execute_window(opt, st);
    ++st.chosen[static_cast<std::size_t>(oi)];
    if (st.new_modules > 0 || !st.frozen.empty()) {
      ++st.chosen_after_first[static_cast<std::size_t>(oi)];
      ++st.iterations_after_first;
    }

    // gate_delta 0: no window gate (nothing is compared, nothing is taken).
    const GateResult g = cs.gate_delta > 0.0 ? gate_window(st.frozen_modules(), st.window,
                                                           cs.gate_delta, &gate_outputs)
                                             : GateResult{};
    const bool gated = g.module >= 0;
    double reward = 0.0;
    if (gated) {
      record_gated_window(settings, st, it, oi, g, gate_outputs);
      // R^I is still updated, with 0, so a stream that is already encoded loses its appeal.
      ex.agent->update_reward(ex.prev_state, ex.last_action, ex.state, 0.0);
    } else {
      reward = train_on_window(settings, st, it, oi, first_step);
      ex.agent->update_reward(ex.prev_state, ex.last_action, ex.state, reward);
    }
    ++st.iterations;
    // The gate error is logged whether or not it gated: it shows how close a stream came to it.
    log_iteration(settings, st, it, oi, ex.last_action,
                  gated ? st.frozen[static_cast<std::size_t>(g.module)].module.id : 0,
                  g.lowest_error, reward);

    const FreezeCheck decision =
        freeze_decision(st.adaptive, st.recent_option, opts.size(), cs, gated, stop_countdown >= 0,
                        [&] { return fresh_information(cs, st, opt, st.adaptive); });
    if (decision.refuse) {
      spdlog::info(
          "module candidate on '{}' refused after {} samples: {} ({:.3f} of its entropy beyond "
          "what the robot knows: its cell and hand command{}; min_information {}): replaced by a "
          "new one",
          opt.name, st.adaptive.trained, decision.reason, decision.information,
          cs.information_given_abstractions
              ? " and its " + std::to_string(st.frozen.size()) + " abstractions"
              : std::string(),
          cs.min_information);
      ++st.refusals;
      replace_adaptive(settings, st);
    }
    const bool froze = decision.ok;
    if (decision.ok) {
      freeze(req, settings, st, static_cast<int>(it));
      st.frozen.back().information = decision.information;
      if (cs.epsilon_reset) st.epsilon = cs.epsilon;
      const bool left = update_active(settings, st, ex);
      if (cs.target_modules > 0 && st.new_modules >= cs.target_modules)
        stop_countdown = cs.extra_iterations;
      if (!left) {
        spdlog::info("every option's stream is encoded: curiosity stops");
        break;
      }
    }
    if (!gated && stop_countdown < 0 && cs.restart_samples > 0 &&
        st.adaptive.trained >= cs.restart_samples) {
      spdlog::info(
          "module {} on '{}' trained on {} samples without freezing (smoothed error {:.3f}; last "
          "check: {}): replaced by a new one",
          st.adaptive.id, opt.name, st.adaptive.trained, st.adaptive.smoothed_error,
          decision.reason.empty() ? "passed" : decision.reason);
      ++st.restarts;
      replace_adaptive(settings, st);
    }
    if (req.progress) show_progress(st, false);
    if (st.samples >= cs.max_samples) {
      if (cs.target_modules > 0 && st.new_modules < cs.target_modules)
        spdlog::warn("stopped at max_samples ({}) with {} of {} new modules frozen", cs.max_samples,
                     st.new_modules, cs.target_modules);
      break;
    }
    if (stop_countdown == 0) break;
    if (stop_countdown > 0) --stop_countdown;

    if (cs.per_stream_modules) {
      std::swap(st.adaptive, st.stream_modules[static_cast<std::size_t>(oi)]);
      std::swap(st.recent_option, st.stream_recent[static_cast<std::size_t>(oi)]);
    }
    // The internal policy and the next option.
    ex.agent->solve(*st.learner);
    const int action = ex.agent->choose(ex.state, st.epsilon, st.agent_rng);
    const int next = ex.agent->next_state(ex.state, action, st.agent_rng);
    st.epsilon = std::max(cs.epsilon_min, st.epsilon * cs.epsilon_decay);
    ex.prev_state = ex.state;
    ex.last_action = action;
    ex.state = next;
    // A durable point: everything the next iteration reads is as it will be.
    if (froze)
      write_checkpoint(req, settings, st, &ex,
                       {it + 1, stop_countdown, false,
                        std::chrono::duration<double>(Clock::now() - tc).count()});
  }
  st.curiosity_seconds =
      std::chrono::duration<double>(Clock::now() - tc).count() - st.skill_seconds;
  write_checkpoint(req, settings, st, nullptr, {0, -1, true, 0.0});
  if (req.progress) show_progress(st, true);
  spdlog::info(
      "curiosity: {} iterations, {} samples, {} new modules, {:.1f} s ({:.1f} s more building "
      "skills)",
      st.iterations, st.samples, st.new_modules, st.curiosity_seconds, st.skill_seconds);
  for (const auto& u : unjoined_options(opts, st.frozen.size(), st.skills.size()))
    spdlog::warn("option '{}' never joined the internal state set: {}", u.name, u.reason);
}

}  // namespace skillab::pipeline
