// The summary stage: summary.json (README, "Run outputs") with the outcome sentence, and the
// commit of the run's CSV logs.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "skillab/io.hpp"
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
  return m.label >= 0 && m.score.agreement >= best_baseline(m.score) + kMeaningfulMargin;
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

  std::vector<Json> abstractions;
  for (std::size_t i = 0; i < st.frozen.size(); ++i) {
    const FrozenInfo& f = st.frozen[i];
    const AbstractionEval& e = st.evals.size() > i ? st.evals[i] : AbstractionEval{};
    auto label_table = [](const LabelMatch& m) {
      std::vector<std::pair<std::string, Json>> labels;
      for (std::size_t l = 0; l < m.all.size(); ++l)
        labels.push_back({std::string(kLabelNames[l]),
                          Json::object({{"agreement", Json::number(m.all[l].agreement)},
                                        {"chance", Json::number(m.all[l].chance)},
                                        {"pose_only", Json::number(m.all[l].pose_only)},
                                        {"pose_hand", Json::number(m.all[l].pose_hand)}})});
      return Json::object(labels);
    };
    // The matched label's scores on the random walk (the option's own run when it is one).
    const LabelMatch& wm = e.walk_evaluated ? e.walk : e.match;
    const bool have_walk = e.evaluated && e.match.label >= 0;
    const LabelScore ws =
        have_walk ? wm.all[static_cast<std::size_t>(e.match.label)] : LabelScore{};
    std::vector<Json> centers;
    for (const auto& c : f.meta.centers) centers.push_back(Json::vector(c));
    abstractions.push_back(Json::object({
        {"id", Json::integer(f.module.id)},
        {"option", Json::string(f.meta.option)},
        {"loaded", Json::boolean(f.loaded)},
        {"source", Json::string(f.meta.source)},
        {"samples_until_frozen", Json::integer(f.meta.samples_until_frozen)},
        {"trained_samples", Json::integer(f.meta.trained_samples)},
        {"iteration_frozen", Json::integer(f.meta.iteration_frozen)},
        {"smoothed_error", Json::number(f.meta.smoothed_error)},
        {"gated_windows", Json::integer(f.gated_windows)},
        {"matched_label", Json::string(e.match.name())},
        {"inverted", Json::boolean(e.match.score.inverted)},
        {"agreement", Json::number(e.evaluated ? e.match.score.agreement : NAN)},
        {"chance", Json::number(e.evaluated ? e.match.score.chance : NAN)},
        {"pose_only", Json::number(e.evaluated ? e.match.score.pose_only : NAN)},
        {"pose_hand", Json::number(e.evaluated ? e.match.score.pose_hand : NAN)},
        {"above_baselines",
         Json::number(e.evaluated ? e.match.score.agreement - best_baseline(e.match.score) : NAN)},
        {"meaningful", Json::boolean(e.evaluated && meaningful(e.match))},
        {"random_walk",
         Json::object(
             {{"evaluated_on", Json::string(e.walk_evaluated ? "random_walk" : "the option's run")},
              {"agreement", Json::number(have_walk ? ws.agreement : NAN)},
              {"chance", Json::number(have_walk ? ws.chance : NAN)},
              {"pose_only", Json::number(have_walk ? ws.pose_only : NAN)},
              {"pose_hand", Json::number(have_walk ? ws.pose_hand : NAN)},
              {"labels", e.walk_evaluated ? label_table(e.walk) : Json::object({})}})},
        {"evaluated_on",
         Json::string(e.option >= 0 ? st.options[static_cast<std::size_t>(e.option)].name : "")},
        {"evaluation_samples", Json::integer(e.samples)},
        {"quantizer", Json::object({{"kind", Json::string(f.meta.quantizer.kind_name())},
                                    {"low", Json::vector(f.meta.quantizer.low)},
                                    {"high", Json::vector(f.meta.quantizer.high)}})},
        {"centers", Json::array(centers)},
        {"labels", label_table(e.match)},
    }));
  }
  std::vector<Json> skills;
  for (const auto& k : st.skills) {
    const AbstractionEval& e = st.evals.size() > static_cast<std::size_t>(k.frozen)
                                   ? st.evals[static_cast<std::size_t>(k.frozen)]
                                   : AbstractionEval{};
    skills.push_back(Json::object({
        {"id", Json::integer(k.skill.id)},
        {"abstraction", Json::integer(k.skill.abstraction)},
        {"option", Json::string(k.skill.option)},
        {"loaded", Json::boolean(k.loaded)},
        {"event", Json::string(e.match.name())},
        {"model_samples", Json::integer(k.skill.model_samples)},
        {"episodes", Json::integer(k.stats.episodes)},
        {"horizon", Json::integer(k.horizon)},
        {"success_rate", Json::number(k.evaluated ? k.stats.success_rate() : NAN)},
        {"mean_steps", Json::number(k.evaluated ? k.stats.mean_steps : NAN)},
        {"random_walk_success_rate",
         Json::number(k.evaluated ? k.random_walk.success_rate() : NAN)},
        {"random_walk_mean_steps", Json::number(k.evaluated ? k.random_walk.mean_steps : NAN)},
    }));
  }
  std::vector<Json> options;
  for (std::size_t i = 0; i < st.options.size(); ++i) {
    const auto& o = st.options[i];
    std::vector<std::pair<std::string, Json>> fields = {
        {"name", Json::string(o.name)},
        {"kind", Json::string(option_kind_label(o))},
        {"timeout", Json::integer(o.timeout)},
        {"iterations", Json::integer(st.chosen.empty() ? 0 : st.chosen[i])},
        {"gated_iterations", Json::integer(st.gated_count.empty() ? 0 : st.gated_count[i])},
        {"share",
         Json::number(st.iterations ? static_cast<double>(st.chosen[i]) / st.iterations : NAN)},
        {"share_after_first_module",
         Json::number(st.iterations_after_first ? static_cast<double>(st.chosen_after_first[i]) /
                                                      st.iterations_after_first
                                                : NAN)},
    };
    // A skill's option: the skill it is made from, and (biased) the cell it was bound to (null
    // when the skill never existed in the run).
    if (o.skill > 0) fields.emplace_back("skill", Json::integer(o.skill));
    if (o.kind == OptionKind::BiasedExplore)
      fields.emplace_back(
          "center",
          o.bound ? Json::array({Json::integer(o.center.x), Json::integer(o.center.y)}) : Json{});
    options.push_back(Json::object(fields));
  }
  const Json summary = Json::object({
      {"config", Json::string(req.config.source.string())},
      {"seed", Json::integer(static_cast<std::int64_t>(st.seed))},
      {"plugins", Json::object({
                      {"simulator", Json::string(st.comps.plugin_name(PluginKind::Simulator))},
                      {"renderer", Json::string(st.comps.plugin_name(PluginKind::Renderer))},
                      {"roadmap", Json::string(st.comps.plugin_name(PluginKind::Roadmap))},
                      {"encoder", Json::string(st.encoder_plugin)},
                      {"clusterer", Json::string(st.clusterer_plugin)},
                      {"learner", Json::string(st.comps.plugin_name(PluginKind::Learner))},
                  })},
      {"image", Json::object({{"width", Json::integer(st.spec.width)},
                              {"height", Json::integer(st.spec.height)},
                              {"cameras", Json::integer(st.spec.cameras)}})},
      {"grid", Json::object({{"cols", Json::integer(st.cols)}, {"rows", Json::integer(st.rows)}})},
      {"delta", Json::number(settings.curiosity.delta)},
      {"gate_delta", Json::number(settings.curiosity.gate_delta)},
      {"outcome", Json::string(outcome(settings, st))},
      {"abstractions", Json::array(abstractions)},
      {"skills", Json::array(skills)},
      {"options", Json::array(options)},
      {"totals",
       Json::object({
           {"samples", Json::integer(total)},
           {"curiosity_samples", Json::integer(st.samples)},
           {"skill_samples", Json::integer(st.skill_samples)},
           {"evaluation_samples", Json::integer(st.eval_samples)},
           {"approach_steps", Json::integer(st.approach_steps)},
           {"iterations", Json::integer(st.iterations)},
           {"new_modules", Json::integer(st.new_modules)},
           {"module_restarts", Json::integer(st.restarts)},
           {"wall_seconds", Json::number(wall)},
           {"curiosity_seconds", Json::number(st.curiosity_seconds)},
           {"samples_per_second", Json::number(wall > 0 ? total / wall : NAN)},
           {"curiosity_samples_per_second",
            Json::number(st.curiosity_seconds > 0 ? st.samples / st.curiosity_seconds : NAN)},
           {"peak_rss_mb", Json::number(peak_rss_mb())},
       })},
  });
  write_file_atomic(req.out_dir / "summary.json", summary.text + "\n");
}

}  // namespace skillab::pipeline
