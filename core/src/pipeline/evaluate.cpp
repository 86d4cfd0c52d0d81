// The evaluation stage (after learning; never fed back; README, "Evaluation"): every abstraction
// scored against the ground-truth labels on a fresh run of its option (and of a random walk), and
// every skill's episodes against the random walk's from the same starts. All of it runs in one
// fresh world and draws from the run's evaluation stream, in this order. The scoring of a run
// (label matching, baselines) is in evaluation.cpp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <spdlog/spdlog.h>

#include "skillab/encoder.hpp"
#include "skillab/io.hpp"
#include "skillab/npy.hpp"
#include "skillab/renderer.hpp"
#include "skillab/simulator.hpp"
#include "stages.hpp"

namespace fs = std::filesystem;

namespace skillab::pipeline {

namespace {

// A cell drawn uniformly among those set in `mask` (index y * cols + x).
GridCell random_cell(const std::vector<char>& mask, int cols, Rng& rng) {
  std::vector<int> idx;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) idx.push_back(static_cast<int>(i));
  const int k = idx[rng.below(idx.size())];
  return GridCell{k % cols, k / cols};
}

int first_moving_option(const PipelineSettings& settings) {
  for (std::size_t i = 0; i < settings.options.size(); ++i)
    if (!is_recording(settings.options[i].kind)) return static_cast<int>(i);
  return -1;
}

// One scored exploration run of an abstraction: `samples` steps of `opt` in the fresh world `eval`
// from a random cell with the hand open, the feature state against every label; `csv` is the run
// as evaluation.csv.
struct ScoredRun {
  LabelMatch match;
  std::vector<EvalStep> steps;
  double information = std::numeric_limits<double>::quiet_NaN();
  std::string csv;
  // A few frames the robot saw in each feature state (for the report): the frame
  // kExampleSettle steps into a run of that state, up to kExamplesPerState runs.
  std::vector<Eigen::VectorXf> examples[2];
};
constexpr int kExampleSettle = 5;
constexpr std::size_t kExamplesPerState = 4;

// Frames as a (frames, pixels) float32 NPY file; nothing when there are none.
void write_frames(const fs::path& path, const std::vector<Eigen::VectorXf>& frames) {
  if (frames.empty()) return;
  fs::create_directories(path.parent_path());
  const std::size_t n = static_cast<std::size_t>(frames.front().size());
  std::vector<double> data;
  data.reserve(frames.size() * n);
  for (const auto& x : frames)
    for (Eigen::Index i = 0; i < x.size(); ++i) data.push_back(x(i));
  write_npy(path, {frames.size(), n}, data.data(), NpyDtype::Float32);
}

ScoredRun score_run(const EvaluationSettings& ev, ExperimentState& st, World& eval,
                    const FrozenInfo& f, const OptionSpec& opt) {
  const int cells = st.cols * st.rows;
  ScoredRun out;
  std::vector<EvalStep> steps;
  steps.reserve(static_cast<std::size_t>(ev.samples));
  std::vector<char> follows;
  std::string& csv = out.csv;
  csv = "step,cell_x,cell_y,hand_command,action,y0,feature_state";
  for (auto n : kLabelNames) {
    csv += ',';
    csv += n;
  }
  csv += '\n';
  eval.reset(
      random_cell(std::vector<char>(static_cast<std::size_t>(cells), 1), st.cols, st.eval_rng));
  int eval_fs = -1;
  int run_length = 0;
  OptionExecution exec = st.execution(opt);
  std::vector<Eigen::VectorXf> frames(static_cast<std::size_t>(opt.timeout));
  std::vector<StepRecord> records(static_cast<std::size_t>(opt.timeout));
  for (int t0 = 0; t0 < ev.samples; t0 += opt.timeout) {
    const bool walked = approach(eval, opt, st.eval_rng) > 0;
    if (walked) eval_fs = -1;
    exec.begin(eval);
    const int len = std::min(opt.timeout, ev.samples - t0);
    run_option_steps(eval, exec, st.eval_rng, len, frames.data(), records.data());
    for (int k = 0; k < len; ++k) {
      const int t = t0 + k;
      const StepRecord& r = records[static_cast<std::size_t>(k)];
      const Eigen::VectorXf& x = frames[static_cast<std::size_t>(k)];
      const Eigen::VectorXd y = f.module.encoder->encode(x);
      const GroundTruth& gt = r.gt;
      EvalStep s;
      s.feature_state = f.meta.quantizer.state(y, eval_fs);
      run_length = s.feature_state == eval_fs ? run_length + 1 : 1;
      eval_fs = s.feature_state;
      auto& ex = out.examples[s.feature_state == 1 ? 1 : 0];
      if (run_length == kExampleSettle && ex.size() < kExamplesPerState) ex.push_back(x);
      s.cell = gt.hand.y * st.cols + gt.hand.x;
      s.hand_closed = r.hand_to;
      for (std::size_t l = 0; l < kLabelNames.size(); ++l) s.labels[l] = label_value(gt, l);
      steps.push_back(s);
      follows.push_back(t > 0 && !(k == 0 && walked));
      append_int(csv, t);
      csv += ',';
      append_int(csv, gt.hand.x);
      csv += ',';
      append_int(csv, gt.hand.y);
      csv += s.hand_closed ? ",closed," : ",open,";
      csv += action_name(static_cast<Action>(r.action));
      csv += ',';
      append_num(csv, y.size() ? y(0) : NAN);
      csv += ',';
      append_int(csv, s.feature_state);
      for (std::size_t l = 0; l < kLabelNames.size(); ++l) csv += s.labels[l] ? ",1" : ",0";
      csv += '\n';
      ++st.eval_samples;
    }
  }
  out.match = match_label(steps, cells, ev.min_minority);
  {
    // What the feature state adds to the robot's own state on this run (label-free); a step
    // after an approach does not follow the one before.
    std::vector<int> q, self;
    for (const auto& s : steps) {
      q.push_back(s.feature_state);
      self.push_back(self_state_index(s.cell, s.hand_closed));
    }
    out.information = self_information(q, self, follows);
  }
  out.steps = std::move(steps);
  return out;
}

// Scores frozen module `fi` on its option's run (and on `walk` when that option is no random
// walk) into st.evals[fi] and the abstraction's evaluation CSVs.
void evaluate_abstraction(const RunRequest& req, const PipelineSettings& settings,
                          ExperimentState& st, World& eval, const OptionSpec& walk,
                          std::size_t fi) {
  const auto& ev = settings.evaluation;
  FrozenInfo& f = st.frozen[fi];
  AbstractionEval& e = st.evals[fi];
  e.option = f.option >= 0 && !is_recording(st.options[static_cast<std::size_t>(f.option)].kind)
                 ? f.option
                 : first_moving_option(settings);
  if (e.option < 0) return;
  const OptionSpec& opt = st.options[static_cast<std::size_t>(e.option)];
  const fs::path dir =
      req.out_dir / "abstractions" / ("abstraction_" + std::to_string(f.module.id));
  ScoredRun run = score_run(ev, st, eval, f, opt);
  e.match = std::move(run.match);
  e.walk_score = e.match.score;
  e.information = run.information;
  e.samples = ev.samples;
  e.evaluated = true;
  write_file_atomic(dir / "evaluation.csv", run.csv);
  if (settings.output.figures)
    for (int fs = 0; fs < 2; ++fs)
      write_frames(dir / ("examples_state" + std::to_string(fs) + ".npy"), run.examples[fs]);
  spdlog::info(
      "abstraction {}: encodes '{}' ({}) with agreement {:.3f} (chance {:.3f}, pose-only {:.3f}, "
      "pose and hand {:.3f}) on {} samples of '{}'",
      f.module.id, e.match.expr.words(), e.match.name(), e.match.score.agreement,
      e.match.score.chance, e.match.score.pose_only, e.match.score.pose_hand, ev.samples, opt.name);
  if (ev.random_walk && !is_random_walk(opt)) {
    ScoredRun w = score_run(ev, st, eval, f, walk);
    e.walk = std::move(w.match);
    e.walk_evaluated = true;
    write_file_atomic(dir / "evaluation_random_walk.csv", w.csv);
    if (e.match.expr.valid()) {
      const int cells = st.cols * st.rows;
      e.walk_score = score_expr(w.steps, cells, e.match.expr);
      const LabelScore& ws = e.walk_score;
      spdlog::info(
          "abstraction {} on the random walk: '{}' agreement {:.3f} (chance {:.3f}, pose-only "
          "{:.3f}, pose and hand {:.3f})",
          f.module.id, e.match.name(), ws.agreement, ws.chance, ws.pose_only, ws.pose_hand);
    }
  }
}

// An episode's start: a cell of the skill's initiation set and the hand open or closed.
struct Start {
  GridCell cell;
  bool hand_closed = false;
};

// What the episodes of one skill share.
struct EpisodeSetup {
  const SkillInfo& k;
  const FrozenInfo& f;
  LabelExpr
      label;  // what the abstraction encodes; invalid: none (the feature state's change counts)
  int horizon;
};

// One episode from `start` by the skill (or, without `use_skill`, by uniformly random actions).
// Success: the event (the matched label changes from its value at the start, or, when no label
// matched, the feature state changes) within the horizon, before the skill terminates.
// `frames`: when given, every frame of the episode (the start's first).
bool run_episode(ExperimentState& st, World& eval, const EpisodeSetup& es, const Start& start,
                 bool use_skill, int& steps_to_event, bool& feature_changed, bool& displaced,
                 std::vector<Eigen::VectorXf>* frames = nullptr) {
  feature_changed = false;
  displaced = false;
  const Skill& skill = es.k.skill;
  const LabelExpr& label = es.label;
  eval.reset(start.cell, start.hand_closed);
  Eigen::VectorXd y = es.f.module.encoder->encode(eval.observe());
  if (frames) frames->assign(1, eval.x());
  FeatureTracker tracker(skill.quantizer, skill.persistence);
  const int fs0 = tracker.reset(y);
  const bool l0 = label.valid() && label.value(eval.truth());
  int fs = fs0;
  const bool debug = use_skill && spdlog::should_log(spdlog::level::debug);
  // The random walk's actions and, with a matched label, its event do not depend on what it sees:
  // its frames are drawn (beside the next step's physics when the world has a render thread) but
  // not encoded.
  const bool blind = !use_skill && label.valid() && !frames;
  std::string trace = debug ? fmt::format(" y(0)={:.3f}", y.size() ? y(0) : NAN) : "";
  for (int t = 1; t <= es.horizon; ++t) {
    const Action a = use_skill ? skill.act(eval.cell(), eval.hand().closed, fs, eval.hand().moved)
                               : static_cast<Action>(st.eval_rng.below(kNumActions));
    if (debug)
      trace += fmt::format(" ({},{}){}f{}{}", eval.cell().x, eval.cell().y,
                           eval.hand().closed ? "c" : "o", fs, action_name(a).substr(0, 2));
    eval.step(a);
    ++st.eval_samples;
    displaced = displaced || eval.truth().cup_displaced;
    if (blind) {
      eval.observe_unseen();
    } else {
      y = es.f.module.encoder->encode(eval.observe());
      if (frames) frames->push_back(eval.x());
      fs = tracker.update(y);
    }
    const bool event = label.valid() ? label.value(eval.truth()) != l0 : fs != fs0;
    if (event) {
      steps_to_event = t;
      return true;
    }
    if (use_skill && skill.terminates(fs0, fs, t)) {
      feature_changed = fs != fs0;
      if (debug)
        spdlog::debug("skill {} episode from ({},{}) ended by {} without the event:{}", skill.id,
                      start.cell.x, start.cell.y, fs != fs0 ? "a feature change" : "its time-out",
                      trace);
      return false;
    }
  }
  if (debug)
    spdlog::debug("skill {} episode from ({},{}) timed out:{}", skill.id, start.cell.x,
                  start.cell.y, trace);
  return false;
}

// `first_success`: when given, gets the frames of the first successful episode.
EpisodeStats run_episodes(ExperimentState& st, World& eval, const EpisodeSetup& es,
                          const std::vector<Start>& starts, bool use_skill,
                          std::vector<Eigen::VectorXf>* first_success = nullptr) {
  EpisodeStats stats;
  double steps_sum = 0.0;
  std::vector<Eigen::VectorXf> frames;
  for (const Start& s : starts) {
    int steps = 0;
    bool feature_changed = false, displaced = false;
    ++stats.episodes;
    const bool record = first_success && first_success->empty();
    if (run_episode(st, eval, es, s, use_skill, steps, feature_changed, displaced,
                    record ? &frames : nullptr)) {
      ++stats.successes;
      steps_sum += steps;
      if (record) *first_success = std::move(frames);
    } else {
      if (feature_changed) ++stats.feature_changes_without_event;
      if (displaced) ++stats.failures_cup_displaced;
    }
  }
  stats.mean_steps = stats.successes ? steps_sum / stats.successes : 0.0;
  return stats;
}

// The skill's episodes and the random walk's from the same starts, into k.
void evaluate_skill(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st,
                    World& eval, SkillInfo& k) {
  const auto& ev = settings.evaluation;
  const int cells = st.cols * st.rows;
  const FrozenInfo& f = st.frozen[static_cast<std::size_t>(k.frozen)];
  const AbstractionEval& e = st.evals[static_cast<std::size_t>(k.frozen)];
  const int horizon = ev.horizon > 0 ? ev.horizon : k.skill.timeout;
  k.horizon = horizon;
  std::vector<char> init_cells(static_cast<std::size_t>(cells), 0);
  for (int s = 0; s < k.skill.space.states(); ++s)
    if (k.skill.initiation[static_cast<std::size_t>(s)]) {
      const GridCell c = k.skill.space.cell(s);
      init_cells[static_cast<std::size_t>(c.y * st.cols + c.x)] = 1;
    }
  if (std::none_of(init_cells.begin(), init_cells.end(), [](char c) { return c != 0; }))
    std::fill(init_cells.begin(), init_cells.end(), 1);
  // Initiation states: a cell of the initiation set and the hand open or closed, both drawn.
  std::vector<Start> starts;
  for (int i = 0; i < ev.episodes; ++i) {
    const GridCell c = random_cell(init_cells, st.cols, st.eval_rng);
    starts.push_back({c, st.eval_rng.below(2) == 1});
  }
  const EpisodeSetup es{k, f, e.match.expr, horizon};
  std::vector<Eigen::VectorXf> filmstrip;
  k.stats =
      run_episodes(st, eval, es, starts, true, settings.output.figures ? &filmstrip : nullptr);
  write_frames(req.out_dir / "skills" / ("skill_" + std::to_string(k.skill.id)) / "episode.npy",
               filmstrip);
  k.random_walk = run_episodes(st, eval, es, starts, false);
  k.evaluated = true;
  spdlog::info(
      "skill {} ('{}'): success {:.0f}% in {:.1f} steps ({} failures ended by a feature change "
      "without the event, {} with the cup pushed off its spot); random walk {:.0f}% in {:.1f} "
      "steps ({} episodes, horizon {})",
      k.skill.id, e.match.name(), 100 * k.stats.success_rate(), k.stats.mean_steps,
      k.stats.feature_changes_without_event, k.stats.failures_cup_displaced,
      100 * k.random_walk.success_rate(), k.random_walk.mean_steps, ev.episodes, horizon);
}

}  // namespace

void evaluate(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st) {
  const auto& ev = settings.evaluation;
  st.evals.assign(st.frozen.size(), {});
  if (!ev.enabled || st.frozen.empty()) return;
  const auto t0 = Clock::now();
  World eval(st.comps.make<Simulator>("evaluation"), st.comps.make<Renderer>("evaluation"), st.cols,
             st.rows);
  eval.simulator().set_roadmap(st.roadmap);
  use_threads(eval, settings.threads);
  // The random walk the abstractions are also scored on: the run's first random-walk option, or
  // the six actions uniformly with the paper's τ.
  OptionSpec walk;
  walk.name = "random_walk";
  for (const auto& o : st.options)
    if (is_random_walk(o)) {
      walk = o;
      break;
    }
  for (std::size_t fi = 0; fi < st.frozen.size(); ++fi)
    evaluate_abstraction(req, settings, st, eval, walk, fi);
  for (auto& k : st.skills) evaluate_skill(req, settings, st, eval, k);
  st.evaluation_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace skillab::pipeline
