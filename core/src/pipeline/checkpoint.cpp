// The run's checkpoint (see checkpoint.hpp): one binary file, a header, the hash of the run's
// config, the state, and the state's hash, so that a truncated or altered file is refused before
// anything of the run is changed.
#include "checkpoint.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "skillab/clusterer.hpp"
#include "skillab/encoder.hpp"
#include "skillab/hash.hpp"
#include "skillab/io.hpp"
#include "skillab/renderer.hpp"
#include "skillab/residual_encoder.hpp"
#include "skillab/simulator.hpp"
#include "skillab/state_io.hpp"

namespace fs = std::filesystem;

namespace skillab::pipeline {

namespace {

constexpr const char* kTag = "skillab-checkpoint";
constexpr std::uint64_t kVersion = 1;

// --- writing ---------------------------------------------------------------------------------

void put_i(std::ostream& o, std::int64_t v) { write_u64(o, static_cast<std::uint64_t>(v)); }

void put_vec(std::ostream& o, const Eigen::VectorXd& v) {
  put_i(o, v.size());
  write_doubles(o, v.data(), static_cast<std::size_t>(v.size()));
}

template <class T>
void put_ints(std::ostream& o, const T& c) {
  put_i(o, static_cast<std::int64_t>(c.size()));
  for (auto v : c) put_i(o, static_cast<std::int64_t>(v));
}

template <class T>
void put_doubles(std::ostream& o, const T& c) {
  put_i(o, static_cast<std::int64_t>(c.size()));
  for (double v : c) write_f64(o, v);
}

void put_module(std::ostream& o, const Module& m) {
  put_i(o, m.encoder ? 1 : 0);
  if (!m.encoder) return;
  put_i(o, m.id);
  std::ostringstream es, cs;
  m.encoder->save(es);
  m.clusterer->save(cs);
  write_string(o, es.str());
  write_string(o, cs.str());
  put_i(o, m.trained);
  write_f64(o, m.smoothed_error);
  put_i(o, m.smoothed_started ? 1 : 0);
  put_i(o, static_cast<std::int64_t>(m.recent.size()));
  for (const auto& y : m.recent) put_vec(o, y);
}

void put_transition(std::ostream& o, const Transition& t) {
  put_i(o, t.from.x);
  put_i(o, t.from.y);
  put_i(o, static_cast<int>(t.action));
  put_i(o, t.to.x);
  put_i(o, t.to.y);
  put_vec(o, t.y_from);
  put_vec(o, t.y_to);
  put_i(o, (t.chained ? 1 : 0) | (t.hand_from ? 2 : 0) | (t.hand_to ? 4 : 0) |
               (t.moved_from ? 8 : 0) | (t.moved_to ? 16 : 0));
}

void put_world(std::ostream& o, World& w, const char* which) {
  std::ostringstream s;
  const World::Saved saved = w.save_state(s);
  if (!saved.simulator)
    spdlog::warn(
        "checkpoint: the simulator cannot save its state: a resumed run restarts the {} world at "
        "the hand's cell",
        which);
  write_string(o, s.str());
}

// --- reading ---------------------------------------------------------------------------------

// Reads a count of items of at least `item_bytes` bytes each, refusing one the stream cannot hold.
std::size_t get_count(std::istream& in, std::uint64_t item_bytes = 8) {
  const std::uint64_t n = read_u64(in);
  if (n > remaining_bytes(in) / std::max<std::uint64_t>(item_bytes, 1))
    throw std::runtime_error("a count of " + std::to_string(n) + " items, more than is left");
  return static_cast<std::size_t>(n);
}

std::int64_t get_i(std::istream& in) { return static_cast<std::int64_t>(read_u64(in)); }

// A string no longer than what is left (a corrupt length is refused before anything is
// allocated for it).
std::string get_str(std::istream& in) {
  const std::uint64_t n = read_u64(in);
  const std::uint64_t left = remaining_bytes(in);
  if (n > left)
    throw std::runtime_error("truncated: a block of " + std::to_string(n) + " bytes, " +
                             std::to_string(left) + " left in the file");
  std::string b(static_cast<std::size_t>(n), '\0');
  in.read(b.data(), static_cast<std::streamsize>(n));
  return b;
}

int get_int(std::istream& in, std::int64_t lo, std::int64_t hi, const char* what) {
  const std::int64_t v = get_i(in);
  if (v < lo || v > hi)
    throw std::runtime_error(std::string(what) + " " + std::to_string(v) + " is out of range");
  return static_cast<int>(v);
}

double get_f(std::istream& in) { return read_f64(in); }

Eigen::VectorXd get_vec(std::istream& in) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(get_count(in)));
  read_doubles(in, v.data(), static_cast<std::size_t>(v.size()));
  return v;
}

std::vector<std::int64_t> get_ints(std::istream& in) {
  std::vector<std::int64_t> v(get_count(in));
  for (auto& x : v) x = get_i(in);
  return v;
}

std::vector<double> get_doubles(std::istream& in) {
  std::vector<double> v(get_count(in));
  for (auto& x : v) x = get_f(in);
  return v;
}

// A module's encoder from its saved state (a residual one brings its earlier modules along).
std::shared_ptr<Encoder> module_encoder(ExperimentState& st, int id, std::istream& in) {
  return load_module_encoder(
      [&](bool residual) {
        const std::string stream = "module" + std::to_string(id);
        return residual ? st.comps.make_residual_encoder(stream) : st.comps.make<Encoder>(stream);
      },
      in);
}

Module get_module(std::istream& in, ExperimentState& st) {
  Module m;
  if (get_int(in, 0, 1, "module flag") == 0) return m;
  m.id = get_int(in, 1, 1 << 20, "module id");
  m.clusterer = st.comps.make<Clusterer>("module" + std::to_string(m.id));
  std::istringstream es(get_str(in)), cs(get_str(in));
  m.encoder = module_encoder(st, m.id, es);
  m.clusterer->load(cs);
  if (m.encoder->input_dim() != st.spec.size())
    throw std::runtime_error("a module for " + std::to_string(m.encoder->input_dim()) +
                             " inputs, this run's observations have " +
                             std::to_string(st.spec.size()));
  m.trained = get_i(in);
  m.smoothed_error = get_f(in);
  m.smoothed_started = get_int(in, 0, 1, "flag") == 1;
  const std::size_t n = get_count(in);
  for (std::size_t i = 0; i < n; ++i) m.recent.push_back(get_vec(in));
  return m;
}

Transition get_transition(std::istream& in, const ExperimentState& st) {
  Transition t;
  t.from = {get_int(in, 0, st.cols - 1, "cell"), get_int(in, 0, st.rows - 1, "cell")};
  t.action = static_cast<Action>(get_int(in, 0, kNumActions - 1, "action"));
  t.to = {get_int(in, 0, st.cols - 1, "cell"), get_int(in, 0, st.rows - 1, "cell")};
  t.y_from = get_vec(in);
  t.y_to = get_vec(in);
  const int f = get_int(in, 0, 31, "flags");
  t.chained = f & 1;
  t.hand_from = f & 2;
  t.hand_to = f & 4;
  t.moved_from = f & 8;
  t.moved_to = f & 16;
  return t;
}

void get_world(std::istream& in, World& w) {
  std::istringstream s(get_str(in));
  w.load_state(s);
}

// The file's header, the config's hash and the state, with the state's hash checked.
std::string read_payload(const fs::path& dir, const std::string& config_yaml) {
  const fs::path file = dir / kCheckpointFile;
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw std::runtime_error(
        dir.string() + " holds no checkpoint (" + kCheckpointFile +
        "): the run was stopped before its first durable point (the first frozen abstraction); "
        "run it again, with --overwrite");
  std::istringstream in(read_file(file));
  try {
    read_header(in, kTag, kVersion);
    const std::string config_hash = read_string(in, 64);
    const std::string payload = get_str(in);
    const std::string payload_hash = read_string(in, 64);
    if (payload_hash != hash_hex(payload))
      throw std::runtime_error("its contents do not match their recorded hash");
    if (config_hash != hash_hex(config_yaml))
      throw std::runtime_error("it was written under another config than the run's config.yaml");
    return payload;
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": corrupt or truncated checkpoint: " + e.what() +
                             "; nothing was changed (run it again with --overwrite)");
  }
}

}  // namespace

void write_checkpoint(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st,
                      const Explorer* ex, const LoopPoint& at) {
  std::ostringstream o;
  put_i(o, at.done ? 1 : 0);
  put_i(o, at.next_iteration);
  put_i(o, at.stop_countdown);
  write_f64(o, at.elapsed);
  put_i(o, ex ? 1 : 0);
  if (ex) {
    put_ints(o, ex->active);
    put_i(o, ex->state);
    put_i(o, ex->prev_state);
    put_i(o, ex->last_action);
    put_doubles(o, ex->agent->reward_table());
    put_ints(o, ex->agent->policy());
  }
  for (const Rng* r : {&st.option_rng, &st.agent_rng, &st.noise_rng, &st.eval_rng,
                       &st.recording_rng, &st.check_rng})
    write_rng(o, *r);
  write_f64(o, std::chrono::duration<double>(Clock::now() - st.t0).count());
  // Φ: the modules frozen in this run are in abstractions/ and skills/ already; here is what
  // the run keeps beside them.
  put_i(o, static_cast<std::int64_t>(st.frozen.size()));
  for (const auto& f : st.frozen) {
    put_i(o, f.loaded ? 1 : 0);
    put_i(o, f.module.id);
    put_i(o, f.option);
    put_i(o, f.gated_windows);
    write_f64(o, f.information);
  }
  put_i(o, static_cast<std::int64_t>(st.skills.size()));
  for (const auto& k : st.skills) {
    put_i(o, k.loaded ? 1 : 0);
    put_i(o, k.skill.id);
    put_i(o, k.frozen);
  }
  put_module(o, st.adaptive);
  put_i(o, static_cast<std::int64_t>(st.stream_modules.size()));
  for (const auto& m : st.stream_modules) put_module(o, m);
  put_ints(o, st.recent_option);
  put_i(o, static_cast<std::int64_t>(st.stream_recent.size()));
  for (const auto& r : st.stream_recent) put_ints(o, r);
  put_i(o, static_cast<std::int64_t>(st.logs.size()));
  for (const auto& log : st.logs) {
    put_i(o, static_cast<std::int64_t>(log.size()));
    for (const auto& t : log) put_transition(o, t);
  }
  for (std::int64_t v :
       {std::int64_t{st.next_module_id}, std::int64_t{st.new_modules}, std::int64_t{st.restarts},
        st.check_samples, std::int64_t{st.refusals}, std::int64_t{st.last_trained_option},
        st.last_trained_step, st.samples, st.skill_samples, st.eval_samples, st.approach_steps,
        st.iterations, st.iterations_after_first, std::int64_t{st.window_continuous}})
    put_i(o, v);
  put_vec(o, st.last_trained_y);
  write_f64(o, st.epsilon);
  write_f64(o, st.curiosity_seconds);
  write_f64(o, st.skill_seconds);
  put_ints(o, st.chosen);
  put_ints(o, st.chosen_after_first);
  put_ints(o, st.gated_count);
  put_doubles(o, st.stream_error);
  put_i(o, static_cast<std::int64_t>(st.window_errors.size()));
  for (const auto& w : st.window_errors) put_doubles(o, w);
  put_i(o, static_cast<std::int64_t>(st.recordings.size()));
  for (const auto& [name, frames] : st.recordings) {
    write_string(o, name);
    write_string(o, std::string(frames.begin(), frames.end()));
  }
  put_world(o, *st.world, "learning");
  put_i(o, st.check_world ? 1 : 0);
  if (st.check_world) put_world(o, *st.check_world, "information test's");
  // The CSV logs last: their lengths are what they hold now, written through to the OS.
  put_i(o, static_cast<std::int64_t>(st.metrics.sync()));
  put_i(o, st.samples_csv.is_open() ? static_cast<std::int64_t>(st.samples_csv.sync()) : -1);
  (void)settings;

  const std::string payload = o.str();
  std::ostringstream f;
  write_header(f, kTag, kVersion);
  write_string(f, hash_hex(req.config.root.to_yaml()));
  write_string(f, payload);
  write_string(f, hash_hex(payload));
  write_file_atomic(req.out_dir / kCheckpointFile, f.str());
}

void check_checkpoint(const fs::path& dir, const std::string& config_yaml) {
  const std::string payload = read_payload(dir, config_yaml);
  std::istringstream in(payload);
  read_u64(in);  // the hash covers the rest; the state itself is checked as it is restored
}

LoopPoint restore_checkpoint(const RunRequest& req, const PipelineSettings& settings,
                             ExperimentState& st, Explorer& ex) {
  const std::string payload = read_payload(req.out_dir, req.config.root.to_yaml());
  const fs::path file = req.out_dir / kCheckpointFile;
  std::istringstream in(payload);
  LoopPoint at;
  try {
    at.done = get_int(in, 0, 1, "flag") == 1;
    at.next_iteration = get_i(in);
    at.stop_countdown = get_int(in, -1, 1 << 30, "stop countdown");
    at.elapsed = get_f(in);
    if (get_int(in, 0, 1, "flag") == 1) {
      const auto active = get_ints(in);
      for (auto a : active)
        if (a < 0 || a >= static_cast<std::int64_t>(st.options.size()))
          throw std::runtime_error("an internal state names option " + std::to_string(a));
      ex.active.assign(active.begin(), active.end());
      const int n = static_cast<int>(ex.active.size());
      if (n < 1) throw std::runtime_error("no internal state");
      ex.state = get_int(in, 0, n - 1, "internal state");
      ex.prev_state = get_int(in, 0, n - 1, "internal state");
      ex.last_action = get_int(in, kStay, kSwitch, "internal action");
      ex.agent =
          std::make_unique<InternalAgent>(n, settings.curiosity.eta, settings.curiosity.gamma);
      std::vector<double> r = get_doubles(in);
      const auto p = get_ints(in);
      ex.agent->restore(std::move(r), std::vector<int>(p.begin(), p.end()));
    } else if (!at.done) {
      throw std::runtime_error("no internal agent in a checkpoint taken during curiosity");
    }
    for (Rng* r : {&st.option_rng, &st.agent_rng, &st.noise_rng, &st.eval_rng, &st.recording_rng,
                   &st.check_rng})
      read_rng(in, *r);
    const double wall = get_f(in);
    st.t0 = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(std::isfinite(wall) ? wall : 0.0));

    const std::size_t nf = get_count(in);
    const std::size_t loaded = st.frozen.size();
    for (std::size_t i = 0; i < nf; ++i) {
      const bool was_loaded = get_int(in, 0, 1, "flag") == 1;
      const int id = get_int(in, 1, 1 << 20, "module id");
      const int option =
          get_int(in, -1, static_cast<std::int64_t>(st.options.size()) - 1, "option");
      if (was_loaded != (i < loaded))
        throw std::runtime_error("its loaded abstractions differ from the run's abstractions.load");
      if (i >= loaded) {
        const StoredAbstraction a = read_abstraction(
            req.out_dir / "abstractions" / ("abstraction_" + std::to_string(id)), SourceLoc{});
        FrozenInfo f;
        f.meta = a.meta;
        f.meta.source.clear();  // learned in this run
        f.encoder_state = a.encoder_state;
        f.clusterer_state = a.clusterer_state;
        f.module.id = id;
        f.module.clusterer = st.comps.make<Clusterer>("module" + std::to_string(id));
        std::istringstream es(a.encoder_state), cs(a.clusterer_state);
        f.module.encoder = module_encoder(st, id, es);
        f.module.clusterer->load(cs);
        f.module.trained = a.meta.trained_samples;
        f.module.smoothed_error = a.meta.smoothed_error;
        f.option = option;
        st.frozen.push_back(std::move(f));
      } else if (st.frozen[i].module.id != id) {
        throw std::runtime_error("its loaded abstractions differ from the run's abstractions.load");
      }
      st.frozen[i].gated_windows = get_i(in);
      st.frozen[i].information = get_f(in);
    }
    const std::size_t nk = get_count(in);
    const std::size_t loaded_skills = st.skills.size();
    for (std::size_t i = 0; i < nk; ++i) {
      const bool was_loaded = get_int(in, 0, 1, "flag") == 1;
      const int id = get_int(in, 1, 1 << 20, "skill id");
      const int fi = get_int(in, 0, static_cast<std::int64_t>(st.frozen.size()) - 1, "module");
      if (was_loaded != (i < loaded_skills))
        throw std::runtime_error("its loaded skills differ from the run's abstractions.load");
      if (i < loaded_skills) continue;
      SkillInfo k;
      k.skill =
          read_skill(req.out_dir / "skills" / ("skill_" + std::to_string(id)), SourceLoc{}).skill;
      k.frozen = fi;
      st.skills.push_back(std::move(k));
    }
    st.adaptive = get_module(in, st);
    st.stream_modules.clear();
    const std::size_t nm = get_count(in);
    for (std::size_t i = 0; i < nm; ++i) st.stream_modules.push_back(get_module(in, st));
    const auto ro = get_ints(in);
    st.recent_option.assign(ro.begin(), ro.end());
    st.stream_recent.assign(get_count(in), {});
    for (auto& r : st.stream_recent) {
      const auto v = get_ints(in);
      r.assign(v.begin(), v.end());
    }
    st.logs.assign(get_count(in), {});
    for (auto& log : st.logs) {
      const std::size_t n = get_count(in);
      for (std::size_t i = 0; i < n; ++i) log.push_back(get_transition(in, st));
    }
    st.next_module_id = get_int(in, 1, 1 << 20, "module id");
    st.new_modules = get_int(in, 0, 1 << 20, "module count");
    st.restarts = get_int(in, 0, 1 << 30, "restart count");
    st.check_samples = get_i(in);
    st.refusals = get_int(in, 0, 1 << 30, "refusal count");
    st.last_trained_option =
        get_int(in, -1, static_cast<std::int64_t>(st.options.size()) - 1, "option");
    st.last_trained_step = get_i(in);
    st.samples = get_i(in);
    st.skill_samples = get_i(in);
    st.eval_samples = get_i(in);
    st.approach_steps = get_i(in);
    st.iterations = get_i(in);
    st.iterations_after_first = get_i(in);
    st.window_continuous = get_int(in, 0, 1, "flag") == 1;
    st.last_trained_y = get_vec(in);
    st.epsilon = get_f(in);
    st.curiosity_seconds = get_f(in);
    st.skill_seconds = get_f(in);
    st.chosen = get_ints(in);
    st.chosen_after_first = get_ints(in);
    st.gated_count = get_ints(in);
    st.stream_error = get_doubles(in);
    st.window_errors.assign(get_count(in), {});
    for (auto& w : st.window_errors) {
      const auto v = get_doubles(in);
      w.assign(v.begin(), v.end());
    }
    const std::size_t nr = get_count(in);
    for (std::size_t i = 0; i < nr; ++i) {
      std::string name = get_str(in);
      const std::string frames = get_str(in);
      st.recordings[name] = std::vector<std::uint8_t>(frames.begin(), frames.end());
    }
    const std::size_t no = st.options.size();
    if (st.chosen.size() != no || st.chosen_after_first.size() != no ||
        st.gated_count.size() != no || st.stream_error.size() != no || st.logs.size() != no ||
        (settings.curiosity.per_stream_modules &&
         (st.stream_modules.size() != no || st.stream_recent.size() != no)))
      throw std::runtime_error("its per-option records do not fit the run's options");
    get_world(in, *st.world);
    if (get_int(in, 0, 1, "flag") == 1) {
      st.check_world =
          std::make_unique<World>(st.comps.make<Simulator>("information_check"),
                                  st.comps.make<Renderer>("information_check"), st.cols, st.rows);
      st.check_world->simulator().set_roadmap(st.roadmap);
      get_world(in, *st.check_world);
    }
    const std::int64_t metrics_len = get_i(in);
    const std::int64_t samples_len = get_i(in);
    if (in.peek() != std::char_traits<char>::eof())
      throw std::runtime_error("bytes left after the state");
    if (metrics_len < 0 || (samples_len < 0) == settings.output.samples_csv)
      throw std::runtime_error("its CSV logs do not fit the run's output settings");
    // The options made from skills are bound as they were (from the skills read back).
    st.bind_skill_options();
    st.metrics.resume(req.out_dir / "metrics.csv", static_cast<std::uint64_t>(metrics_len));
    if (settings.output.samples_csv)
      st.samples_csv.resume(req.out_dir / "samples.csv", static_cast<std::uint64_t>(samples_len));
  } catch (const ConfigError& e) {
    throw std::runtime_error(file.string() + ": cannot resume: " + e.what());
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": corrupt checkpoint: " + e.what());
  }
  spdlog::info("resumed from {} at curiosity iteration {} ({} samples, {} new modules{})",
               file.string(), at.next_iteration, st.samples, st.new_modules,
               at.done ? "; the curiosity stage had ended" : "");
  return at;
}

}  // namespace skillab::pipeline
