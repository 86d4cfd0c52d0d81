// The summary stage: summary.json (README, "Run outputs") with the outcome sentence, and the
// commit of the run's CSV logs.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "skillab/io.hpp"
#include "skillab/json.hpp"
#include "skillab/pipeline/option_reach.hpp"
#include "skillab/pipeline/store.hpp"
#include "stages.hpp"

namespace skillab::pipeline {

namespace {

// Evaluation's verdict (ground truth, after learning; never fed back): the matched label's
// agreement stands at least kMeaningfulMargin above the best baseline (chance, the cell, the cell
// and the hand command).
constexpr double kMeaningfulMargin = 0.05;
double best_baseline(const LabelScore& s) { return std::max({s.chance, s.pose_only, s.pose_hand}); }
bool meaningful(const LabelMatch& m) {
  return m.expr.valid() && m.score.agreement >= best_baseline(m.score) + kMeaningfulMargin;
}

double peak_rss_mb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  return 0.0;
}

}  // namespace

std::string outcome(const PipelineSettings& settings, const ExperimentState& st) {
  const auto& cs = settings.curiosity;
  std::string s;
  if (st.new_modules == 0 && st.frozen.empty())
    return "No abstraction was found: within " + std::to_string(st.samples) +
           " curiosity samples (max_samples " + std::to_string(cs.max_samples) +
           ") no module's output became a two-level slow feature that passed the freezing rule, "
           "so no skill was built.";
  s = std::to_string(st.new_modules) + " new abstraction" + (st.new_modules == 1 ? "" : "s") +
      " frozen in " + std::to_string(st.samples) + " curiosity samples";
  if (cs.target_modules > 0 && st.new_modules < cs.target_modules)
    s += " (" + std::to_string(cs.target_modules) + " wanted; the run stopped at max_samples " +
         std::to_string(cs.max_samples) + ")";
  s +=
      ", " + std::to_string(st.skills.size()) + " skill" + (st.skills.size() == 1 ? "" : "s") + ".";
  return s;
}

void write_outputs(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st) {
  st.metrics.commit();
  st.samples_csv.commit();
  const double wall = std::chrono::duration<double>(Clock::now() - st.t0).count();
  const std::int64_t total = st.samples + st.skill_samples + st.eval_samples;

  std::vector<json> abstractions;
  for (std::size_t i = 0; i < st.frozen.size(); ++i) {
    const FrozenInfo& f = st.frozen[i];
    const AbstractionEval& e = st.evals.size() > i ? st.evals[i] : AbstractionEval{};
    auto label_table = [](const LabelMatch& m) {
      json labels = json::object();
      for (std::size_t l = 0; l < m.all.size(); ++l)
        labels[std::string(kLabelNames[l])] = json::object({{"agreement", m.all[l].agreement},
                                                            {"chance", m.all[l].chance},
                                                            {"pose_only", m.all[l].pose_only},
                                                            {"pose_hand", m.all[l].pose_hand}});
      return labels;
    };
    // The matched label's scores on the random walk (the option's own run when it is one).
    const bool have_walk = e.evaluated && e.match.expr.valid();
    const LabelScore ws = have_walk ? e.walk_score : LabelScore{};
    std::vector<json> centers;
    for (const auto& c : f.meta.centers) centers.push_back(json_vector(c));
    abstractions.push_back(json::object({
        {"id", json(f.module.id)},
        {"option", json(f.meta.option)},
        {"loaded", json(f.loaded)},
        {"source", json(f.meta.source)},
        {"samples_until_frozen", json(f.meta.samples_until_frozen)},
        {"trained_samples", json(f.meta.trained_samples)},
        {"iteration_frozen", json(f.meta.iteration_frozen)},
        {"smoothed_error", json(f.meta.smoothed_error)},
        {"gated_windows", json(f.gated_windows)},
        {"information", json(e.information)},
        {"information_training", json(f.information)},
        {"matched_label", json(e.match.name())},
        {"encodes", json(e.match.expr.words())},
        {"best_single_label",
         json(e.match.label >= 0 ? std::string(kLabelNames[static_cast<std::size_t>(e.match.label)])
                                 : std::string("none"))},
        {"inverted", json(e.match.score.inverted)},
        {"agreement", json(e.evaluated ? e.match.score.agreement : NAN)},
        {"chance", json(e.evaluated ? e.match.score.chance : NAN)},
        {"pose_only", json(e.evaluated ? e.match.score.pose_only : NAN)},
        {"pose_hand", json(e.evaluated ? e.match.score.pose_hand : NAN)},
        {"above_baselines",
         json(e.evaluated ? e.match.score.agreement - best_baseline(e.match.score) : NAN)},
        {"meaningful", json(e.evaluated && meaningful(e.match))},
        {"random_walk",
         json::object(
             {{"evaluated_on", json(e.walk_evaluated ? "random_walk" : "the option's run")},
              {"agreement", json(have_walk ? ws.agreement : NAN)},
              {"chance", json(have_walk ? ws.chance : NAN)},
              {"pose_only", json(have_walk ? ws.pose_only : NAN)},
              {"pose_hand", json(have_walk ? ws.pose_hand : NAN)},
              {"labels", e.walk_evaluated ? label_table(e.walk) : json::object({})}})},
        {"evaluated_on",
         json(e.option >= 0 ? st.options[static_cast<std::size_t>(e.option)].name : "")},
        {"evaluation_samples", json(e.samples)},
        {"quantizer", json::object({{"kind", json(f.meta.quantizer.kind_name())},
                                    {"low", json_vector(f.meta.quantizer.low)},
                                    {"high", json_vector(f.meta.quantizer.high)}})},
        {"centers", json(centers)},
        {"labels", label_table(e.match)},
    }));
  }
  std::vector<json> skills;
  for (const auto& k : st.skills) {
    const AbstractionEval& e = st.evals.size() > static_cast<std::size_t>(k.frozen)
                                   ? st.evals[static_cast<std::size_t>(k.frozen)]
                                   : AbstractionEval{};
    skills.push_back(json::object({
        {"id", json(k.skill.id)},
        {"abstraction", json(k.skill.abstraction)},
        {"option", json(k.skill.option)},
        {"loaded", json(k.loaded)},
        {"event", json(e.match.name())},
        {"model_samples", json(k.skill.model_samples)},
        {"episodes", json(k.stats.episodes)},
        {"horizon", json(k.horizon)},
        {"success_rate", json(k.evaluated ? k.stats.success_rate() : NAN)},
        {"mean_steps", json(k.evaluated ? k.stats.mean_steps : NAN)},
        {"feature_changes_without_event",
         json(k.evaluated ? json(k.stats.feature_changes_without_event) : json())},
        {"failures_cup_displaced",
         json(k.evaluated ? json(k.stats.failures_cup_displaced) : json())},
        {"random_walk_success_rate", json(k.evaluated ? k.random_walk.success_rate() : NAN)},
        {"random_walk_mean_steps", json(k.evaluated ? k.random_walk.mean_steps : NAN)},
    }));
  }
  std::vector<json> options;
  const std::vector<UnjoinedOption> unjoined =
      unjoined_options(st.options, st.frozen.size(), st.skills.size());
  for (std::size_t i = 0; i < st.options.size(); ++i) {
    const auto& o = st.options[i];
    json fields = json::object({
        {"name", json(o.name)},
        {"kind", json(std::string(option_kind_label(o)))},
        {"timeout", json(o.timeout)},
        {"iterations", json(st.chosen.empty() ? 0 : st.chosen[i])},
        {"gated_iterations", json(st.gated_count.empty() ? 0 : st.gated_count[i])},
        {"share", json(st.iterations ? static_cast<double>(st.chosen[i]) / st.iterations : NAN)},
        {"share_after_first_module",
         json(st.iterations_after_first
                  ? static_cast<double>(st.chosen_after_first[i]) / st.iterations_after_first
                  : NAN)},
    });
    // A skill's option: the skill it is made from, and (biased) the cell it was bound to (null
    // when the skill never existed in the run).
    if (o.skill > 0) fields["skill"] = o.skill;
    // An option that never joined the internal state set (run.log says so too).
    for (const auto& u : unjoined)
      if (u.name == o.name) fields["never_joined"] = u.reason;
    if (o.kind == OptionKind::BiasedExplore)
      fields["center"] = o.bound ? json::array({o.center.x, o.center.y}) : json();
    options.push_back(std::move(fields));
  }
  const json summary = json::object({
      {"config", json(req.config.source.string())},
      {"seed", json(static_cast<std::int64_t>(st.seed))},
      {"plugins", json::object({
                      {"simulator", json(st.comps.plugin_name(PluginKind::Simulator))},
                      {"renderer", json(st.comps.plugin_name(PluginKind::Renderer))},
                      {"roadmap", json(st.comps.plugin_name(PluginKind::Roadmap))},
                      {"encoder", json(st.encoder_plugin)},
                      {"clusterer", json(st.clusterer_plugin)},
                      {"learner", json(st.comps.plugin_name(PluginKind::Learner))},
                  })},
      {"image", json::object({{"width", json(st.spec.width)},
                              {"height", json(st.spec.height)},
                              {"cameras", json(st.spec.cameras)}})},
      {"grid", json::object({{"cols", json(st.cols)}, {"rows", json(st.rows)}})},
      {"delta", json(settings.curiosity.delta)},
      {"gate_delta", json(settings.curiosity.gate_delta)},
      {"outcome", json(outcome(settings, st))},
      {"abstractions", json(abstractions)},
      {"skills", json(skills)},
      {"options", json(options)},
      {"totals", json::object({
                     {"samples", json(total)},
                     {"curiosity_samples", json(st.samples)},
                     {"skill_samples", json(st.skill_samples)},
                     {"evaluation_samples", json(st.eval_samples)},
                     {"approach_steps", json(st.approach_steps)},
                     {"iterations", json(st.iterations)},
                     {"new_modules", json(st.new_modules)},
                     {"module_restarts", json(st.restarts)},
                     {"refused_candidates", json(st.refusals)},
                     {"information_check_samples", json(st.check_samples)},
                     {"wall_seconds", json(wall)},
                     {"curiosity_seconds", json(st.curiosity_seconds)},
                     {"skill_seconds", json(st.skill_seconds)},
                     {"evaluation_seconds", json(st.evaluation_seconds)},
                     {"threads", json(st.world ? st.world->threads() : 1)},
                     {"samples_per_second", json(wall > 0 ? total / wall : NAN)},
                     {"curiosity_samples_per_second",
                      json(st.curiosity_seconds > 0 ? st.samples / st.curiosity_seconds : NAN)},
                     {"peak_rss_mb", json(peak_rss_mb())},
                 })},
  });
  write_file_atomic(req.out_dir / "summary.json", dump_json(summary));
}

}  // namespace skillab::pipeline
