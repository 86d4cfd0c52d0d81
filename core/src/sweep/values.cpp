// The syntax of a sweep value: comma lists at the top level, range(start, stop, step), YAML
// quoting and flow text (values.hpp), and sweep_values(), which turns one override's value into
// the values it sweeps.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "skillab/compose.hpp"
#include "skillab/sweep/spec.hpp"
#include "values.hpp"

namespace skillab::sweep {

namespace detail {

SourceLoc at_override(const std::string& text) {
  SourceLoc l;
  l.override = text;
  return l;
}

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split_top_level(const std::string& s) {
  std::vector<std::string> parts;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote) {
      cur += c;
      if (c == '\\' && quote == '"' && i + 1 < s.size()) {
        cur += s[++i];
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{' || c == '(') {
      ++depth;
    } else if (c == ']' || c == '}' || c == ')') {
      --depth;
    } else if (c == ',' && depth == 0) {
      parts.push_back(trim(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  parts.push_back(trim(cur));
  return parts;
}

bool parse_number(const std::string& s, double& out, bool& integral) {
  const std::string t = trim(s);
  if (t.empty()) return false;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(out)) return false;
  integral = t.find_first_of(".eE") == std::string::npos;
  return true;
}

bool call_form(const std::string& v, const std::string& name, std::string& args) {
  if (v.size() < name.size() + 2 || v.compare(0, name.size(), name) != 0) return false;
  std::size_t i = name.size();
  while (i < v.size() && v[i] == ' ') ++i;
  if (i >= v.size() || v[i] != '(' || v.back() != ')') return false;
  args = v.substr(i + 1, v.size() - i - 2);
  return true;
}

std::vector<std::string> expand_range(const std::string& args, const std::string& where) {
  const std::vector<std::string> a = split_top_level(args);
  if (a.empty() || a.size() > 3 || (a.size() == 1 && a[0].empty()))
    throw ConfigError(at_override(where),
                      "range() takes 1 to 3 numbers: range(stop), "
                      "range(start, stop) or range(start, stop, step)");
  double n[3] = {0, 0, 1};
  bool all_int = true;
  for (std::size_t i = 0; i < a.size(); ++i) {
    bool integral = false;
    double v = 0;
    if (!parse_number(a[i], v, integral))
      throw ConfigError(at_override(where), "range(): '" + a[i] + "' is not a number");
    all_int = all_int && integral;
    n[a.size() == 1 ? 1 : i] = v;
  }
  const double start = n[0], stop = n[1], step = n[2];
  if (step == 0) throw ConfigError(at_override(where), "range(): the step must not be 0");
  const double span = (stop - start) / step;
  // Checked before the conversion to an integer, which a huge or infinite span makes undefined.
  if (span > 1e15) throw ConfigError(at_override(where), "range() has more than 100000 values");
  const long long count = span <= 0 ? 0 : static_cast<long long>(std::ceil(span - 1e-9));
  if (count <= 0)
    throw ConfigError(at_override(where),
                      "range() is empty (stop is excluded: range(0, 3) is 0, 1, 2)");
  if (count > 100000) throw ConfigError(at_override(where), "range() has more than 100000 values");
  std::vector<std::string> out;
  for (long long i = 0; i < count; ++i) {
    const double v = start + static_cast<double>(i) * step;
    if (all_int) {
      out.push_back(std::to_string(static_cast<long long>(std::llround(v))));
    } else {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.12g", v);
      std::string s = buf;
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
      out.push_back(s);
    }
  }
  return out;
}

std::string yaml_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string flow_text(const ConfigNode& n) {
  switch (n.type()) {
    case ConfigNode::Type::Null:
      return "null";
    case ConfigNode::Type::Scalar:
      return n.quoted() || n.text().empty() ? yaml_quote(n.text()) : n.text();
    case ConfigNode::Type::Sequence: {
      std::string s = "[";
      for (std::size_t i = 0; i < n.items().size(); ++i)
        s += (i ? ", " : "") + flow_text(n.items()[i]);
      return s + "]";
    }
    case ConfigNode::Type::Map: {
      std::string s = "{";
      for (std::size_t i = 0; i < n.entries().size(); ++i)
        s += (i ? ", " : "") + n.entries()[i].key + ": " + flow_text(n.entries()[i].value);
      return s + "}";
    }
  }
  return "";
}

}  // namespace detail

using namespace detail;

std::vector<std::string> sweep_values(const std::string& value, const std::string& where,
                                      bool* is_sweep) {
  const std::string v = trim(value);
  std::string args;
  *is_sweep = true;
  if (call_form(v, "range", args)) return expand_range(args, where);
  if (call_form(v, "choice", args)) {
    std::vector<std::string> parts = split_top_level(args);
    for (const auto& p : parts)
      if (p.empty()) throw ConfigError(at_override(where), "choice() has an empty value");
    return parts;
  }
  for (const char* f : {"glob", "interval", "shuffle", "sort", "tag"})
    if (call_form(v, f, args))
      throw ConfigError(at_override(where), std::string(f) +
                                                "() is not supported in sweeps; use "
                                                "a list a,b,c, range() or choice()");
  if (v.empty() || v.front() == '"' || v.front() == '\'') {
    // A quoted value is one value even with commas inside ("a,b").
    const std::vector<std::string> parts = split_top_level(v);
    if (parts.size() == 1) {
      *is_sweep = false;
      return {v};
    }
  }
  std::vector<std::string> parts = split_top_level(v);
  if (parts.size() == 1) {
    *is_sweep = false;
    return parts;
  }
  for (const auto& p : parts)
    if (p.empty())
      throw ConfigError(at_override(where), "empty value in the sweep list '" + value + "'");
  return parts;
}

}  // namespace skillab::sweep
