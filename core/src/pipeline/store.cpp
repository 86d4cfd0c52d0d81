// Saving and loading abstractions and skills.
#include "skillab/pipeline/store.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "skillab/io.hpp"

namespace fs = std::filesystem;

namespace skillab::pipeline {

// ----------------------------------------------------------------------------------------------
json json_vector(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

// -------------------------------------------------------------------------------------------
// helpers
namespace {

const char* kAbstractionFormat = "skillab-abstraction";
const char* kSkillFormat = "skillab-skill";
constexpr int kFormatVersion = 1;

[[noreturn]] void bad(const SourceLoc& where, const fs::path& p, const std::string& what) {
  throw ConfigError(where, "abstractions.load: " + p.string() + ": " + what);
}

json read_json(const fs::path& file, const SourceLoc& where) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) bad(where, file, "missing");
  try {
    return load_json(file);
  } catch (const JsonError& e) {
    bad(where, file, std::string("corrupted: ") + e.what());
  } catch (const std::exception& e) {
    bad(where, file, e.what());
  }
}

std::string read_bytes(const fs::path& file, const SourceLoc& where) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) bad(where, file, "missing");
  try {
    return skillab::read_file(file);
  } catch (const std::exception& e) {
    bad(where, file, e.what());
  }
}

// Typed access to a JSON object, with errors that name the file.
struct Fields {
  const json& node;
  fs::path file;
  SourceLoc where;
  bool has(std::string_view key) const { return node.is_object() && node.contains(key); }
  const json& get(std::string_view key) const {
    if (!node.is_object()) bad(where, file, "corrupted: not a JSON object");
    const auto it = node.find(key);
    if (it == node.end()) bad(where, file, "corrupted: no '" + std::string(key) + "' field");
    return *it;
  }
  [[noreturn]] void wrong(std::string_view key, const std::string& what) const {
    bad(where, file, "corrupted field '" + std::string(key) + "': " + what);
  }
  std::int64_t integer(std::string_view key) const {
    const json& n = get(key);
    if (!n.is_number_integer()) wrong(key, "not an integer");
    return n.get<std::int64_t>();
  }
  /// An integer that fits an int (sizes, ids, counts of steps): a larger one is corruption, not a
  /// value to truncate.
  int small_integer(std::string_view key) const {
    const std::int64_t v = integer(key);
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      wrong(key, std::to_string(v) + " is out of range");
    return static_cast<int>(v);
  }
  /// An integer in [lo, hi]: anything else is named with its range.
  std::int64_t integer_in(std::string_view key, std::int64_t lo, std::int64_t hi) const {
    const std::int64_t v = integer(key);
    if (v < lo || v > hi)
      wrong(key, std::to_string(v) + " is out of range (must be " + std::to_string(lo) + " to " +
                     std::to_string(hi) + ")");
    return v;
  }
  double number(std::string_view key) const {
    const json& n = get(key);
    if (!n.is_number() && !n.is_null()) wrong(key, "not a number");
    return number_or_nan(n);
  }
  std::string text(std::string_view key) const {
    const json& n = get(key);
    if (!n.is_string()) wrong(key, "not a string");
    return n.get<std::string>();
  }
  std::vector<double> numbers(std::string_view key) const { return as_numbers(get(key), key); }
  std::vector<double> as_numbers(const json& n, std::string_view key) const {
    if (!n.is_array()) wrong(key, "not a list");
    std::vector<double> out;
    out.reserve(n.size());
    for (const auto& i : n) {
      if (!i.is_number() && !i.is_null()) wrong(key, "not a list of numbers");
      out.push_back(number_or_nan(i));
    }
    return out;
  }
  Eigen::VectorXd vec(const json& n, std::string_view key) const {
    const std::vector<double> v = as_numbers(n, key);
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
};

json quantizer_json(const Quantizer& q) {
  return {{"kind", q.kind_name()},
          {"low", json_vector(q.low)},
          {"high", json_vector(q.high)},
          {"hysteresis", q.hysteresis}};
}

// The quantizer of an abstraction with `output_dim` outputs: a threshold quantizer's two centres
// are finite, distinct and one value per output, or both empty (no levels were found when the
// module froze: the sign rule).
Quantizer read_quantizer(const Fields& f, int output_dim) {
  const json& qn = f.get("quantizer");
  Fields q{qn, f.file, f.where};
  Quantizer out;
  const std::string kind = q.text("kind");
  if (kind == "sign")
    out.kind = Quantizer::Kind::Sign;
  else if (kind == "threshold")
    out.kind = Quantizer::Kind::Threshold;
  else
    bad(f.where, f.file, "corrupted: unknown quantizer kind '" + kind + "'");
  out.low = q.vec(q.get("low"), "quantizer.low");
  out.high = q.vec(q.get("high"), "quantizer.high");
  out.hysteresis = q.number("hysteresis");
  if (!(out.hysteresis >= 0.0 && out.hysteresis < 1.0))
    bad(f.where, f.file, "corrupted: quantizer hysteresis");
  for (const auto* c : {&out.low, &out.high})
    for (Eigen::Index i = 0; i < c->size(); ++i)
      if (!std::isfinite((*c)(i)))
        q.wrong(c == &out.low ? "quantizer.low" : "quantizer.high",
                "value " + std::to_string(i) + " is null or not finite");
  if (out.low.size() != out.high.size() || (out.low.size() != 0 && out.low.size() != output_dim))
    q.wrong("quantizer.low", "the centres have " + std::to_string(out.low.size()) + " and " +
                                 std::to_string(out.high.size()) + " values; the abstraction has " +
                                 std::to_string(output_dim) +
                                 " outputs (both must have that many, or none)");
  if (out.low.size() != 0 && out.low == out.high)
    q.wrong("quantizer.low", "low and high are the same point: no threshold between them");
  return out;
}

json meta_json(const AbstractionMeta& m, const std::string& enc, const std::string& clu) {
  json centers = json::array();
  for (const auto& c : m.centers) centers.push_back(json_vector(c));
  return {
      {"format", kAbstractionFormat},
      {"version", kFormatVersion},
      {"id", m.id},
      {"option", m.option},
      {"encoder_plugin", m.encoder_plugin},
      {"clusterer_plugin", m.clusterer_plugin},
      {"input_dim", m.input_dim},
      {"output_dim", m.output_dim},
      {"image",
       {{"width", m.image.width}, {"height", m.image.height}, {"cameras", m.image.cameras}}},
      {"quantizer", quantizer_json(m.quantizer)},
      {"centers", centers},
      {"samples_until_frozen", m.samples_until_frozen},
      {"trained_samples", m.trained_samples},
      {"iteration_frozen", m.iteration_frozen},
      {"smoothed_error", m.smoothed_error},
      {"encoder_hash", hash_hex(enc)},
      {"clusterer_hash", hash_hex(clu)},
      {"encoder_bytes", enc.size()},
      {"clusterer_bytes", clu.size()},
  };
}

}  // namespace

// -------------------------------------------------------------------------------------
// abstractions
void save_abstraction(const fs::path& dir, const AbstractionMeta& meta, const std::string& enc,
                      const std::string& clu) {
  write_file_atomic(dir / "encoder.bin", enc);
  write_file_atomic(dir / "clusterer.bin", clu);
  write_file_atomic(dir / "abstraction.json", dump_json(meta_json(meta, enc, clu)));
}

StoredAbstraction read_abstraction(const fs::path& dir, const SourceLoc& where) {
  StoredAbstraction s;
  s.dir = dir;
  const fs::path mf = dir / "abstraction.json";
  const json root = read_json(mf, where);
  Fields f{root, mf, where};
  if (f.text("format") != kAbstractionFormat) bad(where, mf, "not an abstraction file");
  if (f.integer("version") != kFormatVersion)
    bad(where, mf,
        "format version " + std::to_string(f.integer("version")) + ", expected " +
            std::to_string(kFormatVersion));
  AbstractionMeta& m = s.meta;
  m.id = f.small_integer("id");
  m.option = f.text("option");
  m.encoder_plugin = f.text("encoder_plugin");
  m.clusterer_plugin = f.text("clusterer_plugin");
  m.input_dim = static_cast<int>(f.integer_in("input_dim", 1, std::numeric_limits<int>::max()));
  m.output_dim = static_cast<int>(f.integer_in("output_dim", 1, 1000000));
  {
    Fields im{f.get("image"), mf, where};
    m.image.width = static_cast<int>(im.integer_in("width", 1, 1000000));
    m.image.height = static_cast<int>(im.integer_in("height", 1, 1000000));
    m.image.cameras = static_cast<int>(im.integer_in("cameras", 1, 1000));
  }
  m.quantizer = read_quantizer(f, m.output_dim);
  const json& cs = f.get("centers");
  if (!cs.is_array()) bad(where, mf, "corrupted field 'centers'");
  for (const auto& c : cs) m.centers.push_back(f.vec(c, "centers"));
  m.samples_until_frozen = f.integer("samples_until_frozen");
  m.trained_samples = f.integer("trained_samples");
  m.iteration_frozen = f.integer("iteration_frozen");
  m.smoothed_error = f.number("smoothed_error");
  m.source = fs::absolute(dir).lexically_normal().string();
  s.encoder_state = read_bytes(dir / "encoder.bin", where);
  s.clusterer_state = read_bytes(dir / "clusterer.bin", where);
  if (hash_hex(s.encoder_state) != f.text("encoder_hash") ||
      static_cast<std::int64_t>(s.encoder_state.size()) != f.integer("encoder_bytes"))
    bad(where, dir / "encoder.bin",
        "corrupted: its content does not match the hash in abstraction.json");
  if (hash_hex(s.clusterer_state) != f.text("clusterer_hash") ||
      static_cast<std::int64_t>(s.clusterer_state.size()) != f.integer("clusterer_bytes"))
    bad(where, dir / "clusterer.bin",
        "corrupted: its content does not match the hash in abstraction.json");
  return s;
}

// ------------------------------------------------------------------------------------------ skills
void save_skill(const fs::path& dir, const Skill& k, const AbstractionMeta& meta,
                const std::string& enc, const std::string& clu) {
  save_abstraction(dir / "abstraction", meta, enc, clu);
  std::vector<double> q;
  for (Eigen::Index s = 0; s < k.q.rows(); ++s)
    for (Eigen::Index a = 0; a < k.q.cols(); ++a) q.push_back(k.q(s, a));
  const json j = {
      {"format", kSkillFormat},
      {"version", kFormatVersion},
      {"id", k.id},
      {"abstraction", k.abstraction},
      {"option", k.option},
      {"cols", k.space.cols},
      {"rows", k.space.rows},
      {"hand_states", k.space.hands},
      {"feature_states", 2},
      {"actions", kNumActions},
      {"state_index",
       k.space.hands > 2
           ? "feature_state * 3 * cols * rows + hand * cols * rows + y * cols + x (hand: 0 open, 1 "
             "closed, 2 closed and moved since)"
       : k.space.hands > 1
           ? "feature_state * 2 * cols * rows + hand_closed * cols * rows + y * cols + x"
           : "feature_state * cols * rows + y * cols + x"},
      {"timeout", k.timeout},
      {"persistence", k.persistence},
      {"termination", "feature state changes (held for persistence steps), or timeout steps"},
      {"model_samples", k.model_samples},
      {"quantizer", quantizer_json(k.quantizer)},
      {"policy", k.policy},
      {"initiation", k.initiation},
      {"rewards", k.rewards},
      {"visits", k.visits},
      {"q", q},
  };
  write_file_atomic(dir / "skill.json", dump_json(j));
}

StoredSkill read_skill(const fs::path& dir, const SourceLoc& where) {
  StoredSkill out;
  out.dir = dir;
  const fs::path mf = dir / "skill.json";
  const json root = read_json(mf, where);
  Fields f{root, mf, where};
  if (f.text("format") != kSkillFormat) bad(where, mf, "not a skill file");
  if (f.integer("version") != kFormatVersion) bad(where, mf, "unsupported format version");
  Skill& k = out.skill;
  k.id = f.small_integer("id");
  k.abstraction = f.small_integer("abstraction");
  k.option = f.text("option");
  k.space.cols = f.small_integer("cols");
  k.space.rows = f.small_integer("rows");
  // cols * rows > 1000000 without computing the product (it could overflow int).
  if (k.space.cols < 1 || k.space.rows < 1 || k.space.cols > 1000000 / k.space.rows)
    bad(where, mf, "corrupted: bad grid size");
  // Skills saved before the hand command was part of the state plan on the cell alone.
  k.space.hands = f.has("hand_states") ? f.small_integer("hand_states") : 1;
  if (k.space.hands < 1 || k.space.hands > 3)
    bad(where, mf, "corrupted: hand_states must be 1, 2 or 3");
  // The option's step limit: the config allows 1 to 1000000 (skills.timeout).
  k.timeout = static_cast<int>(f.integer_in("timeout", 1, 1000000));
  // Skills saved before persistence existed count every change at once.
  k.persistence = f.has("persistence") ? f.small_integer("persistence") : 1;
  if (k.persistence < 1 || k.persistence > 1000000) bad(where, mf, "corrupted: bad persistence");
  k.model_samples = f.integer_in("model_samples", 0, std::numeric_limits<std::int64_t>::max());
  // Its abstraction first: the quantizer has one value per output of it, and the ids must agree.
  out.abstraction = read_abstraction(dir / "abstraction", where);
  if (out.abstraction.meta.id != k.abstraction)
    f.wrong("abstraction", "the skill is made on abstraction " + std::to_string(k.abstraction) +
                               ", but its abstraction/abstraction.json has id " +
                               std::to_string(out.abstraction.meta.id));
  k.quantizer = read_quantizer(f, out.abstraction.meta.output_dim);
  const std::size_t n = static_cast<std::size_t>(k.space.states());
  const std::vector<double> pol = f.numbers("policy"), init = f.numbers("initiation"),
                            rew = f.numbers("rewards"), vis = f.numbers("visits"),
                            q = f.numbers("q");
  if (pol.size() != n || init.size() != n || rew.size() != n * kNumActions ||
      vis.size() != n * kNumActions)
    bad(where, mf, "corrupted: policy, initiation, rewards or visits have the wrong size");
  for (std::size_t i = 0; i < pol.size(); ++i) {
    const double a = pol[i];
    if (!(a >= 0 && a < kNumActions) || a != std::floor(a))
      f.wrong("policy", "state " + std::to_string(i) + ": " + format_number(a) +
                            " is not an action (an integer from 0 to " +
                            std::to_string(kNumActions - 1) + ")");
    k.policy.push_back(static_cast<int>(a));
  }
  for (std::size_t i = 0; i < init.size(); ++i) {
    if (init[i] != 0.0 && init[i] != 1.0)
      f.wrong("initiation",
              "state " + std::to_string(i) + ": " + format_number(init[i]) + " is neither 0 nor 1");
    k.initiation.push_back(init[i] != 0.0 ? 1 : 0);
  }
  for (std::size_t i = 0; i < rew.size(); ++i)
    if (!std::isfinite(rew[i]))
      f.wrong("rewards", "entry " + std::to_string(i) + " is null or not finite");
  k.rewards = rew;
  for (double v : vis) {
    // A count: NaN (null) or beyond int64 would make the conversion undefined.
    if (!(v >= 0 && v < 9223372036854775808.0))
      bad(where, mf, "corrupted: a visit count out of range in visits");
    k.visits.push_back(static_cast<std::int64_t>(v));
  }
  if (q.size() == n * kNumActions) {
    k.q.resize(static_cast<Eigen::Index>(n), kNumActions);
    for (std::size_t s = 0; s < n; ++s)
      for (int a = 0; a < kNumActions; ++a)
        k.q(static_cast<Eigen::Index>(s), a) = q[s * kNumActions + a];
  }
  return out;
}

// ------------------------------------------------------------------------------------------
// loading
LoadedSet load_path(const fs::path& path, const SourceLoc& where) {
  LoadedSet set;
  std::error_code ec;
  if (!fs::exists(path, ec)) bad(where, path, "does not exist");
  if (!fs::is_directory(path, ec))
    bad(where, path, "is not a directory (expected a run directory, an abstraction or a skill)");
  auto subdirs = [&](const fs::path& d, const std::string& prefix) {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(d, ec))
      if (e.is_directory() && e.path().filename().string().rfind(prefix, 0) == 0)
        out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
  };
  if (fs::exists(path / "abstraction.json")) {
    set.abstractions.push_back(read_abstraction(path, where));
  } else if (fs::exists(path / "skill.json")) {
    StoredSkill s = read_skill(path, where);
    set.abstractions.push_back(s.abstraction);
    set.skills.push_back(std::move(s));
  } else if (fs::is_directory(path / "abstractions")) {
    for (const auto& d : subdirs(path / "abstractions", "abstraction_"))
      set.abstractions.push_back(read_abstraction(d, where));
    if (fs::is_directory(path / "skills"))
      for (const auto& d : subdirs(path / "skills", "skill_"))
        set.skills.push_back(read_skill(d, where));
    if (set.abstractions.empty()) bad(where, path, "the run directory holds no abstraction");
  } else {
    for (const auto& d : subdirs(path, "abstraction_"))
      set.abstractions.push_back(read_abstraction(d, where));
    if (set.abstractions.empty())
      bad(where, path,
          "holds no abstraction (expected a run directory with abstractions/, an abstraction "
          "directory "
          "with abstraction.json, or a skill directory with skill.json)");
  }
  return set;
}

}  // namespace skillab::pipeline
