// Reading the pipeline's config sections.
#include "skillab/pipeline/settings.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <numeric>
#include <stdexcept>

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

// ---- The declaration: one entry per setting ----------------------------------------------------

/// One setting of a section with settings struct S: its key, how it is read and written, its
/// default, and what it means. Made by the helpers below, never by hand.
template <class S>
struct Setting {
  std::string name;
  std::string type;     ///< as the reference names it: number, integer, bool, text, cell
  std::string unit;     ///< empty: none
  std::string allowed;  ///< the bounds or the allowed values, as the reference writes them
  std::string meaning;  ///< one line: the default file's comment and the reference's text
  std::function<void(S&)> set_default;
  std::function<void(ConfigReader&, S&)> read;  ///< the ConfigReader call, its default the field's
  std::function<std::string(const S&)> value;   ///< the field's value as YAML
};

std::string number_text(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string t(buf, res.ptr);
  if (t.find_first_of(".en") == std::string::npos) t += ".0";
  return t;
}

// A bound as the reference writes it: whole numbers in full, others as number_text.
std::string bound_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  return number_text(v);
}

std::string bounds_text(const Bounds& b) {
  const bool lo = std::isfinite(b.min), hi = std::isfinite(b.max);
  if (lo && hi)
    return std::string(b.min_open ? "(" : "[") + bound_text(b.min) + ", " + bound_text(b.max) +
           (b.max_open ? ")" : "]");
  if (lo) return std::string(b.min_open ? "> " : "≥ ") + bound_text(b.min);
  if (hi) return std::string(b.max_open ? "< " : "≤ ") + bound_text(b.max);
  return "any";
}

std::string choices_text(const std::vector<std::string>& choices) {
  std::string t;
  for (const auto& c : choices) t += (t.empty() ? "" : ", ") + c;
  return t;
}

/// A real number in `m`.
template <class S>
Setting<S> real(std::string name, double S::*m, double fallback, Bounds bounds, std::string unit,
                std::string meaning) {
  return {name,
          "number",
          std::move(unit),
          bounds_text(bounds),
          std::move(meaning),
          [m, fallback](S& s) { s.*m = fallback; },
          [name, m, bounds](ConfigReader& r, S& s) { s.*m = r.number(name, s.*m, bounds); },
          [m](const S& s) { return number_text(s.*m); }};
}

/// A whole number in `m` (int or std::int64_t).
template <class S, class T>
Setting<S> whole(std::string name, T S::*m, std::int64_t fallback, Bounds bounds, std::string unit,
                 std::string meaning) {
  return {name,
          "integer",
          std::move(unit),
          bounds_text(bounds),
          std::move(meaning),
          [m, fallback](S& s) { s.*m = static_cast<T>(fallback); },
          [name, m, bounds](ConfigReader& r, S& s) {
            s.*m = static_cast<T>(r.integer(name, s.*m, bounds));
          },
          [m](const S& s) { return std::to_string(s.*m); }};
}

/// true or false in `m`.
template <class S>
Setting<S> flag(std::string name, bool S::*m, bool fallback, std::string meaning) {
  return {name,
          "bool",
          "",
          "true, false",
          std::move(meaning),
          [m, fallback](S& s) { s.*m = fallback; },
          [name, m](ConfigReader& r, S& s) { s.*m = r.flag(name, s.*m); },
          [m](const S& s) { return std::string(s.*m ? "true" : "false"); }};
}

/// One of `choices`, kept as the text in `m`.
template <class S>
Setting<S> word(std::string name, std::string S::*m, std::string fallback,
                std::vector<std::string> choices, std::string meaning) {
  return {name,
          "text",
          "",
          choices_text(choices),
          std::move(meaning),
          [m, fallback](S& s) { s.*m = fallback; },
          [name, m, choices](ConfigReader& r, S& s) { s.*m = r.text(name, s.*m, choices); },
          [m](const S& s) { return s.*m; }};
}

/// One of `choices` that `set` maps onto fields of S (enums, several bools) and `get` reads back.
template <class S>
Setting<S> mapped(std::string name, std::string fallback, std::vector<std::string> choices,
                  std::function<void(S&, const std::string&)> set,
                  std::function<std::string(const S&)> get, std::string meaning) {
  return {
      name,
      "text",
      "",
      choices_text(choices),
      std::move(meaning),
      [set, fallback](S& s) { set(s, fallback); },
      [name, choices, set, get](ConfigReader& r, S& s) { set(s, r.text(name, get(s), choices)); },
      get};
}

template <class S>
using Table = std::vector<Setting<S>>;

template <class S>
void read_table(const Table<S>& table, ConfigReader& r, S& s) {
  for (const auto& setting : table) setting.read(r, s);
}

using C = CuriositySettings;
using K = SkillSettings;
using E = EvaluationSettings;
using O = OutputSettings;

// Curious Dr. MISFA's settings. Checked beside the table, in read_settings: min_samples ≤
// max_samples.
const Table<C>& curiosity_table() {
  static const Table<C> t = {
      real("delta", &C::delta, 0.3, Bounds{0.0, 1e6, true, false}, "error",
           "freeze threshold on the smoothed estimation error (paper: 0.3)"),
      real("gate_delta", &C::gate_delta, 0.0, Bounds::range(0.0, 1e6), "error",
           "a frozen module takes a window whose mean error is below this (0: no gate)"),
      flag("assign_options", &C::assign_options, true,
           "the option a module was frozen on is assigned to it and not explored again"),
      mapped<C>(
          "reward", "order", {"total", "stream", "progress", "order"},
          [](C& c, const std::string& v) {
            c.stream_reward = v == "stream";
            c.progress_reward = v == "progress";
            c.order_reward = v == "order";
          },
          [](const C& c) -> std::string {
            return c.stream_reward     ? "stream"
                   : c.progress_reward ? "progress"
                   : c.order_reward    ? "order"
                                       : "total";
          },
          "the order in the window: 1 - mean squared step / (2 variance) of the candidate's "
          "output before it trains on it (or: total, stream, progress: learning progress)"),
      whole("progress_windows", &C::progress_windows, 4, Bounds::range(1, 10000), "windows",
            "reward: progress: windows per half of the learning-progress comparison"),
      mapped<C>(
          "modules", "per_stream", {"per_stream", "shared"},
          [](C& c, const std::string& v) { c.per_stream_modules = v == "per_stream"; },
          [](const C& c) -> std::string { return c.per_stream_modules ? "per_stream" : "shared"; },
          "a candidate module per option, trained on its own stream only (or: shared, the "
          "paper's one adaptive module for every stream; the same with one option)"),
      flag("residual", &C::residual, false,
           "a new module learns on the frames with what the frozen modules' outputs explain "
           "taken out (a regression on its own stream), so it cannot find their features again"),
      real("eta", &C::eta, 0.2, Bounds::open(0.0, 1.0), "",
           "R^I <- (1 - eta) R^I + eta * reward (the paper gives no value)"),
      real("epsilon", &C::epsilon, 1.0, Bounds::range(0.0, 1.0), "probability",
           "initial epsilon of the epsilon-greedy internal policy (paper)"),
      real("epsilon_decay", &C::epsilon_decay, 0.995, Bounds::range(0.0, 1.0), "per iteration",
           "epsilon <- epsilon * decay per iteration (paper)"),
      real("epsilon_min", &C::epsilon_min, 0.1, Bounds::range(0.0, 1.0), "probability",
           "epsilon never decays below this"),
      flag("epsilon_reset", &C::epsilon_reset, false,
           "a freeze does not start epsilon again at `epsilon` (true: it does)"),
      real("gamma", &C::gamma, 0.9, {0.0, 1.0, false, true}, "",
           "discount of the internal stay/switch MDP"),
      real("error_smoothing", &C::error_smoothing, 0.01, {0.0, 1.0, true, false}, "per sample",
           "rate of the moving average of ξ compared with delta (time constant 100 samples)"),
      whole("min_samples", &C::min_samples, 5000, Bounds::at_least(0), "samples",
            "no module freezes before it trained on this many samples"),
      whole("structure_window", &C::structure_window, 1000, Bounds::range(10, 1e7), "outputs",
            "recent outputs the two-cluster check looks at"),
      real("min_share", &C::min_share, 0.1, Bounds::range(0.0, 0.5), "share",
           "each of the two main clusters holds at least 10 % of them"),
      real("min_separation", &C::min_separation, 1.0, Bounds::at_least(0.0), "feature units",
           "and their centres lie at least 1.0 apart (unit-variance feature)"),
      real("min_option_share", &C::min_option_share, 0.8, Bounds::range(0.0, 1.0), "share",
           "and 80 % of them came from one option (the module encodes one stream)"),
      real("max_flip_rate", &C::max_flip_rate, 0.05, Bounds::range(0.0, 1.0), "share",
           "and consecutive outputs switch between the two clusters at most 5 % of the time"),
      real("min_contrast", &C::min_contrast, 5.0, Bounds::at_least(0.0), "ratio",
           "and 5 times as far apart as the outputs' mean distance to their centre"),
      real("min_information", &C::min_information, 0.1, Bounds::range(0.0, 1.0), "share of entropy",
           "last: the feature's own past tells at least this share of its entropy beyond what "
           "the robot knows (a copy of the robot's own state is refused)"),
      mapped<C>(
          "information_given", "self", {"self", "abstractions"},
          [](C& c, const std::string& v) {
            c.information_given_abstractions = v == "abstractions";
          },
          [](const C& c) -> std::string {
            return c.information_given_abstractions ? "abstractions" : "self";
          },
          "what the robot knows there: its cell and hand (or: abstractions, those and the states "
          "of its frozen abstractions, so a copy of one is refused too)"),
      whole("information_window", &C::information_window, 2000, Bounds::range(100, 1e7), "steps",
            "fresh steps of the option that test observes"),
      mapped<C>(
          "levels", "split", {"clusters", "split"},
          [](C& c, const std::string& v) {
            c.levels = v == "split" ? LevelSource::Split : LevelSource::Clusters;
          },
          [](const C& c) -> std::string {
            return c.levels == LevelSource::Split ? "split" : "clusters";
          },
          "the two levels come from the best two-group split of the recent outputs (or: "
          "clusters)"),
      whole("restart_samples", &C::restart_samples, 10000, Bounds::at_least(0), "samples",
            "replace an adaptive module that trained this long without freezing (0: never)"),
      whole("max_samples", &C::max_samples, 100000, Bounds::range(1, 1e10), "samples",
            "give up after this many curiosity samples"),
      whole("target_modules", &C::target_modules, 1, Bounds::range(0, 1000), "modules",
            "stop once this many new modules are frozen (0: run to max_samples)"),
      whole("extra_iterations", &C::extra_iterations, 0, Bounds::range(0, 1e8), "iterations",
            "iterations to run on after the target is reached"),
      {"start", "cell", "cell", "[x, y] from 0 to 1000, or null",
       "the hand's start cell [x, y]; null: drawn from the seed", [](C& c) { c.start.reset(); },
       [](ConfigReader& r, C& c) {
         if (r.has("start") && r.section()->find("start") && !r.section()->find("start")->is_null())
           c.start = read_cell(r, "start", {0, 0});
         else
           r.allow("start");
       },
       [](const C& c) {
         return c.start ? "[" + std::to_string(c.start->x) + ", " + std::to_string(c.start->y) + "]"
                        : std::string("null");
       }},
  };
  return t;
}

// Skill (target option) construction. Checked beside the table, in read_settings: hand_motion
// needs hand_state.
const Table<K>& skills_table() {
  static const Table<K> t = {
      flag("build", &K::build, true, "build a skill for every new abstraction"),
      word("quantizer", &K::quantizer, "threshold", {"threshold", "means", "sign"},
           "midpoint between the two main cluster centres (or: means, sign)"),
      real("hysteresis", &K::hysteresis, 0.5, Bounds::range(0.0, 0.95), "share of half the gap",
           "the state changes only past halfway from the midpoint to the other centre"),
      word("reward", &K::reward, "change", {"change", "quantized", "raw"},
           "eq. (6) ||y(t) - y(t-1)|| counted on feature-state changes (or: raw, quantized)"),
      flag("terminal", &K::terminal, true,
           "a feature-state change ends the option (modelled as an absorbing state)"),
      flag("hand_state", &K::hand_state, true,
           "the skill's state is cell x hand command x feature state"),
      flag("hand_motion", &K::hand_motion, true,
           "a closed hand is two states: closed on the spot, closed and moved since"),
      real("reward_prior", &K::reward_prior, 0.0, Bounds::range(0.0, 1e6), "visits",
           "pseudo-visits of zero reward per (s, a) in the mean eq. (6) reward"),
      whole("persistence", &K::persistence, 10, Bounds::range(1, 1e6), "steps",
            "a new feature state counts only after it held 10 steps"),
      whole("logged_samples", &K::logged_samples, 500, Bounds::range(0, 1e8), "samples",
            "the option's latest logged (s, a, s', y) samples that enter the model"),
      whole("extra_samples", &K::extra_samples, 5000, Bounds::range(0, 1e8), "samples",
            "further samples of the option under the frozen abstraction"),
      whole("practice_rounds", &K::practice_rounds, 0, Bounds::range(0, 1000), "rounds",
            "rounds of the skill's own episodes added to its model (measured: no gain)"),
      whole("practice_episodes", &K::practice_episodes, 30, Bounds::range(1, 1e6), "episodes",
            "episodes per practice round"),
      real("gamma", &K::gamma, 0.9, {0.0, 1.0, false, true}, "", "discount of the skill MDP"),
      whole("timeout", &K::timeout, 30, Bounds::range(1, 1e6), "steps",
            "the skill terminates on a feature-state change or after this many steps"),
  };
  return t;
}

// Evaluation against the ground truth (after learning; never fed back).
const Table<E>& evaluation_table() {
  static const Table<E> t = {
      flag("enabled", &E::enabled, true,
           "score the abstractions and skills against the ground truth"),
      whole("samples", &E::samples, 4000, Bounds::range(10, 1e8), "samples",
            "fresh exploration run each abstraction is scored on"),
      whole("episodes", &E::episodes, 100, Bounds::range(1, 1e7), "episodes",
            "skill episodes from random initiation states, cell and hand drawn (and as many "
            "random-walk episodes from the same states)"),
      whole("horizon", &E::horizon, 0, Bounds::range(0, 1e6), "steps",
            "steps per episode; 0: the skill's timeout"),
      real("min_minority", &E::min_minority, 0.005, Bounds::range(0.0, 0.5), "share",
           "labels rarer than this in the run cannot be matched"),
      flag("random_walk", &E::random_walk, true,
           "also score each abstraction on a fresh random walk (when its option is not one)"),
  };
  return t;
}

// What a run writes besides its summary.
const Table<O>& output_table() {
  static const Table<O> t = {
      flag("samples_csv", &O::samples_csv, true, "samples.csv: one row per sample"),
      flag("figures", &O::figures, true, "figures/*.png and report.html (scripts/plot_run.py)"),
  };
  return t;
}

// Each section's header in its default file.
std::string_view section_header(std::string_view section) {
  if (section == "curiosity")
    return "Curious Dr. MISFA's settings: the code's defaults, one per key (an experiment picks "
           "this group with `defaults: {curiosity: default}` and names only what it must: "
           "max_samples, target_modules). Why each value is what it is: "
           "core/src/pipeline/README.md, \"Defaults and why\".";
  if (section == "skills")
    return "Skill (target option) construction: the code's defaults, one per key (`defaults: "
           "{skills: default}`). Why each value is what it is: core/src/pipeline/README.md, "
           "\"Skills\" and \"Defaults and why\".";
  if (section == "evaluation")
    return "Evaluation against the ground truth (after learning; never fed back): the code's "
           "defaults (`defaults: {evaluation: default}`; core/src/pipeline/README.md, "
           "\"Evaluation\").";
  return "What a run writes besides its summary: the code's defaults (`defaults: {output: "
         "default}`).";
}

// `text` as comment lines of at most kWidth characters, each starting with `first` (the first
// line) or `rest`.
constexpr std::size_t kWidth = 106;
std::string comment_lines(const std::string& text, const std::string& first,
                          const std::string& rest) {
  std::string out, line = first;
  std::size_t pos = 0;
  bool empty = true;
  while (pos < text.size()) {
    std::size_t end = text.find(' ', pos);
    if (end == std::string::npos) end = text.size();
    const std::string w = text.substr(pos, end - pos);
    pos = end + 1;
    if (!empty && line.size() + 1 + w.size() > kWidth) {
      out += line + "\n";
      line = rest;
      empty = true;
    }
    line += (empty ? "" : " ") + w;
    empty = false;
  }
  return out + line + "\n";
}

template <class S>
std::string table_yaml(const Table<S>& table, const S& s, std::string_view section, bool comments) {
  constexpr std::size_t kColumn = 22;  // where a key's comment starts (one space at least)
  std::string out;
  if (comments) out += comment_lines(std::string(section_header(section)), "# ", "# ");
  for (const auto& setting : table) {
    std::string line = setting.name + ": " + setting.value(s);
    if (comments && !setting.meaning.empty()) {
      line.resize(std::max(line.size(), kColumn), ' ');
      out += comment_lines(setting.meaning, line + " # ", std::string(kColumn + 1, ' ') + "# ");
    } else {
      out += line + "\n";
    }
  }
  return out;
}

std::string cell(std::string text) {
  std::string out;
  for (char ch : text) {
    if (ch == '|') out += '\\';
    out += ch;
  }
  return out;
}

template <class S>
std::string table_reference(const Table<S>& table) {
  const S defaults;
  std::string out =
      "| name | type | unit | default | allowed | meaning |\n"
      "| --- | --- | --- | --- | --- | --- |\n";
  for (const auto& setting : table)
    out += "| `" + setting.name + "` | " + setting.type + " | " + cell(setting.unit) + " | `" +
           setting.value(defaults) + "` | " + cell(setting.allowed) + " | " +
           cell(setting.meaning) + " |\n";
  return out;
}

// Calls `f(table, settings of that section in s)` for `section`.
template <class P, class F>
auto with_section(std::string_view section, P& s, F&& f) {
  if (section == "curiosity") return f(curiosity_table(), s.curiosity);
  if (section == "skills") return f(skills_table(), s.skills);
  if (section == "evaluation") return f(evaluation_table(), s.evaluation);
  if (section == "output") return f(output_table(), s.output);
  throw std::invalid_argument("no declared settings section '" + std::string(section) +
                              "' (curiosity, skills, evaluation, output)");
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
    read_table(curiosity_table(), r, c);
    if (c.min_samples > c.max_samples)
      r.fail("min_samples", "is " + std::to_string(c.min_samples) + ", more than max_samples (" +
                                std::to_string(c.max_samples) + "): no module could ever freeze");
    r.finish();
  }
  {
    ConfigReader r(root.find("skills"), "skills");
    auto& k = s.skills;
    read_table(skills_table(), r, k);
    if (k.hand_motion && !k.hand_state)
      r.fail("hand_motion",
             "needs skills.hand_state: true (the hand's motion is part of its state)");
    r.finish();
  }
  {
    ConfigReader r(root.find("evaluation"), "evaluation");
    read_table(evaluation_table(), r, s.evaluation);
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
    read_table(output_table(), r, s.output);
    r.finish();
  }
  return s;
}

CuriositySettings::CuriositySettings() {
  for (const auto& setting : curiosity_table()) setting.set_default(*this);
}
SkillSettings::SkillSettings() {
  for (const auto& setting : skills_table()) setting.set_default(*this);
}
EvaluationSettings::EvaluationSettings() {
  for (const auto& setting : evaluation_table()) setting.set_default(*this);
}
OutputSettings::OutputSettings() {
  for (const auto& setting : output_table()) setting.set_default(*this);
}

const std::vector<std::string>& declared_sections() {
  static const std::vector<std::string> s = {"curiosity", "skills", "evaluation", "output"};
  return s;
}

std::string settings_yaml(const PipelineSettings& s, std::string_view section, bool comments) {
  return with_section(section, s, [&](const auto& table, const auto& part) {
    return table_yaml(table, part, section, comments);
  });
}

std::string default_yaml(std::string_view section) {
  return settings_yaml(PipelineSettings{}, section, true);
}

std::string settings_reference(std::string_view section) {
  const PipelineSettings s;
  return with_section(section, s,
                      [](const auto& table, const auto&) { return table_reference(table); });
}

}  // namespace skillab::pipeline
