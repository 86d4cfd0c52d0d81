// Reading the pipeline's config sections.
#include "skillab/pipeline/settings.hpp"

#include <algorithm>
#include <cstdlib>
#include <numeric>

#include "skillab/process.hpp"

namespace skillab::pipeline {

static std::string_view option_kind_name(OptionKind k) {
  switch (k) {
    case OptionKind::RandomWalk:
      return "random_walk";
    case OptionKind::BiasedExplore:
      return "biased_explore";
    case OptionKind::Noise:
      return "noise";
    case OptionKind::ShuffledFrames:
      return "shuffled_frames";
  }
  return "?";
}

std::string_view option_kind_label(const OptionSpec& option) {
  if (option.skill > 0) return option.chunk ? "skill_chunk_explore" : "skill_biased_explore";
  return option_kind_name(option.kind);
}

bool OptionSpec::in_region(GridCell c) const {
  if (kind != OptionKind::BiasedExplore) return true;
  return std::abs(c.x - center.x) <= radius && std::abs(c.y - center.y) <= radius;
}

const std::vector<std::string>& pipeline_sections() {
  static const std::vector<std::string> s = {"options",     "curiosity",    "skills",
                                             "evaluation",  "abstractions", "output",
                                             "description", "name",         "threads"};
  return s;
}

int default_threads() { return available_cpus() >= 2 ? 2 : 1; }

namespace {

GridCell read_cell(ConfigReader& r, std::string_view key, GridCell fallback) {
  const std::vector<std::int64_t> v =
      r.integers(key, {fallback.x, fallback.y}, 2, Bounds::range(0, 1000));
  return {static_cast<int>(v[0]), static_cast<int>(v[1])};
}

std::vector<OptionSpec> read_options(const ConfigNode& root) {
  std::vector<OptionSpec> out;
  const ConfigNode* list = root.find("options");
  if (!list || list->is_null()) {
    OptionSpec o;
    o.name = "random_walk";
    out.push_back(o);
    return out;
  }
  if (!list->is_sequence())
    throw ConfigError(list->loc(),
                      "options: expected a list of exploratory options, got " + list->type_name());
  if (list->items().empty()) throw ConfigError(list->loc(), "options: the list is empty");
  for (std::size_t i = 0; i < list->items().size(); ++i) {
    const ConfigNode& item = list->items()[i];
    ConfigReader r(item, "options[" + std::to_string(i) + "]");
    OptionSpec o;
    const std::string kind = r.text("kind", "random_walk",
                                    {"random_walk", "biased_explore", "noise", "shuffled_frames",
                                     "skill_biased_explore", "skill_chunk_explore"});
    const bool from_skill = kind == "skill_biased_explore" || kind == "skill_chunk_explore";
    o.kind = kind == "random_walk" || kind == "skill_chunk_explore" ? OptionKind::RandomWalk
             : kind == "biased_explore" || kind == "skill_biased_explore"
                 ? OptionKind::BiasedExplore
             : kind == "shuffled_frames" ? OptionKind::ShuffledFrames
                                         : OptionKind::Noise;
    if (from_skill) {
      o.skill = static_cast<int>(r.integer("skill", 1, Bounds::range(1, 1000)));
      o.chunk = kind == "skill_chunk_explore";
      o.bound = o.chunk;
    }
    o.name = r.text("name", kind);
    o.timeout = static_cast<int>(r.integer("timeout", 20, Bounds::range(2, 100000)));
    o.after_modules = static_cast<int>(r.integer("after_modules", 0, Bounds::range(0, 1000)));
    if (o.kind == OptionKind::ShuffledFrames)
      o.frames = static_cast<int>(r.integer("frames", o.frames, Bounds::range(10, 1000000)));
    if (!is_recording(o.kind) && item.find("action_weights")) {
      o.action_weights = r.numbers("action_weights", {}, kNumActions, Bounds::at_least(0.0));
      if (!(std::accumulate(o.action_weights.begin(), o.action_weights.end(), 0.0) > 0.0))
        r.fail("action_weights", "must not all be 0");
    }
    if (o.kind == OptionKind::BiasedExplore) {
      // A skill's option takes its centre from the skill (there is no `center` key to set).
      if (o.skill == 0) o.center = read_cell(r, "center", {2, 2});
      o.radius = static_cast<int>(r.integer("radius", 1, Bounds::range(0, 1000)));
      o.carry = r.text("hand_rule", "free", {"free", "carry"}) == "carry";
    }
    // The unobserved walk into the region (a chunk option's: into its skill's initiation set).
    if (o.kind == OptionKind::BiasedExplore || o.chunk)
      o.approach_hand_open = r.text("approach_hand", "open", {"open", "keep"}) == "open";
    r.finish();
    for (const auto& prev : out)
      if (prev.name == o.name)
        throw ConfigError(item.loc(), "options[" + std::to_string(i) + "]: the name '" + o.name +
                                          "' is used twice");
    out.push_back(o);
  }
  if (std::none_of(out.begin(), out.end(),
                   [](const OptionSpec& o) { return o.after_modules == 0 && o.skill == 0; }))
    throw ConfigError(list->loc(),
                      "options: at least one option must be available from the start "
                      "(after_modules: 0 and not made from a skill)");
  return out;
}

}  // namespace

PipelineSettings read_settings(const ConfigNode& root) {
  PipelineSettings s;
  {
    // `auto` (the composed default) or a count.
    const ConfigNode* t = root.find("threads");
    s.threads = 0;
    if (t && !(t->is_scalar() && t->text() == "auto")) {
      char* end = nullptr;
      const std::string text = t->is_scalar() ? t->text() : "";
      const long n = text.empty() ? 0 : std::strtol(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || n < 1 || n > 1024)
        throw ConfigError(t->loc(),
                          "threads: expected auto or a number of threads from 1 to "
                          "1024, got " +
                              (t->is_scalar() ? "'" + text + "'" : t->type_name()));
      s.threads = static_cast<int>(n);
    }
  }
  s.options = read_options(root);

  {
    ConfigReader r(root.find("curiosity"), "curiosity");
    auto& c = s.curiosity;
    c.delta = r.number("delta", c.delta, Bounds::positive());
    c.gate_delta = r.number("gate_delta", c.gate_delta, Bounds::range(0.0, 1e6));
    c.assign_options = r.flag("assign_options", c.assign_options);
    const std::string reward = r.text("reward", "order", {"total", "stream", "progress", "order"});
    c.stream_reward = reward == "stream";
    c.progress_reward = reward == "progress";
    c.order_reward = reward == "order";
    c.progress_windows = static_cast<int>(
        r.integer("progress_windows", c.progress_windows, Bounds::range(1, 10000)));
    c.per_stream_modules =
        r.text("modules", "per_stream", {"per_stream", "shared"}) == "per_stream";
    c.eta = r.number("eta", c.eta, Bounds::open(0.0, 1.0));
    c.epsilon = r.number("epsilon", c.epsilon, Bounds::range(0.0, 1.0));
    c.epsilon_decay = r.number("epsilon_decay", c.epsilon_decay, Bounds::range(0.0, 1.0));
    c.epsilon_min = r.number("epsilon_min", c.epsilon_min, Bounds::range(0.0, 1.0));
    c.epsilon_reset = r.flag("epsilon_reset", c.epsilon_reset);
    c.gamma = r.number("gamma", c.gamma, {0.0, 1.0, false, true});
    c.error_smoothing = r.number("error_smoothing", c.error_smoothing, {0.0, 1.0, true, false});
    c.min_samples = r.integer("min_samples", c.min_samples, Bounds::at_least(0));
    c.structure_window =
        static_cast<int>(r.integer("structure_window", c.structure_window, Bounds::range(10, 1e7)));
    c.min_share = r.number("min_share", c.min_share, Bounds::range(0.0, 0.5));
    c.min_separation = r.number("min_separation", c.min_separation, Bounds::at_least(0.0));
    c.min_option_share = r.number("min_option_share", c.min_option_share, Bounds::range(0.0, 1.0));
    c.max_flip_rate = r.number("max_flip_rate", c.max_flip_rate, Bounds::range(0.0, 1.0));
    c.min_contrast = r.number("min_contrast", c.min_contrast, Bounds::at_least(0.0));
    c.min_information = r.number("min_information", c.min_information, Bounds::range(0.0, 1.0));
    c.information_given_abstractions =
        r.text("information_given", "self", {"self", "abstractions"}) == "abstractions";
    c.information_window = static_cast<int>(
        r.integer("information_window", c.information_window, Bounds::range(100, 1e7)));
    c.levels = r.text("levels", "split", {"clusters", "split"}) == "split" ? LevelSource::Split
                                                                           : LevelSource::Clusters;
    c.restart_samples = r.integer("restart_samples", c.restart_samples, Bounds::at_least(0));
    c.max_samples = r.integer("max_samples", c.max_samples, Bounds::range(1, 1e10));
    c.target_modules =
        static_cast<int>(r.integer("target_modules", c.target_modules, Bounds::range(0, 1000)));
    c.extra_iterations =
        static_cast<int>(r.integer("extra_iterations", c.extra_iterations, Bounds::range(0, 1e8)));
    if (c.min_samples > c.max_samples)
      r.fail("min_samples", "is " + std::to_string(c.min_samples) + ", more than max_samples (" +
                                std::to_string(c.max_samples) + "): no module could ever freeze");
    if (r.has("start") && r.section()->find("start") && !r.section()->find("start")->is_null())
      c.start = read_cell(r, "start", {0, 0});
    else
      r.allow("start");
    r.finish();
  }
  {
    ConfigReader r(root.find("skills"), "skills");
    auto& k = s.skills;
    k.build = r.flag("build", k.build);
    k.quantizer = r.text("quantizer", k.quantizer, {"threshold", "means", "sign"});
    k.hysteresis = r.number("hysteresis", k.hysteresis, Bounds::range(0.0, 0.95));
    k.reward = r.text("reward", k.reward, {"change", "quantized", "raw"});
    k.terminal = r.flag("terminal", k.terminal);
    k.hand_state = r.flag("hand_state", k.hand_state);
    k.hand_motion = r.flag("hand_motion", k.hand_motion);
    if (k.hand_motion && !k.hand_state)
      r.fail("hand_motion",
             "needs skills.hand_state: true (the hand's motion is part of its state)");
    k.reward_prior = r.number("reward_prior", k.reward_prior, Bounds::range(0.0, 1e6));
    k.persistence =
        static_cast<int>(r.integer("persistence", k.persistence, Bounds::range(1, 1e6)));
    k.logged_samples =
        static_cast<int>(r.integer("logged_samples", k.logged_samples, Bounds::range(0, 1e8)));
    k.extra_samples =
        static_cast<int>(r.integer("extra_samples", k.extra_samples, Bounds::range(0, 1e8)));
    k.practice_rounds =
        static_cast<int>(r.integer("practice_rounds", k.practice_rounds, Bounds::range(0, 1000)));
    k.practice_episodes = static_cast<int>(
        r.integer("practice_episodes", k.practice_episodes, Bounds::range(1, 1e6)));
    k.gamma = r.number("gamma", k.gamma, {0.0, 1.0, false, true});
    k.timeout = static_cast<int>(r.integer("timeout", k.timeout, Bounds::range(1, 1e6)));
    r.finish();
  }
  {
    ConfigReader r(root.find("evaluation"), "evaluation");
    auto& e = s.evaluation;
    e.enabled = r.flag("enabled", e.enabled);
    e.samples = static_cast<int>(r.integer("samples", e.samples, Bounds::range(10, 1e8)));
    e.episodes = static_cast<int>(r.integer("episodes", e.episodes, Bounds::range(1, 1e7)));
    e.horizon = static_cast<int>(r.integer("horizon", e.horizon, Bounds::range(0, 1e6)));
    e.min_minority = r.number("min_minority", e.min_minority, Bounds::range(0.0, 0.5));
    e.random_walk = r.flag("random_walk", e.random_walk);
    r.finish();
  }
  {
    const ConfigNode* a = root.find("abstractions");
    ConfigReader r(a, "abstractions");
    const ConfigNode* load = r.child("load");
    if (load) {
      if (load->is_scalar()) {
        s.load.paths.push_back(load->text());
        s.load.locs.push_back(load->loc());
      } else if (load->is_sequence()) {
        for (const auto& item : load->items()) {
          if (!item.is_scalar())
            throw ConfigError(item.loc(), "abstractions.load: entries must be paths");
          s.load.paths.push_back(item.text());
          s.load.locs.push_back(item.loc());
        }
      } else {
        throw ConfigError(load->loc(),
                          "abstractions.load: expected a path (a run directory, an abstraction "
                          "or a skill) or a list of paths");
      }
    }
    r.finish();
  }
  {
    ConfigReader r(root.find("output"), "output");
    s.output.samples_csv = r.flag("samples_csv", s.output.samples_csv);
    s.output.figures = r.flag("figures", s.output.figures);
    r.finish();
  }
  return s;
}

}  // namespace skillab::pipeline
