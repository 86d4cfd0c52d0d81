// Slurm resources of a sweep: read from a spec's `resources` map (unknown keys rejected with the
// nearest known one suggested), merged with the command line's, and kept in the manifest.
#include <algorithm>

#include "skillab/config.hpp"
#include "skillab/sweep/spec.hpp"
#include "values.hpp"

namespace skillab::sweep {

namespace detail {

Resources resources_from(const ConfigNode& n) {
  if (!n.is_map()) throw ConfigError(n.loc(), "'resources' must be a map");
  Resources r;
  for (const auto& e : n.entries()) {
    std::string k = e.key;
    std::replace(k.begin(), k.end(), '-', '_');
    const ConfigNode& v = e.value;
    auto str = [&]() -> std::string {
      if (!v.is_scalar()) throw ConfigError(v.loc(), "resources." + e.key + " must be a scalar");
      return v.text();
    };
    auto positive = [&]() -> int {
      const std::int64_t i = v.as_int();
      if (i < 0 || i > 1000000)
        throw ConfigError(v.loc(), "resources." + e.key + " must be a non-negative integer");
      return static_cast<int>(i);
    };
    if (k == "partition")
      r.partition = str();
    else if (k == "time")
      r.time = str();
    else if (k == "mem")
      r.mem = str();
    else if (k == "account")
      r.account = str();
    else if (k == "qos")
      r.qos = str();
    else if (k == "gres")
      r.gres = str();
    else if (k == "constraint")
      r.constraint = str();
    else if (k == "cpus_per_task")
      r.cpus_per_task = positive();
    else if (k == "max_parallel")
      r.max_parallel = positive();
    else if (k == "extra") {
      if (v.is_scalar())
        r.extra.push_back(v.text());
      else if (v.is_sequence())
        for (const auto& i : v.items()) r.extra.push_back(i.as_string());
      else
        throw ConfigError(v.loc(), "resources.extra must be a list of sbatch options");
    } else {
      static const std::vector<std::string> known = {
          "partition", "time",       "mem",           "account",      "qos",
          "gres",      "constraint", "cpus_per_task", "max_parallel", "extra"};
      const std::string near = nearest_word(k, known);
      throw ConfigError(e.key_loc, "unknown key '" + e.key + "' in resources" +
                                       (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
  }
  return r;
}

}  // namespace detail

void Resources::merge(const Resources& o) {
  auto s = [](std::string& a, const std::string& b) {
    if (!b.empty()) a = b;
  };
  s(partition, o.partition);
  s(time, o.time);
  s(mem, o.mem);
  s(account, o.account);
  s(qos, o.qos);
  s(gres, o.gres);
  s(constraint, o.constraint);
  if (o.cpus_per_task) cpus_per_task = o.cpus_per_task;
  if (o.max_parallel) max_parallel = o.max_parallel;
  for (const auto& e : o.extra) extra.push_back(e);
}

json Resources::to_json() const {
  json j = json::object();
  auto s = [&](const char* k, const std::string& v) {
    if (!v.empty()) j[k] = v;
  };
  s("partition", partition);
  s("time", time);
  s("mem", mem);
  s("account", account);
  s("qos", qos);
  s("gres", gres);
  s("constraint", constraint);
  if (cpus_per_task) j["cpus_per_task"] = cpus_per_task;
  if (max_parallel) j["max_parallel"] = max_parallel;
  if (!extra.empty()) j["extra"] = extra;
  return j;
}

Resources Resources::from_json(const json& j) {
  Resources r;
  r.partition = string_or(j, "partition");
  r.time = string_or(j, "time");
  r.mem = string_or(j, "mem");
  r.account = string_or(j, "account");
  r.qos = string_or(j, "qos");
  r.gres = string_or(j, "gres");
  r.constraint = string_or(j, "constraint");
  r.cpus_per_task = static_cast<int>(number_or(j, "cpus_per_task", 0));
  r.max_parallel = static_cast<int>(number_or(j, "max_parallel", 0));
  if (const auto e = j.find("extra"); e != j.end() && e->is_array())
    for (const auto& i : *e) r.extra.push_back(i.get<std::string>());
  return r;
}

}  // namespace skillab::sweep
