// Sweep specs: loading a YAML spec and the command line's sweep arguments into a SweepSpec, its
// expansion into jobs, and the manifest (sweep.json). The syntax of a sweep value (ranges, lists,
// quoting) is in values.cpp, Slurm resources in resources.cpp.
#include "skillab/sweep/spec.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "skillab/compose.hpp"
#include "skillab/config.hpp"
#include "skillab/io.hpp"
#include "values.hpp"

namespace fs = std::filesystem;

namespace skillab::sweep {

using namespace detail;

namespace {

// Splits an override into prefix ("", "+", "++", "~"), key and (optional)
// value.
struct Parts {
  std::string prefix, key, value;
  bool has_value = false;
};
Parts split_override(const std::string& text) {
  const Override o = parse_override(text);  // validates; throws ConfigError
  Parts p;
  switch (o.op) {
    case Override::Op::Set:
      break;
    case Override::Op::Add:
      p.prefix = "+";
      break;
    case Override::Op::Upsert:
      p.prefix = "++";
      break;
    case Override::Op::Delete:
      p.prefix = "~";
      break;
  }
  p.key = o.path;
  p.value = o.value;
  p.has_value = o.has_value;
  return p;
}

std::string key_of(const std::string& override_text) { return split_override(override_text).key; }

// Values of a grid / zip entry in a YAML spec: a list, or a scalar sweep
// expression.
std::vector<std::string> node_values(const ConfigNode& n, const std::string& key) {
  if (n.is_sequence()) {
    if (n.items().empty()) throw ConfigError(n.loc(), "'" + key + "' has no values");
    std::vector<std::string> out;
    for (const auto& i : n.items()) out.push_back(flow_text(i));
    return out;
  }
  if (n.is_scalar()) {
    if (n.quoted()) return {flow_text(n)};
    bool sweep = false;
    try {
      return sweep_values(n.text(), key + "=" + n.text(), &sweep);
    } catch (const ConfigError& e) {
      throw ConfigError(n.loc(), e.what());
    }
  }
  throw ConfigError(n.loc(), "'" + key +
                                 "' must be a list of values or a sweep such as "
                                 "range(0, 5) or 0.1,0.2; got " +
                                 n.type_name());
}

void check_keys(const ConfigNode& map, const std::vector<std::string>& known,
                const std::string& what) {
  for (const auto& e : map.entries())
    if (std::find(known.begin(), known.end(), e.key) == known.end()) {
      const std::string near = nearest_word(e.key, known);
      throw ConfigError(e.key_loc, "unknown key '" + e.key + "' in " + what +
                                       (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
}

fs::path find_base(const std::string& text, const fs::path& spec_file, const SourceLoc& where) {
  const fs::path p(text);
  if (p.is_absolute()) {
    if (fs::is_regular_file(p)) return p;
    throw ConfigError(where, "base config " + text + " does not exist");
  }
  std::vector<fs::path> tried = {spec_file.parent_path() / p, fs::current_path() / p};
  for (const auto& d : config_search_dirs(spec_file)) tried.push_back(d / p);
  for (const auto& t : tried)
    if (fs::is_regular_file(t)) return fs::weakly_canonical(t);
  throw ConfigError(where, "base config '" + text +
                               "' not found (looked beside the spec, in the "
                               "working directory and in the config search path)");
}

std::string sanitize(const std::string& s) {
  std::string o;
  for (const char c : s)
    o += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ? c : '_';
  if (o.empty() || o == "." || o == "..") o = "sweep";
  return o;
}

}  // namespace

bool is_spec_file(const fs::path& file) {
  if (!fs::is_regular_file(file))
    throw ConfigError(SourceLoc{file.string(), 0, 0, ""}, "file does not exist");
  const ConfigNode root = ConfigNode::load_file(file.string());
  return root.is_map() && (root.find("base") || root.find("grid") || root.find("zip"));
}

SweepSpec load_spec(const fs::path& file) {
  const ConfigNode root = ConfigNode::load_file(file.string());
  const SourceLoc top{file.string(), 1, 1, ""};
  if (!root.is_map()) throw ConfigError(top, "a sweep spec must be a map");
  check_keys(root,
             {"name", "base", "overrides", "grid", "zip", "seeds", "resources", "plot_metrics"},
             "a sweep spec");
  SweepSpec s;
  s.spec_file = fs::weakly_canonical(fs::absolute(file));
  const ConfigNode* base = root.find("base");
  if (!base || !base->is_scalar())
    throw ConfigError(base ? base->loc() : top, "a sweep spec needs 'base: <experiment config>'");
  s.base = find_base(base->text(), s.spec_file, base->loc());
  if (const ConfigNode* n = root.find("name")) s.name = sanitize(n->as_string());

  if (const ConfigNode* ov = root.find("overrides")) {
    auto add = [&](const std::string& text, const SourceLoc& loc) {
      try {
        split_override(text);
      } catch (const ConfigError& e) {
        throw ConfigError(loc, e.what());
      }
      s.common.push_back(text);
    };
    if (ov->is_sequence()) {
      for (const auto& i : ov->items()) {
        if (!i.is_scalar()) throw ConfigError(i.loc(), "an override must be a string like a.b=1");
        add(i.text(), i.loc());
      }
    } else if (ov->is_map()) {
      for (const auto& e : ov->entries()) add(e.key + "=" + flow_text(e.value), e.key_loc);
    } else if (!ov->is_null()) {
      throw ConfigError(ov->loc(), "'overrides' must be a list (- a.b=1) or a map (a.b: 1)");
    }
  }

  auto axis_key = [](Axis& a, const std::string& raw, const SourceLoc& loc) {
    std::string prefix, key = raw;
    if (key.rfind("++", 0) == 0)
      prefix = "++";
    else if (key.rfind("+", 0) == 0)
      prefix = "+";
    key = key.substr(prefix.size());
    try {
      parse_override(key + "=0");
    } catch (const ConfigError& e) {
      throw ConfigError(loc, "'" + raw + "' is not a key path (a.b.c)");
    }
    a.keys.push_back(key);
    a.prefixes.push_back(prefix);
  };
  if (const ConfigNode* g = root.find("grid")) {
    if (!g->is_map()) throw ConfigError(g->loc(), "'grid' must be a map of key: [values]");
    for (const auto& e : g->entries()) {
      Axis a;
      axis_key(a, e.key, e.key_loc);
      for (auto& v : node_values(e.value, e.key)) a.values.push_back({v});
      s.axes.push_back(std::move(a));
    }
  }
  if (const ConfigNode* z = root.find("zip")) {
    std::vector<const ConfigNode*> groups;
    if (z->is_map())
      groups.push_back(z);
    else if (z->is_sequence())
      for (const auto& i : z->items()) groups.push_back(&i);
    else
      throw ConfigError(z->loc(), "'zip' must be a map of key: [values] (or a list of them)");
    for (const ConfigNode* grp : groups) {
      if (!grp->is_map() || grp->entries().empty())
        throw ConfigError(grp->loc(), "a zip group must be a map of key: [values]");
      Axis a;
      std::vector<std::vector<std::string>> lists;
      for (const auto& e : grp->entries()) {
        axis_key(a, e.key, e.key_loc);
        lists.push_back(node_values(e.value, e.key));
        if (lists.back().size() != lists.front().size())
          throw ConfigError(e.value.loc(), "zip: '" + e.key + "' has " +
                                               std::to_string(lists.back().size()) +
                                               " values but '" + grp->entries().front().key +
                                               "' has " + std::to_string(lists.front().size()) +
                                               "; zipped lists must have the same length");
      }
      for (std::size_t i = 0; i < lists.front().size(); ++i) {
        std::vector<std::string> row;
        for (const auto& l : lists) row.push_back(l[i]);
        a.values.push_back(row);
      }
      s.axes.push_back(std::move(a));
    }
  }
  if (const ConfigNode* sd = root.find("seeds")) {
    Axis a;
    a.keys = {"seed"};
    a.prefixes = {""};
    std::vector<std::string> vals;
    if (sd->is_scalar() && !sd->quoted() &&
        std::all_of(sd->text().begin(), sd->text().end(), [](char c) { return std::isdigit(c); }) &&
        !sd->text().empty()) {
      const std::int64_t n = sd->as_int();
      if (n < 1 || n > 100000) throw ConfigError(sd->loc(), "seeds: a count must be 1 to 100000");
      for (std::int64_t i = 0; i < n; ++i) vals.push_back(std::to_string(i));
    } else {
      vals = node_values(*sd, "seeds");
    }
    for (const auto& v : vals) a.values.push_back({v});
    s.axes.push_back(std::move(a));
  }
  if (const ConfigNode* r = root.find("resources")) s.resources = resources_from(*r);
  if (const ConfigNode* pm = root.find("plot_metrics")) {
    if (pm->is_sequence())
      for (const auto& i : pm->items()) s.plot_metrics.push_back(i.as_string());
    else if (pm->is_scalar())
      s.plot_metrics.push_back(pm->text());
    else
      throw ConfigError(pm->loc(), "'plot_metrics' must be a list of metric names or globs");
  }
  // A key may appear in one place only.
  std::vector<std::string> seen;
  for (const auto& c : s.common) seen.push_back(key_of(c));
  for (const auto& a : s.axes)
    for (const auto& k : a.keys) {
      if (std::find(seen.begin(), seen.end(), k) != seen.end())
        throw ConfigError(top, "key '" + k +
                                   "' appears more than once in the sweep spec (overrides, "
                                   "grid, zip, seeds)");
      seen.push_back(k);
    }
  return s;
}

void apply_cli(SweepSpec& spec, const std::vector<std::string>& args) {
  for (const auto& arg : args) {
    const Parts p = split_override(arg);
    bool sweep = false;
    std::vector<std::string> vals;
    if (p.has_value && p.prefix != "~") vals = sweep_values(p.value, arg, &sweep);
    // Where does the key live now?
    auto common_it = std::find_if(spec.common.begin(), spec.common.end(),
                                  [&](const std::string& c) { return key_of(c) == p.key; });
    auto axis_it = std::find_if(spec.axes.begin(), spec.axes.end(), [&](const Axis& a) {
      return std::find(a.keys.begin(), a.keys.end(), p.key) != a.keys.end();
    });
    if (axis_it != spec.axes.end() && axis_it->keys.size() > 1)
      throw ConfigError(at_override(arg), "'" + p.key +
                                              "' is part of a zip group in the spec; "
                                              "change the spec file to change it");
    if (!sweep) {
      if (axis_it != spec.axes.end()) spec.axes.erase(axis_it);
      if (common_it != spec.common.end())
        *common_it = arg;
      else
        spec.common.push_back(arg);
      continue;
    }
    if (p.prefix == "~") throw ConfigError(at_override(arg), "a delete (~key) cannot be swept");
    Axis a;
    a.keys = {p.key};
    a.prefixes = {p.prefix};
    for (auto& v : vals) a.values.push_back({v});
    if (common_it != spec.common.end()) spec.common.erase(common_it);
    if (axis_it != spec.axes.end())
      *axis_it = std::move(a);
    else
      spec.axes.push_back(std::move(a));
  }
}

SweepSpec spec_from_args(const fs::path& target, const std::vector<std::string>& args) {
  SweepSpec s;
  if (is_spec_file(target)) {
    s = load_spec(target);
  } else {
    s.base = fs::weakly_canonical(fs::absolute(target));
  }
  apply_cli(s, args);
  return s;
}

std::string default_name(const SweepSpec& spec) {
  if (!spec.name.empty()) return sanitize(spec.name);
  if (!spec.spec_file.empty()) return sanitize(spec.spec_file.stem().string());
  std::string key;
  for (const auto& c : spec.common) key += c + '\n';
  for (const auto& a : spec.axes) {
    key += "|";
    for (std::size_t k = 0; k < a.keys.size(); ++k) key += a.prefixes[k] + a.keys[k] + ";";
    for (const auto& row : a.values)
      for (const auto& v : row) key += v + ";";
  }
  return sanitize(spec.base.stem().string()) + "-" + hash_hex(key).substr(0, 8);
}

std::size_t job_count(const SweepSpec& spec) {
  std::size_t n = 1;
  std::string sizes;
  for (const auto& a : spec.axes) sizes += (sizes.empty() ? "" : " x ") + std::to_string(a.size());
  // Checked as it multiplies, so that a product beyond the limit (or beyond size_t) is an error
  // rather than a huge allocation in expand() or a count that wrapped around.
  for (const auto& a : spec.axes) {
    if (a.size() != 0 && n > kMaxJobs / a.size())
      throw ConfigError("the sweep has more than " + std::to_string(kMaxJobs) +
                        " jobs (its axes have " + sizes + " values)");
    n *= a.size();
  }
  return n;
}

std::string job_dir_name(std::size_t index, std::size_t count) {
  std::size_t width = 4;
  for (std::size_t c = count > 0 ? count - 1 : 0, d = 1; c >= 10; c /= 10)
    width = std::max(width, ++d);
  std::string s = std::to_string(index);
  return std::string(s.size() < width ? width - s.size() : 0, '0') + s;
}

std::vector<Job> expand(const SweepSpec& spec) {
  const std::size_t n = job_count(spec);
  std::vector<Job> jobs(n);
  for (std::size_t i = 0; i < n; ++i) {
    Job& j = jobs[i];
    j.index = i;
    j.dir = job_dir_name(i, n);
    j.overrides = spec.common;
    // Mixed radix, last axis fastest.
    std::vector<std::size_t> pos(spec.axes.size());
    std::size_t rest = i;
    for (std::size_t a = spec.axes.size(); a-- > 0;) {
      pos[a] = rest % spec.axes[a].size();
      rest /= spec.axes[a].size();
    }
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      const Axis& ax = spec.axes[a];
      for (std::size_t k = 0; k < ax.keys.size(); ++k) {
        const std::string& v = ax.values[pos[a]][k];
        j.overrides.push_back(ax.prefixes[k] + ax.keys[k] + "=" + v);
        j.values.emplace_back(ax.keys[k], v);
      }
    }
  }
  return jobs;
}

Sweep make_sweep(const SweepSpec& spec, const fs::path& out_dir, const fs::path& runner) {
  Sweep s;
  s.name = default_name(spec);
  s.root = fs::weakly_canonical(fs::absolute(out_dir)) / s.name;
  s.base = spec.base;
  s.spec_file = spec.spec_file;
  s.runner = runner;
  s.common = spec.common;
  for (const auto& a : spec.axes) {
    for (const auto& k : a.keys) {
      s.params.push_back(k);
      if (k == "seed") s.seed_param = "seed";
    }
    s.axes.push_back({a.keys, a.size()});
  }
  s.jobs = expand(spec);
  s.resources = spec.resources;
  s.plot_metrics = spec.plot_metrics;
  return s;
}

json Sweep::to_json() const {
  json j = json::object();
  j["format"] = "skillab-sweep/1";
  j["name"] = name;
  j["base"] = base.string();
  j["spec_file"] = spec_file.empty() ? json() : json(spec_file.string());
  j["runner"] = runner.string();
  j["common"] = common;
  j["params"] = params;
  json ax = json::array();
  for (const auto& a : axes) ax.push_back(json{{"keys", a.keys}, {"size", a.size}});
  j["axes"] = ax;
  j["seed_param"] = seed_param.empty() ? json() : json(seed_param);
  j["resources"] = resources.to_json();
  j["plot_metrics"] = plot_metrics;
  json js = json::array();
  for (const auto& job : jobs) {
    json vals = json::object();
    for (const auto& [k, v] : job.values) vals[k] = v;
    js.push_back(
        json{{"job", job.index}, {"dir", job.dir}, {"overrides", job.overrides}, {"values", vals}});
  }
  j["jobs"] = js;
  return j;
}

Sweep Sweep::from_json(const json& j, const fs::path& root) {
  if (string_or(j, "format") != "skillab-sweep/1")
    throw std::runtime_error(root.string() + "/sweep.json is not a skillab sweep manifest");
  Sweep s;
  s.root = root;
  s.name = string_or(j, "name");
  s.base = string_or(j, "base");
  s.spec_file = string_or(j, "spec_file");
  s.runner = string_or(j, "runner");
  auto strings = [](const json& o, const char* k) {
    std::vector<std::string> v;
    if (const auto a = o.find(k); a != o.end() && a->is_array())
      for (const auto& i : *a) v.push_back(i.get<std::string>());
    return v;
  };
  s.common = strings(j, "common");
  s.params = strings(j, "params");
  s.plot_metrics = strings(j, "plot_metrics");
  if (const auto a = j.find("axes"); a != j.end() && a->is_array())
    for (const auto& i : *a) {
      AxisInfo info;
      info.keys = strings(i, "keys");
      info.size = static_cast<std::size_t>(number_or(i, "size", 0));
      s.axes.push_back(info);
    }
  s.seed_param = string_or(j, "seed_param");
  if (const auto r = j.find("resources"); r != j.end()) s.resources = Resources::from_json(*r);
  const auto js = j.find("jobs");
  if (js == j.end() || !js->is_array())
    throw std::runtime_error(root.string() + "/sweep.json has no jobs");
  for (const auto& o : *js) {
    Job job;
    job.index = static_cast<std::size_t>(number_or(o, "job", static_cast<double>(s.jobs.size())));
    job.dir = string_or(o, "dir");
    job.overrides = strings(o, "overrides");
    if (const auto v = o.find("values"); v != o.end() && v->is_object())
      for (const auto& [k, val] : v->items()) job.values.emplace_back(k, val.get<std::string>());
    if (job.index != s.jobs.size() || job.dir.empty() || job.dir.find('/') != std::string::npos)
      throw std::runtime_error(root.string() + "/sweep.json: job " + std::to_string(s.jobs.size()) +
                               " is malformed");
    s.jobs.push_back(std::move(job));
  }
  return s;
}

Sweep Sweep::load(const fs::path& root) {
  const fs::path m = root / "sweep.json";
  if (!fs::is_regular_file(m))
    throw std::runtime_error(root.string() + " is not a sweep directory (no sweep.json)");
  return from_json(load_json(m), fs::weakly_canonical(fs::absolute(root)));
}

std::string describe(const Sweep& s) {
  std::ostringstream o;
  o << "sweep " << s.name << ": " << s.jobs.size() << (s.jobs.size() == 1 ? " run" : " runs");
  if (!s.axes.empty()) {
    o << " (";
    for (std::size_t a = 0; a < s.axes.size(); ++a) {
      o << (a ? " x " : "");
      for (std::size_t k = 0; k < s.axes[a].keys.size(); ++k)
        o << (k ? "+" : "") << s.axes[a].keys[k];
      o << " " << s.axes[a].size;
    }
    o << ")";
  }
  o << "\n  base:     " << s.base.string() << "\n";
  if (!s.spec_file.empty()) o << "  spec:     " << s.spec_file.string() << "\n";
  o << "  out:      " << s.root.string() << "\n";
  if (!s.common.empty()) {
    o << "  common:  ";
    for (const auto& c : s.common) o << " " << c;
    o << "\n";
  }
  for (const auto& j : s.jobs) {
    o << j.dir;
    for (std::size_t i = s.common.size(); i < j.overrides.size(); ++i) o << "  " << j.overrides[i];
    o << "\n";
  }
  return o.str();
}

}  // namespace skillab::sweep
