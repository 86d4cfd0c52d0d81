// The experiment run: Curious Dr. MISFA over the configured exploratory options, skills built on
// each frozen abstraction, evaluation against ground truth, and the run outputs.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include "skillab/clusterer.hpp"
#include "skillab/components.hpp"
#include "skillab/encoder.hpp"
#include "skillab/io.hpp"
#include "skillab/learner.hpp"
#include "skillab/pipeline/evaluation.hpp"
#include "skillab/pipeline/misfa.hpp"
#include "skillab/pipeline/report.hpp"
#include "skillab/pipeline/settings.hpp"
#include "skillab/pipeline/skill.hpp"
#include "skillab/pipeline/skill_options.hpp"
#include "skillab/pipeline/store.hpp"
#include "skillab/pipeline/world.hpp"
#include "skillab/renderer.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/run.hpp"
#include "skillab/simulator.hpp"

namespace fs = std::filesystem;

namespace skillab {

namespace {

using namespace skillab::pipeline;
using Clock = std::chrono::steady_clock;

void check_top_level(const ConfigNode& root) {
  ConfigReader top(root, "<top level>");
  config_seed(root);
  top.allow("seed");
  top.allow("plugin_paths");
  for (const auto& s : plugin_sections()) top.allow(s);
  for (const auto& s : pipeline_sections()) top.allow(s);
  top.finish();
}

// A module made from a stored abstraction, checked against this run's configuration.
Module module_from_store(Components& comps, const StoredAbstraction& st, const ImageSpec& spec,
                         const SourceLoc& where, int id) {
  const std::string enc_plugin = comps.plugin_name(PluginKind::Encoder);
  const std::string clu_plugin = comps.plugin_name(PluginKind::Clusterer);
  const std::string what = "abstractions.load: " + st.dir.string() + ": ";
  if (st.meta.encoder_plugin != enc_plugin)
    throw ConfigError(where, what + "made by encoder '" + st.meta.encoder_plugin +
                                 "', but this run uses encoder '" + enc_plugin + "'");
  if (st.meta.clusterer_plugin != clu_plugin)
    throw ConfigError(where, what + "made by clusterer '" + st.meta.clusterer_plugin +
                                 "', but this run uses clusterer '" + clu_plugin + "'");
  if (!(st.meta.image == spec))
    throw ConfigError(where, what + "made for images of " + std::to_string(st.meta.image.cameras) +
                                 " x " + std::to_string(st.meta.image.width) + " x " +
                                 std::to_string(st.meta.image.height) +
                                 ", but this run's renderer makes " + std::to_string(spec.cameras) +
                                 " x " + std::to_string(spec.width) + " x " +
                                 std::to_string(spec.height));
  if (st.meta.input_dim != spec.size())
    throw ConfigError(where, what + "input dimension " + std::to_string(st.meta.input_dim) +
                                 ", this run's observations have " + std::to_string(spec.size()));
  Module m;
  m.id = id;
  m.encoder = comps.make<Encoder>("loaded" + std::to_string(id));
  m.clusterer = comps.make<Clusterer>("loaded" + std::to_string(id));
  try {
    std::istringstream es(st.encoder_state);
    m.encoder->load(es);
    std::istringstream cs(st.clusterer_state);
    m.clusterer->load(cs);
  } catch (const std::exception& e) {
    throw ConfigError(where, what + "cannot be loaded under this run's configuration: " + e.what());
  }
  if (m.encoder->input_dim() != spec.size())
    throw ConfigError(where,
                      what + "the encoder expects " + std::to_string(m.encoder->input_dim()) +
                          " inputs, this run's observations have " + std::to_string(spec.size()));
  if (m.encoder->output_dim() != st.meta.output_dim)
    throw ConfigError(where,
                      what + "corrupted: the encoder's output dimension differs from its metadata");
  return m;
}

struct Loaded {
  std::vector<StoredAbstraction> abstractions;
  std::vector<Module> modules;
  std::vector<StoredSkill> skills;
  std::vector<int> skill_module;  // index into modules
};

Loaded load_abstractions(Components& comps, const PipelineSettings& s, const ImageSpec& spec) {
  Loaded out;
  for (std::size_t i = 0; i < s.load.paths.size(); ++i) {
    LoadedSet set = load_path(fs::path(s.load.paths[i]), s.load.locs[i]);
    const std::size_t base = out.modules.size();
    for (auto& a : set.abstractions) {
      out.modules.push_back(module_from_store(comps, a, spec, s.load.locs[i],
                                              static_cast<int>(out.modules.size()) + 1));
      out.abstractions.push_back(std::move(a));
    }
    for (auto& k : set.skills) {
      int idx = -1;
      for (std::size_t j = base; j < out.abstractions.size(); ++j)
        if (out.abstractions[j].meta.id == k.skill.abstraction) idx = static_cast<int>(j);
      if (idx < 0) continue;  // a skill whose abstraction is not in the set: ignored
      out.skill_module.push_back(idx);
      out.skills.push_back(std::move(k));
    }
  }
  return out;
}

// A CSV file written to a temporary name and renamed into place when complete.
class CsvFile {
 public:
  CsvFile() = default;
  void open(const fs::path& path, const std::string& header) {
    path_ = path;
    tmp_ = path.string() + ".partial";
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw std::runtime_error("cannot write " + tmp_.string());
    out_ << header << '\n';
  }
  bool is_open() const { return out_.is_open(); }
  std::string& buf() { return buf_; }
  void end_row() {
    buf_ += '\n';
    if (buf_.size() > (1 << 16)) flush();
  }
  void flush() {
    out_ << buf_;
    buf_.clear();
  }
  void commit() {
    if (!out_.is_open()) return;
    flush();
    out_.close();
    fs::rename(tmp_, path_);
  }

 private:
  fs::path path_, tmp_;
  std::ofstream out_;
  std::string buf_;
};

void append_num(std::string& s, double v) {
  char b[32];
  if (!std::isfinite(v)) {
    s += "nan";
    return;
  }
  std::snprintf(b, sizeof b, "%.6g", v);
  s += b;
}
void append_int(std::string& s, std::int64_t v) { s += std::to_string(v); }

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

// Bookkeeping of a frozen (or loaded) module.
struct FrozenInfo {
  Module module;
  AbstractionMeta meta;
  std::string encoder_state, clusterer_state;
  bool loaded = false;
  int option = -1;  // option index in this run, -1 if its option is not part of the run
  std::int64_t gated_windows = 0;
};

struct SkillInfo {
  Skill skill;
  int frozen = -1;  // index into frozen
  bool loaded = false;
  EpisodeStats stats, random_walk;
  int horizon = 0;
  bool evaluated = false;
};

struct AbstractionEval {
  LabelMatch match;  // on a fresh run of the abstraction's option
  int option = -1;
  std::int64_t samples = 0;
  bool evaluated = false;
  LabelMatch walk;  // on a fresh random walk (when the option is not one)
  bool walk_evaluated = false;
};

class Experiment {
 public:
  Experiment(const RunRequest& req)
      : req_(req),
        root_(req.config.root),
        settings_(read_settings(root_)),
        options_(settings_.options),
        seed_(config_seed(root_)),
        comps_(root_, seed_, default_cache_dir()),
        option_rng_(derive_seed(seed_, "pipeline/options")),
        agent_rng_(derive_seed(seed_, "pipeline/agent")),
        noise_rng_(derive_seed(seed_, "pipeline/noise")),
        eval_rng_(derive_seed(seed_, "pipeline/evaluation")) {}

  int run();

 private:
  void setup();
  void curiosity();
  void execute_window(const OptionSpec& opt);
  void freeze(int iteration);
  void build_skill_for(int frozen_index, int iteration);
  void evaluate();
  void write_outputs();
  std::string outcome() const;
  Module new_adaptive();
  void progress(bool final);
  std::vector<const Module*> frozen_ptrs() const {
    std::vector<const Module*> p;
    for (const auto& f : frozen_) p.push_back(&f.module);
    return p;
  }
  int option_index(const std::string& name) const {
    for (std::size_t i = 0; i < options_.size(); ++i)
      if (options_[i].name == name) return static_cast<int>(i);
    return -1;
  }
  // The skill a skill option is made from, when it exists.
  const SkillInfo* option_skill(const OptionSpec& o) const {
    return o.skill > 0 && o.skill <= static_cast<int>(skills_.size())
               ? &skills_[static_cast<std::size_t>(o.skill - 1)]
               : nullptr;
  }
  OptionExecution execution(const OptionSpec& o) const {
    const SkillInfo* k = option_skill(o);
    return OptionExecution(
        o, k ? &k->skill : nullptr,
        k ? frozen_[static_cast<std::size_t>(k->frozen)].module.encoder.get() : nullptr);
  }
  // Binds every skill_biased_explore option whose skill now exists to the skill's reward cell.
  void bind_skill_options() {
    for (auto& o : options_) {
      const SkillInfo* k = option_skill(o);
      if (o.bound || !k) continue;
      o = bind_option_to_skill(o, k->skill);
      spdlog::info("option '{}' is made from skill {}: it explores within {} of cell ({}, {})",
                   o.name, k->skill.id, o.radius, o.center.x, o.center.y);
    }
  }
  int first_moving_option() const {
    for (std::size_t i = 0; i < options_.size(); ++i)
      if (options_[i].kind != OptionKind::Noise) return static_cast<int>(i);
    return -1;
  }
  void log_sample(const char* phase, std::int64_t iteration, int option, GridCell cell, int action,
                  int module, bool trained, int gate, const Eigen::VectorXd* y, double xi,
                  double xi_s, const GroundTruth& gt);

  const RunRequest& req_;
  const ConfigNode& root_;
  PipelineSettings settings_;
  // The options as the run uses them: the configured ones, and skill_biased_explore options bound
  // to their skill's reward cell once it exists (bind_skill_options).
  std::vector<OptionSpec> options_;
  std::uint64_t seed_;
  Components comps_;
  Rng option_rng_, agent_rng_, noise_rng_, eval_rng_;
  Clock::time_point t0_ = Clock::now();
  Clock::time_point last_progress_{};

  std::shared_ptr<RoadmapBuilder> roadmap_builder_;
  Roadmap roadmap_;
  std::unique_ptr<World> world_;
  std::shared_ptr<Learner> learner_;
  ImageSpec spec_;
  int cols_ = 10, rows_ = 5;
  std::string encoder_plugin_, clusterer_plugin_;

  std::vector<FrozenInfo> frozen_;
  std::vector<SkillInfo> skills_;
  std::vector<AbstractionEval> evals_;
  Module adaptive_;
  int next_module_id_ = 1;
  int new_modules_ = 0;
  int restarts_ = 0;
  std::vector<std::deque<Transition>> logs_;  // per option: the latest trained transitions
  std::deque<int> recent_option_;  // option of each of the adaptive module's recent outputs

  // The window of the current iteration (only what the window needs is kept).
  std::vector<Eigen::VectorXf> window_;
  struct StepRecord {
    GridCell from, to;
    bool hand_from = false, hand_to = false;    // the robot's hand command before and after
    bool moved_from = false, moved_to = false;  // moved since the hand closed, before and after
    int action = -1;                            // -1: no action (noise)
    GroundTruth gt;
  };
  std::vector<StepRecord> records_;
  bool window_continuous_ = false;  // the window's first step follows the previous one in the world
  int last_trained_option_ = -1;
  std::int64_t last_trained_step_ = -2;
  Eigen::VectorXd last_trained_y_;
  GridCell last_trained_cell_{};

  std::int64_t samples_ = 0;         // curiosity samples
  std::int64_t skill_samples_ = 0;   // samples for skill models
  std::int64_t eval_samples_ = 0;    // evaluation steps
  std::int64_t approach_steps_ = 0;  // unobserved moves of biased options
  std::int64_t iterations_ = 0;
  double epsilon_ = 1.0;
  std::vector<std::int64_t> chosen_, chosen_after_first_, gated_count_;
  std::vector<double> stream_error_;  // per option: mean error of its latest trained window
  // per option: mean errors of its latest trained windows under the current adaptive module
  std::vector<std::deque<double>> window_errors_;
  std::int64_t iterations_after_first_ = 0;
  double curiosity_seconds_ = 0.0;

  CsvFile metrics_, samples_csv_;
};

Module Experiment::new_adaptive() {
  Module m;
  m.id = next_module_id_;
  m.encoder = comps_.make<Encoder>("module" + std::to_string(m.id));
  m.clusterer = comps_.make<Clusterer>("module" + std::to_string(m.id));
  m.encoder->initialize(spec_.size());
  m.clusterer->initialize(m.encoder->output_dim());
  m.trained_per_option.assign(options_.size(), 0);
  recent_option_.clear();
  window_errors_.assign(options_.size(), {});
  return m;
}

void Experiment::setup() {
  auto sim = comps_.make<Simulator>("main");
  auto ren = comps_.make<Renderer>("main");
  roadmap_builder_ = comps_.make<RoadmapBuilder>("main");
  learner_ = comps_.make<Learner>("main");
  spec_ = ren->spec();
  encoder_plugin_ = comps_.plugin_name(PluginKind::Encoder);
  clusterer_plugin_ = comps_.plugin_name(PluginKind::Clusterer);

  Loaded loaded = load_abstractions(comps_, settings_, spec_);

  const auto tr = Clock::now();
  roadmap_ = roadmap_builder_->build(sim->kinematics(), comps_.cache_dir());
  spdlog::info("roadmap: {} x {} nodes{} ({:.1f} s)", roadmap_.cols, roadmap_.rows,
               roadmap_.from_cache ? " from the cache" : "",
               std::chrono::duration<double>(Clock::now() - tr).count());
  if (roadmap_.cols < 1 || roadmap_.rows < 1) throw std::runtime_error("the roadmap has no nodes");
  cols_ = roadmap_.cols;
  rows_ = roadmap_.rows;
  sim->set_roadmap(roadmap_);
  world_ = std::make_unique<World>(sim, ren, cols_, rows_);
  for (const auto& o : options_) {
    if (o.kind == OptionKind::BiasedExplore && o.bound) {
      const auto m = option_cells(o, cols_, rows_);
      if (std::none_of(m.begin(), m.end(), [](char c) { return c != 0; }))
        throw ConfigError("option '" + o.name + "': no cell of its region lies on the " +
                          std::to_string(cols_) + " x " + std::to_string(rows_) + " grid");
    }
  }

  for (std::size_t i = 0; i < loaded.modules.size(); ++i) {
    FrozenInfo f;
    f.module = std::move(loaded.modules[i]);
    f.meta = loaded.abstractions[i].meta;
    f.meta.id = f.module.id;
    f.encoder_state = loaded.abstractions[i].encoder_state;
    f.clusterer_state = loaded.abstractions[i].clusterer_state;
    f.loaded = true;
    f.option = option_index(f.meta.option);
    spdlog::info("loaded abstraction {} (option '{}') from {}", f.module.id, f.meta.option,
                 f.meta.source);
    frozen_.push_back(std::move(f));
    next_module_id_ = std::max(next_module_id_, frozen_.back().module.id + 1);
  }
  for (std::size_t i = 0; i < loaded.skills.size(); ++i) {
    SkillInfo k;
    k.skill = loaded.skills[i].skill;
    k.frozen = loaded.skill_module[i];
    k.skill.abstraction = frozen_[static_cast<std::size_t>(k.frozen)].module.id;
    k.skill.id = static_cast<int>(skills_.size()) + 1;
    k.loaded = true;
    if (k.skill.space.cols != cols_ || k.skill.space.rows != rows_)
      throw ConfigError(settings_.load.locs.empty() ? SourceLoc{} : settings_.load.locs[0],
                        "abstractions.load: skill " + loaded.skills[i].dir.string() +
                            " was made for a " + std::to_string(k.skill.space.cols) + " x " +
                            std::to_string(k.skill.space.rows) + " grid, this run's roadmap is " +
                            std::to_string(cols_) + " x " + std::to_string(rows_));
    skills_.push_back(std::move(k));
  }

  const fs::path& out = req_.out_dir;
  metrics_.open(
      out / "metrics.csv",
      "iteration,option,option_name,action,gated,gate_error,xi,xi_smoothed,reward,epsilon,"
      "modules,samples");
  if (settings_.output.samples_csv) {
    std::string h = "step,phase,iteration,option,cell_x,cell_y,action,module,trained,gate";
    for (int j = 0; j < 3; ++j) h += ",y" + std::to_string(j);
    h += ",xi,xi_smoothed";
    for (auto n : kLabelNames) {
      h += ',';
      h += n;
    }
    samples_csv_.open(out / "samples.csv", h);
  }
}

void Experiment::log_sample(const char* phase, std::int64_t iteration, int option, GridCell cell,
                            int action, int module, bool trained, int gate,
                            const Eigen::VectorXd* y, double xi, double xi_s,
                            const GroundTruth& gt) {
  if (!samples_csv_.is_open()) return;
  std::string& s = samples_csv_.buf();
  append_int(s, samples_ + skill_samples_);
  s += ',';
  s += phase;
  s += ',';
  append_int(s, iteration);
  s += ',';
  s += csv_field(options_[static_cast<std::size_t>(option)].name);
  s += ',';
  append_int(s, cell.x);
  s += ',';
  append_int(s, cell.y);
  s += ',';
  s += action < 0 ? std::string("none") : std::string(action_name(static_cast<Action>(action)));
  s += ',';
  append_int(s, module);
  s += trained ? ",1," : ",0,";
  append_int(s, gate);
  for (int j = 0; j < 3; ++j) {
    s += ',';
    if (y && j < y->size()) append_num(s, (*y)(j));
  }
  s += ',';
  append_num(s, xi);
  s += ',';
  append_num(s, xi_s);
  for (std::size_t l = 0; l < kLabelNames.size(); ++l) s += label_value(gt, l) ? ",1" : ",0";
  samples_csv_.end_row();
}

void Experiment::execute_window(const OptionSpec& opt) {
  const int tau = opt.timeout;
  window_.resize(static_cast<std::size_t>(tau));
  records_.resize(static_cast<std::size_t>(tau));
  window_continuous_ = true;
  const int walked = approach(*world_, opt, option_rng_);
  approach_steps_ += walked;
  if (walked > 0) window_continuous_ = false;
  OptionExecution exec = execution(opt);
  if (opt.kind != OptionKind::Noise) exec.begin(*world_);
  for (int t = 0; t < tau; ++t) {
    StepRecord& r = records_[static_cast<std::size_t>(t)];
    r.from = world_->cell();
    r.hand_from = world_->hand().closed;
    r.moved_from = world_->hand().moved;
    if (window_[static_cast<std::size_t>(t)].size() != spec_.size())
      window_[static_cast<std::size_t>(t)].resize(spec_.size());
    if (opt.kind == OptionKind::Noise) {
      r.action = -1;
      fill_noise(window_[static_cast<std::size_t>(t)], noise_rng_);
    } else {
      const Action a = exec.next(*world_, option_rng_);
      world_->step(a);
      r.action = static_cast<int>(a);
      window_[static_cast<std::size_t>(t)] = world_->observe();
      exec.after_step(*world_);
    }
    r.to = world_->cell();
    r.hand_to = world_->hand().closed;
    r.moved_to = world_->hand().moved;
    r.gt = world_->truth();
  }
}

void Experiment::curiosity() {
  const auto& opts = options_;
  const auto& cs = settings_.curiosity;
  const FreezeRule rule{cs.delta,        cs.min_samples,   cs.min_share, cs.min_separation,
                        cs.min_contrast, cs.max_flip_rate, cs.levels};
  chosen_.assign(opts.size(), 0);
  chosen_after_first_.assign(opts.size(), 0);
  gated_count_.assign(opts.size(), 0);
  stream_error_.assign(opts.size(), NAN);
  logs_.assign(opts.size(), {});

  // Internal states: the options available now (after_modules ≤ |Φ|), in config order, without
  // the options assigned to a frozen module (with assign_options: their stream is encoded).
  auto assigned = [&](int i) {
    return cs.assign_options && std::any_of(frozen_.begin(), frozen_.end(),
                                            [&](const FrozenInfo& f) { return f.option == i; });
  };
  // A skill's option joins once its skill exists.
  auto wanted = [&] {
    bind_skill_options();
    std::vector<int> w;
    for (std::size_t i = 0; i < opts.size(); ++i)
      if (opts[i].after_modules <= static_cast<int>(frozen_.size()) &&
          (opts[i].skill == 0 || option_skill(opts[i])) && !assigned(static_cast<int>(i)))
        w.push_back(static_cast<int>(i));
    return w;
  };
  std::vector<int> active = wanted();
  for (std::size_t i = 0; i < opts.size(); ++i)
    if (assigned(static_cast<int>(i)))
      spdlog::info("option '{}' is assigned to a loaded abstraction: it is not explored",
                   opts[i].name);
  for (int i : active)
    spdlog::info("option '{}' joins the internal state set",
                 opts[static_cast<std::size_t>(i)].name);
  if (active.empty()) {
    spdlog::warn(
        "every option is assigned to a loaded abstraction: curiosity has nothing to explore "
        "(curiosity.assign_options: false explores them again)");
    return;
  }
  auto agent = std::make_unique<InternalAgent>(static_cast<int>(active.size()), cs.eta, cs.gamma);
  agent->solve(*learner_);
  // After a freeze: options that became available join (R^I kept); an option that was assigned
  // leaves, and then the internal agent starts over on the remaining states. Returns false when
  // no option is left.
  auto update_active = [&](int& state, int& prev_state, int& last_action) {
    const std::vector<int> w = wanted();
    const bool removed = std::any_of(active.begin(), active.end(), [&](int i) {
      return std::find(w.begin(), w.end(), i) == w.end();
    });
    for (int i : w)
      if (std::find(active.begin(), active.end(), i) == active.end())
        spdlog::info("option '{}' joins the internal state set",
                     opts[static_cast<std::size_t>(i)].name);
    for (int i : active)
      if (std::find(w.begin(), w.end(), i) == w.end())
        spdlog::info("option '{}' is assigned to module {}: it leaves the internal state set",
                     opts[static_cast<std::size_t>(i)].name, frozen_.back().module.id);
    if (w.empty()) return false;
    if (removed) {
      const int cur = active[static_cast<std::size_t>(state)];
      active = w;
      agent = std::make_unique<InternalAgent>(static_cast<int>(active.size()), cs.eta, cs.gamma);
      const auto it = std::find(active.begin(), active.end(), cur);
      state = it != active.end() ? static_cast<int>(it - active.begin())
                                 : static_cast<int>(agent_rng_.below(active.size()));
      prev_state = state;
      last_action = kStay;
    } else {
      for (int i : w)
        if (std::find(active.begin(), active.end(), i) == active.end()) {
          active.push_back(i);  // appended: the agent's existing state indices stay valid
          agent->add_state();
        }
    }
    agent->solve(*learner_);
    return true;
  };

  GridCell start = cs.start.value_or(
      GridCell{static_cast<int>(option_rng_.below(static_cast<std::uint64_t>(cols_))),
               static_cast<int>(option_rng_.below(static_cast<std::uint64_t>(rows_)))});
  if (!world_->contains(start))
    throw ConfigError("curiosity.start: cell (" + std::to_string(start.x) + ", " +
                      std::to_string(start.y) + ") is off the " + std::to_string(cols_) + " x " +
                      std::to_string(rows_) + " grid");
  world_->reset(start);
  adaptive_ = new_adaptive();
  epsilon_ = cs.epsilon;

  int state = static_cast<int>(agent_rng_.below(active.size()));
  int prev_state = state, last_action = kStay;
  int stop_countdown = -1;
  std::vector<std::vector<Eigen::VectorXd>> gate_outputs;
  const auto tc = Clock::now();

  for (std::int64_t it = 0;; ++it) {
    const int oi = active[static_cast<std::size_t>(state)];
    const OptionSpec& opt = opts[static_cast<std::size_t>(oi)];
    const std::int64_t first_step = samples_;
    execute_window(opt);
    ++chosen_[static_cast<std::size_t>(oi)];
    if (new_modules_ > 0 || !frozen_.empty()) {
      ++chosen_after_first_[static_cast<std::size_t>(oi)];
      ++iterations_after_first_;
    }

    const GateResult g = gate_window(frozen_ptrs(), window_, cs.gate_delta, &gate_outputs);
    double reward = 0.0;
    // Logged whether or not it gates: it shows how close a stream came to the gate.
    const double gate_error = g.lowest_error;
    if (g.module >= 0) {
      ++frozen_[static_cast<std::size_t>(g.module)].gated_windows;
      ++gated_count_[static_cast<std::size_t>(oi)];
      for (std::size_t t = 0; t < window_.size(); ++t) {
        const auto& r = records_[t];
        log_sample("curiosity", it, oi, r.to, r.action,
                   frozen_[static_cast<std::size_t>(g.module)].module.id, false,
                   frozen_[static_cast<std::size_t>(g.module)].module.id,
                   &gate_outputs[static_cast<std::size_t>(g.module)][t], NAN, NAN, r.gt);
        ++samples_;
      }
    } else {
      // The time difference is taken across a switch of option (a switch is a fast change, so
      // "which stream" cannot become the slowest feature), but not across a gap (gated windows, an
      // approach).
      const bool continues = window_continuous_ && last_trained_step_ == first_step - 1;
      const bool same_stream = continues && last_trained_option_ == oi;
      TrainResult tr =
          train_window(adaptive_, window_, continues, cs.error_smoothing, cs.structure_window);
      reward = tr.reward;
      // The window's mean estimation error, for the rewards measured on the option's own stream.
      double error_sum = 0.0;
      for (const auto& st : tr.steps) error_sum += st.error;
      const double window_error =
          tr.steps.empty() ? 0.0 : error_sum / static_cast<double>(tr.steps.size());
      if (cs.stream_reward) {
        // Progress on this option's own stream: its previous trained window's mean estimation
        // error minus this window's (0 on its first window).
        double& prev = stream_error_[static_cast<std::size_t>(oi)];
        reward = std::isfinite(prev) ? prev - window_error : 0.0;
        prev = window_error;
      }
      if (cs.progress_reward) {
        auto& h = window_errors_[static_cast<std::size_t>(oi)];
        h.push_back(window_error);
        while (h.size() > 2 * static_cast<std::size_t>(cs.progress_windows)) h.pop_front();
        reward = absolute_progress(h, cs.progress_windows);
      }
      adaptive_.trained_per_option[static_cast<std::size_t>(oi)] +=
          static_cast<std::int64_t>(window_.size());
      auto& log = logs_[static_cast<std::size_t>(oi)];
      for (std::size_t t = 0; t < window_.size(); ++t) {
        const auto& r = records_[t];
        recent_option_.push_back(oi);
        while (static_cast<int>(recent_option_.size()) > cs.structure_window)
          recent_option_.pop_front();
        if (opt.kind != OptionKind::Noise && settings_.skills.logged_samples > 0) {
          const bool has_prev = t > 0 || same_stream;
          if (has_prev) {
            Transition tn;
            tn.from = r.from;
            tn.action = static_cast<Action>(r.action);
            tn.to = r.to;
            tn.hand_from = r.hand_from;
            tn.hand_to = r.hand_to;
            tn.moved_from = r.moved_from;
            tn.moved_to = r.moved_to;
            tn.y_from = t > 0 ? tr.outputs[t - 1] : last_trained_y_;
            tn.y_to = tr.outputs[t];
            tn.chained = !log.empty() && log.back().to == tn.from && t > 0;
            if (t == 0 && same_stream && !log.empty()) tn.chained = true;
            log.push_back(std::move(tn));
            while (static_cast<int>(log.size()) > settings_.skills.logged_samples) log.pop_front();
          }
        }
        log_sample("curiosity", it, oi, r.to, r.action, adaptive_.id, true, -1, &tr.outputs[t],
                   tr.steps[t].total_error, tr.smoothed[t], r.gt);
        ++samples_;
      }
      last_trained_option_ = oi;
      last_trained_step_ = samples_ - 1;
      last_trained_y_ = tr.outputs.back();
      agent->update_reward(prev_state, last_action, state, reward);
    }
    if (g.module >= 0) agent->update_reward(prev_state, last_action, state, 0.0);
    ++iterations_;

    // Metrics row.
    {
      std::string& s = metrics_.buf();
      append_int(s, it);
      s += ',';
      append_int(s, oi);
      s += ',' + csv_field(opt.name) + ',';
      s += last_action == kStay ? "stay" : "switch";
      s += ',';
      append_int(s, g.module >= 0 ? frozen_[static_cast<std::size_t>(g.module)].module.id : 0);
      s += ',';
      append_num(s, gate_error);
      s += ',';
      append_num(s, adaptive_.clusterer->total_error());
      s += ',';
      append_num(s, adaptive_.smoothed_started ? adaptive_.smoothed_error : NAN);
      s += ',';
      append_num(s, reward);
      s += ',';
      append_num(s, epsilon_);
      s += ',';
      append_int(s, static_cast<std::int64_t>(frozen_.size()));
      s += ',';
      append_int(s, samples_);
      metrics_.end_row();
    }

    // Freezing.
    if (g.module < 0 && stop_countdown < 0) {
      FreezeCheck fc = may_freeze(adaptive_, rule);
      if (fc.ok && !recent_option_.empty()) {
        std::vector<std::int64_t> cnt(opts.size(), 0);
        for (int o : recent_option_) ++cnt[static_cast<std::size_t>(o)];
        const double top = static_cast<double>(*std::max_element(cnt.begin(), cnt.end())) /
                           static_cast<double>(recent_option_.size());
        if (top < cs.min_option_share)
          fc.ok = false;  // a mix of streams: not one option's abstraction
        // The same two main clusters must also be the two main clusters of that option's own
        // outputs, each holding min_share of them: on a mix of a featureless stream (noise) and
        // another, the slowest feature is "which stream", whose two levels are the two streams
        // (each visit lasts a whole window, so it is slow).
        const int top_option =
            static_cast<int>(std::max_element(cnt.begin(), cnt.end()) - cnt.begin());
        if (fc.ok && recent_option_.size() == adaptive_.recent.size()) {
          std::deque<Eigen::VectorXd> own;
          for (std::size_t t = 0; t < recent_option_.size(); ++t)
            if (recent_option_[t] == top_option) own.push_back(adaptive_.recent[t]);
          FreezeCheck oc;
          if (cs.levels == LevelSource::Clusters) {
            oc = two_cluster_structure(*adaptive_.clusterer, own);
          } else {
            Eigen::VectorXd low, high;
            feature_levels(adaptive_, cs.levels, low, high);
            oc = level_structure(own, low, high);
          }
          if (!oc.ok || oc.low != fc.low || oc.high != fc.high ||
              std::min(oc.low_share, oc.high_share) < cs.min_share ||
              oc.flip_rate > cs.max_flip_rate)
            fc.ok = false;  // one level per stream: a stream-identity feature
        }
      }
      if (fc.ok) {
        freeze(static_cast<int>(it));
        epsilon_ = cs.epsilon;
        const bool left = update_active(state, prev_state, last_action);
        if (cs.target_modules > 0 && new_modules_ >= cs.target_modules)
          stop_countdown = cs.extra_iterations;
        if (!left) {
          spdlog::info("every option's stream is encoded: curiosity stops");
          break;
        }
      }
    }
    if (g.module < 0 && stop_countdown < 0 && cs.restart_samples > 0 &&
        adaptive_.trained >= cs.restart_samples && adaptive_.id == next_module_id_) {
      spdlog::info(
          "module {} trained on {} samples without freezing (smoothed error {:.3f}): replaced by a "
          "new one",
          adaptive_.id, adaptive_.trained, adaptive_.smoothed_error);
      ++restarts_;
      adaptive_ = new_adaptive();
      last_trained_option_ = -1;
      last_trained_step_ = -2;
    }
    if (req_.progress) progress(false);
    if (samples_ >= cs.max_samples) {
      if (cs.target_modules > 0 && new_modules_ < cs.target_modules)
        spdlog::warn("stopped at max_samples ({}) with {} of {} new modules frozen", cs.max_samples,
                     new_modules_, cs.target_modules);
      break;
    }
    if (stop_countdown == 0) break;
    if (stop_countdown > 0) --stop_countdown;

    // The internal policy and the next option.
    agent->solve(*learner_);
    const int action = agent->choose(state, epsilon_, agent_rng_);
    const int next = agent->next_state(state, action, agent_rng_);
    epsilon_ *= cs.epsilon_decay;
    prev_state = state;
    last_action = action;
    state = next;
  }
  curiosity_seconds_ = std::chrono::duration<double>(Clock::now() - tc).count();
  if (req_.progress) progress(true);
  spdlog::info("curiosity: {} iterations, {} samples, {} new modules, {:.1f} s", iterations_,
               samples_, new_modules_, curiosity_seconds_);
}

void Experiment::freeze(int iteration) {
  const auto& cs = settings_.curiosity;
  FrozenInfo f;
  f.module = std::move(adaptive_);
  // The option it encoded: the one that gave most of its recent training samples.
  std::vector<std::int64_t> cnt(options_.size(), 0);
  for (int o : recent_option_) ++cnt[static_cast<std::size_t>(o)];
  f.option = static_cast<int>(std::max_element(cnt.begin(), cnt.end()) - cnt.begin());
  Eigen::VectorXd low, high;
  const FreezeCheck fc = feature_levels(f.module, cs.levels, low, high);
  const auto centers = f.module.clusterer->centers();
  Quantizer q;
  q.kind =
      settings_.skills.quantizer == "sign" ? Quantizer::Kind::Sign : Quantizer::Kind::Threshold;
  if (fc.ok) {
    q.low = low;
    q.high = high;
    if (settings_.skills.quantizer == "means") refine_two_means(f.module.recent, q.low, q.high);
    q.hysteresis = settings_.skills.hysteresis;
  }
  AbstractionMeta& m = f.meta;
  m.id = f.module.id;
  m.option = options_[static_cast<std::size_t>(f.option)].name;
  m.encoder_plugin = encoder_plugin_;
  m.clusterer_plugin = clusterer_plugin_;
  m.input_dim = spec_.size();
  m.output_dim = f.module.encoder->output_dim();
  m.image = spec_;
  m.quantizer = q;
  m.centers = centers;
  m.samples_until_frozen = samples_;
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
      m.id, samples_, iteration, m.option, m.trained_samples, m.smoothed_error, cs.delta,
      100 * fc.low_share, 100 * fc.high_share, fc.separation, fc.contrast, fc.flip_rate);
  save_abstraction(req_.out_dir / "abstractions" / ("abstraction_" + std::to_string(m.id)), m,
                   f.encoder_state, f.clusterer_state);
  frozen_.push_back(std::move(f));
  ++new_modules_;
  ++next_module_id_;
  if (settings_.skills.build) build_skill_for(static_cast<int>(frozen_.size()) - 1, iteration);
  adaptive_ = new_adaptive();
  last_trained_option_ = -1;
}

void Experiment::build_skill_for(int fi, int iteration) {
  FrozenInfo& f = frozen_[static_cast<std::size_t>(fi)];
  const OptionSpec& opt = options_[static_cast<std::size_t>(f.option)];
  if (opt.kind == OptionKind::Noise) {
    spdlog::warn("module {} encodes the noise stream '{}': no skill is built", f.module.id,
                 opt.name);
    return;
  }
  SkillModel model(AugmentedSpace{cols_, rows_,
                                  !settings_.skills.hand_state   ? 1
                                  : settings_.skills.hand_motion ? 3
                                                                 : 2},
                   f.meta.quantizer,
                   settings_.skills.reward == "raw"         ? SkillReward::Raw
                   : settings_.skills.reward == "quantized" ? SkillReward::Quantized
                                                            : SkillReward::Change,
                   settings_.skills.persistence);
  model.set_reward_prior(settings_.skills.reward_prior);
  std::int64_t logged = 0;
  for (const auto& t : logs_[static_cast<std::size_t>(f.option)]) {
    model.add(t);
    ++logged;
  }
  logs_[static_cast<std::size_t>(f.option)].clear();
  // Further samples of the option under the frozen abstraction.
  const int n = settings_.skills.extra_samples;
  Eigen::VectorXd y_prev;
  GridCell prev{};
  bool have_prev = false;
  int done = 0;
  while (done < n) {
    const int walked = approach(*world_, opt, option_rng_);
    approach_steps_ += walked;
    if (walked > 0) have_prev = false;
    bool chained_next = have_prev;
    if (!have_prev) {
      prev = world_->cell();
      y_prev = f.module.encoder->encode(world_->observe());
      have_prev = true;
    }
    OptionExecution exec = execution(opt);
    exec.begin(*world_);
    for (int t = 0; t < opt.timeout && done < n; ++t, ++done) {
      const Action a = exec.next(*world_, option_rng_);
      const bool hand_from = world_->hand().closed;
      const bool moved_from = world_->hand().moved;
      world_->step(a);
      Eigen::VectorXd y = f.module.encoder->encode(world_->observe());
      exec.after_step(*world_);
      Transition tn{prev, a, world_->cell(), y_prev, y, t > 0 || chained_next};
      tn.hand_from = hand_from;
      tn.hand_to = world_->hand().closed;
      tn.moved_from = moved_from;
      tn.moved_to = world_->hand().moved;
      model.add(tn);
      log_sample("skill", iteration, f.option, tn.to, static_cast<int>(a), f.module.id, false,
                 f.module.id, &y, NAN, NAN, world_->truth());
      ++skill_samples_;
      prev = tn.to;
      y_prev = std::move(y);
    }
  }
  model.finish();
  SkillInfo k;
  k.skill = build_skill(model, *learner_, settings_.skills.gamma, option_cells(opt, cols_, rows_),
                        settings_.skills.timeout, settings_.skills.terminal);
  k.skill.id = static_cast<int>(skills_.size()) + 1;
  k.skill.abstraction = f.module.id;
  k.skill.option = opt.name;
  k.frozen = fi;
  spdlog::info("built skill {} on abstraction {}: {} model samples ({} logged, {} new)", k.skill.id,
               f.module.id, model.samples(), logged, n);
  save_skill(req_.out_dir / "skills" / ("skill_" + std::to_string(k.skill.id)), k.skill, f.meta,
             f.encoder_state, f.clusterer_state);
  skills_.push_back(std::move(k));
}

// One scored exploration run of an abstraction: `samples` steps of `opt` in a fresh `world` from a
// random cell with the hand open, the feature state against every label.
struct ScoredRun {
  LabelMatch match;
  std::string csv;
};

void Experiment::evaluate() {
  const auto& ev = settings_.evaluation;
  evals_.assign(frozen_.size(), {});
  if (!ev.enabled || frozen_.empty()) return;
  World eval(comps_.make<Simulator>("evaluation"), comps_.make<Renderer>("evaluation"), cols_,
             rows_);
  eval.simulator().set_roadmap(roadmap_);
  const int cells = cols_ * rows_;
  auto random_cell = [&](const std::vector<char>& mask) {
    std::vector<int> idx;
    for (std::size_t i = 0; i < mask.size(); ++i)
      if (mask[i]) idx.push_back(static_cast<int>(i));
    const int k = idx[eval_rng_.below(idx.size())];
    return GridCell{k % cols_, k / cols_};
  };
  // The random walk the abstractions are also scored on: the run's first random-walk option, or
  // the six actions uniformly with the paper's τ.
  OptionSpec walk;
  walk.name = "random_walk";
  for (const auto& o : options_)
    if (is_random_walk(o)) {
      walk = o;
      break;
    }

  auto score = [&](const FrozenInfo& f, const OptionSpec& opt) {
    ScoredRun out;
    std::vector<EvalStep> steps;
    steps.reserve(static_cast<std::size_t>(ev.samples));
    std::string& csv = out.csv;
    csv = "step,cell_x,cell_y,hand_command,action,y0,feature_state";
    for (auto n : kLabelNames) {
      csv += ',';
      csv += n;
    }
    csv += '\n';
    eval.reset(random_cell(std::vector<char>(static_cast<std::size_t>(cells), 1)));
    int t_in_exec = 0;
    int eval_fs = -1;
    OptionExecution exec = execution(opt);
    for (int t = 0; t < ev.samples; ++t) {
      if (t_in_exec == 0) {
        if (approach(eval, opt, eval_rng_) > 0) eval_fs = -1;
        exec.begin(eval);
      }
      t_in_exec = (t_in_exec + 1) % opt.timeout;
      const Action a = exec.next(eval, eval_rng_);
      eval.step(a);
      const Eigen::VectorXd y = f.module.encoder->encode(eval.observe());
      exec.after_step(eval);
      const GroundTruth gt = eval.truth();
      EvalStep s;
      s.feature_state = f.meta.quantizer.state(y, eval_fs);
      eval_fs = s.feature_state;
      s.cell = gt.hand.y * cols_ + gt.hand.x;
      s.hand_closed = eval.hand().closed;
      for (std::size_t l = 0; l < kLabelNames.size(); ++l) s.labels[l] = label_value(gt, l);
      steps.push_back(s);
      append_int(csv, t);
      csv += ',';
      append_int(csv, gt.hand.x);
      csv += ',';
      append_int(csv, gt.hand.y);
      csv += s.hand_closed ? ",closed," : ",open,";
      csv += action_name(a);
      csv += ',';
      append_num(csv, y.size() ? y(0) : NAN);
      csv += ',';
      append_int(csv, s.feature_state);
      for (std::size_t l = 0; l < kLabelNames.size(); ++l) csv += s.labels[l] ? ",1" : ",0";
      csv += '\n';
      ++eval_samples_;
    }
    out.match = match_label(steps, cells, ev.min_minority);
    return out;
  };

  for (std::size_t fi = 0; fi < frozen_.size(); ++fi) {
    FrozenInfo& f = frozen_[fi];
    AbstractionEval& e = evals_[fi];
    e.option =
        f.option >= 0 && options_[static_cast<std::size_t>(f.option)].kind != OptionKind::Noise
            ? f.option
            : first_moving_option();
    if (e.option < 0) continue;
    const OptionSpec& opt = options_[static_cast<std::size_t>(e.option)];
    const fs::path dir =
        req_.out_dir / "abstractions" / ("abstraction_" + std::to_string(f.module.id));
    ScoredRun run = score(f, opt);
    e.match = std::move(run.match);
    e.samples = ev.samples;
    e.evaluated = true;
    write_file_atomic(dir / "evaluation.csv", run.csv);
    spdlog::info(
        "abstraction {}: encodes '{}' with agreement {:.3f} (chance {:.3f}, pose-only {:.3f}, "
        "pose and hand {:.3f}) on {} samples of '{}'",
        f.module.id, e.match.name(), e.match.score.agreement, e.match.score.chance,
        e.match.score.pose_only, e.match.score.pose_hand, ev.samples, opt.name);
    if (ev.random_walk && !is_random_walk(opt)) {
      ScoredRun w = score(f, walk);
      e.walk = std::move(w.match);
      e.walk_evaluated = true;
      write_file_atomic(dir / "evaluation_random_walk.csv", w.csv);
      if (e.match.label >= 0) {
        const LabelScore& ws = e.walk.all[static_cast<std::size_t>(e.match.label)];
        spdlog::info(
            "abstraction {} on the random walk: '{}' agreement {:.3f} (chance {:.3f}, pose-only "
            "{:.3f}, pose and hand {:.3f})",
            f.module.id, e.match.name(), ws.agreement, ws.chance, ws.pose_only, ws.pose_hand);
      }
    }
  }

  for (auto& k : skills_) {
    const FrozenInfo& f = frozen_[static_cast<std::size_t>(k.frozen)];
    const AbstractionEval& e = evals_[static_cast<std::size_t>(k.frozen)];
    const int label = e.match.label;
    const int horizon = ev.horizon > 0 ? ev.horizon : k.skill.timeout;
    k.horizon = horizon;
    std::vector<char> init_cells(static_cast<std::size_t>(cells), 0);
    for (int s = 0; s < k.skill.space.states(); ++s)
      if (k.skill.initiation[static_cast<std::size_t>(s)]) {
        const GridCell c = k.skill.space.cell(s);
        init_cells[static_cast<std::size_t>(c.y * cols_ + c.x)] = 1;
      }
    if (std::none_of(init_cells.begin(), init_cells.end(), [](char c) { return c != 0; }))
      std::fill(init_cells.begin(), init_cells.end(), 1);
    // Initiation states: a cell of the initiation set and the hand open or closed, both drawn.
    struct Start {
      GridCell cell;
      bool hand_closed = false;
    };
    std::vector<Start> starts;
    for (int i = 0; i < ev.episodes; ++i) {
      const GridCell c = random_cell(init_cells);
      starts.push_back({c, eval_rng_.below(2) == 1});
    }
    // The event: the matched label changes from its value at the start (or, when no label matched,
    // the feature state changes).
    auto episode = [&](const Start& start, bool use_skill, int& steps_to_event) {
      eval.reset(start.cell, start.hand_closed);
      Eigen::VectorXd y = f.module.encoder->encode(eval.observe());
      FeatureTracker tracker(k.skill.quantizer, k.skill.persistence);
      const int fs0 = tracker.reset(y);
      const bool l0 = label >= 0 && label_value(eval.truth(), static_cast<std::size_t>(label));
      int fs = fs0;
      const bool debug = use_skill && spdlog::should_log(spdlog::level::debug);
      std::string trace = debug ? fmt::format(" y(0)={:.3f}", y.size() ? y(0) : NAN) : "";
      for (int t = 1; t <= horizon; ++t) {
        const Action a = use_skill
                             ? k.skill.act(eval.cell(), eval.hand().closed, fs, eval.hand().moved)
                             : static_cast<Action>(eval_rng_.below(kNumActions));
        if (debug)
          trace += fmt::format(" ({},{}){}f{}{}", eval.cell().x, eval.cell().y,
                               eval.hand().closed ? "c" : "o", fs, action_name(a).substr(0, 2));
        eval.step(a);
        ++eval_samples_;
        y = f.module.encoder->encode(eval.observe());
        fs = tracker.update(y);
        const bool event = label >= 0
                               ? label_value(eval.truth(), static_cast<std::size_t>(label)) != l0
                               : fs != fs0;
        if (event) {
          steps_to_event = t;
          return true;
        }
        if (use_skill && k.skill.terminates(fs0, fs, t)) {
          if (debug)
            spdlog::debug("skill {} episode from ({},{}) ended by {} without the event:{}",
                          k.skill.id, start.cell.x, start.cell.y,
                          fs != fs0 ? "a feature change" : "its time-out", trace);
          return false;
        }
      }
      if (debug)
        spdlog::debug("skill {} episode from ({},{}) timed out:{}", k.skill.id, start.cell.x,
                      start.cell.y, trace);
      return false;
    };
    auto stats = [&](bool use_skill) {
      EpisodeStats st;
      double steps_sum = 0.0;
      for (const Start& s : starts) {
        int steps = 0;
        ++st.episodes;
        if (episode(s, use_skill, steps)) {
          ++st.successes;
          steps_sum += steps;
        }
      }
      st.mean_steps = st.successes ? steps_sum / st.successes : 0.0;
      return st;
    };
    k.stats = stats(true);
    k.random_walk = stats(false);
    k.evaluated = true;
    spdlog::info(
        "skill {} ('{}'): success {:.0f}% in {:.1f} steps; random walk {:.0f}% in {:.1f} steps "
        "({} episodes, horizon {})",
        k.skill.id, e.match.name(), 100 * k.stats.success_rate(), k.stats.mean_steps,
        100 * k.random_walk.success_rate(), k.random_walk.mean_steps, ev.episodes, horizon);
  }
}

void Experiment::progress(bool final) {
  const auto now = Clock::now();
  if (!final && now - last_progress_ < std::chrono::milliseconds(200)) return;
  last_progress_ = now;
  const double secs = std::chrono::duration<double>(now - t0_).count();
  std::fprintf(stderr,
               "\r\033[Kiteration %lld | samples %lld | modules frozen %d | error %.3f | eps %.3f "
               "| %.0f samples/s",
               static_cast<long long>(iterations_), static_cast<long long>(samples_), new_modules_,
               adaptive_.smoothed_started ? adaptive_.smoothed_error : NAN, epsilon_,
               secs > 0 ? static_cast<double>(samples_ + skill_samples_) / secs : 0.0);
  if (final) std::fputc('\n', stderr);
  std::fflush(stderr);
}

std::string Experiment::outcome() const {
  const auto& cs = settings_.curiosity;
  std::string s;
  if (new_modules_ == 0 && frozen_.empty())
    return "No abstraction was found: within " + std::to_string(samples_) +
           " curiosity samples (max_samples " + std::to_string(cs.max_samples) +
           ") no module's output became a two-level slow feature that passed the freezing rule, "
           "so no skill was built.";
  s = std::to_string(new_modules_) + " new abstraction" + (new_modules_ == 1 ? "" : "s") +
      " frozen in " + std::to_string(samples_) + " curiosity samples";
  if (cs.target_modules > 0 && new_modules_ < cs.target_modules)
    s += " (" + std::to_string(cs.target_modules) + " wanted; the run stopped at max_samples " +
         std::to_string(cs.max_samples) + ")";
  s += ", " + std::to_string(skills_.size()) + " skill" + (skills_.size() == 1 ? "" : "s") + ".";
  return s;
}

void Experiment::write_outputs() {
  metrics_.commit();
  samples_csv_.commit();
  const double wall = std::chrono::duration<double>(Clock::now() - t0_).count();
  const std::int64_t total = samples_ + skill_samples_ + eval_samples_;

  std::vector<Json> abstractions;
  for (std::size_t i = 0; i < frozen_.size(); ++i) {
    const FrozenInfo& f = frozen_[i];
    const AbstractionEval& e = evals_.size() > i ? evals_[i] : AbstractionEval{};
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
         Json::string(e.option >= 0 ? options_[static_cast<std::size_t>(e.option)].name : "")},
        {"evaluation_samples", Json::integer(e.samples)},
        {"quantizer", Json::object({{"kind", Json::string(f.meta.quantizer.kind_name())},
                                    {"low", Json::vector(f.meta.quantizer.low)},
                                    {"high", Json::vector(f.meta.quantizer.high)}})},
        {"centers", Json::array(centers)},
        {"labels", label_table(e.match)},
    }));
  }
  std::vector<Json> skills;
  for (const auto& k : skills_) {
    const AbstractionEval& e = evals_.size() > static_cast<std::size_t>(k.frozen)
                                   ? evals_[static_cast<std::size_t>(k.frozen)]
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
  for (std::size_t i = 0; i < options_.size(); ++i) {
    const auto& o = options_[i];
    std::vector<std::pair<std::string, Json>> fields = {
        {"name", Json::string(o.name)},
        {"kind", Json::string(option_kind_label(o))},
        {"timeout", Json::integer(o.timeout)},
        {"iterations", Json::integer(chosen_.empty() ? 0 : chosen_[i])},
        {"gated_iterations", Json::integer(gated_count_.empty() ? 0 : gated_count_[i])},
        {"share", Json::number(iterations_ ? static_cast<double>(chosen_[i]) / iterations_ : NAN)},
        {"share_after_first_module",
         Json::number(iterations_after_first_
                          ? static_cast<double>(chosen_after_first_[i]) / iterations_after_first_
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
      {"config", Json::string(req_.config.source.string())},
      {"seed", Json::integer(static_cast<std::int64_t>(seed_))},
      {"plugins", Json::object({
                      {"simulator", Json::string(comps_.plugin_name(PluginKind::Simulator))},
                      {"renderer", Json::string(comps_.plugin_name(PluginKind::Renderer))},
                      {"roadmap", Json::string(comps_.plugin_name(PluginKind::Roadmap))},
                      {"encoder", Json::string(encoder_plugin_)},
                      {"clusterer", Json::string(clusterer_plugin_)},
                      {"learner", Json::string(comps_.plugin_name(PluginKind::Learner))},
                  })},
      {"image", Json::object({{"width", Json::integer(spec_.width)},
                              {"height", Json::integer(spec_.height)},
                              {"cameras", Json::integer(spec_.cameras)}})},
      {"grid", Json::object({{"cols", Json::integer(cols_)}, {"rows", Json::integer(rows_)}})},
      {"delta", Json::number(settings_.curiosity.delta)},
      {"gate_delta", Json::number(settings_.curiosity.gate_delta)},
      {"outcome", Json::string(outcome())},
      {"abstractions", Json::array(abstractions)},
      {"skills", Json::array(skills)},
      {"options", Json::array(options)},
      {"totals", Json::object({
                     {"samples", Json::integer(total)},
                     {"curiosity_samples", Json::integer(samples_)},
                     {"skill_samples", Json::integer(skill_samples_)},
                     {"evaluation_samples", Json::integer(eval_samples_)},
                     {"approach_steps", Json::integer(approach_steps_)},
                     {"iterations", Json::integer(iterations_)},
                     {"new_modules", Json::integer(new_modules_)},
                     {"module_restarts", Json::integer(restarts_)},
                     {"wall_seconds", Json::number(wall)},
                     {"curiosity_seconds", Json::number(curiosity_seconds_)},
                     {"samples_per_second", Json::number(wall > 0 ? total / wall : NAN)},
                     {"curiosity_samples_per_second",
                      Json::number(curiosity_seconds_ > 0 ? samples_ / curiosity_seconds_ : NAN)},
                     {"peak_rss_mb", Json::number(peak_rss_mb())},
                 })},
  });
  write_file_atomic(req_.out_dir / "summary.json", summary.text + "\n");
}

int Experiment::run() {
  setup();
  curiosity();
  evaluate();
  write_outputs();
  if (settings_.output.figures) draw_figures(req_.out_dir);
  write_report(req_.out_dir);
  // The summary's wall time covers learning and evaluation; figures come after it.
  spdlog::info("report: {}", (req_.out_dir / "report.html").string());
  return 0;
}

}  // namespace

std::vector<std::string> missing_sections(const ResolvedConfig& config) {
  std::vector<std::string> out;
  for (const auto& s : plugin_sections()) {
    const ConfigNode* n = config.root.find(s);
    if (!n || n->is_null()) out.push_back(s);
  }
  return out;
}

void validate_experiment(const ResolvedConfig& config, bool complete) {
  const ConfigNode& root = config.root;
  check_top_level(root);
  const PipelineSettings settings = read_settings(root);
  Components c(root, config_seed(root), default_cache_dir());
  ImageSpec spec;
  bool have_spec = false;
  for (const auto& s : plugin_sections()) {
    PluginKind k;
    parse_kind(s, k);
    if (!c.has(k)) {
      if (!complete) continue;
      throw ConfigError(root.loc(),
                        "the config has no '" + s + "' section (add e.g. '" + s + ": <name>')");
    }
    auto p = c.make_raw(k, "validate");
    if (k == PluginKind::Renderer) {
      spec = std::static_pointer_cast<Renderer>(p)->spec();
      have_spec = true;
    }
  }
  if (have_spec && !settings.load.paths.empty()) load_abstractions(c, settings, spec);
}

int run_experiment(const RunRequest& request) {
  validate_experiment(request.config);
  Experiment e(request);
  return e.run();
}

}  // namespace skillab
