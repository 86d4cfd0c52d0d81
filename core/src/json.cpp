// Reading and writing JSON with nlohmann-json (see json.hpp).
#include "skillab/json.hpp"

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "skillab/io.hpp"

namespace skillab {

namespace {

// NaN, Infinity and -Infinity outside strings replaced by null. `shifts` records, for each
// replacement, where it ends in the new text and in the old one, so that an error position in
// the new text maps back to the old.
struct Cleaned {
  std::string text;
  std::vector<std::pair<std::size_t, std::size_t>> shifts;  // (end in new, end in old)
  std::size_t original_index(std::size_t p) const {
    std::size_t new_end = 0, old_end = 0;
    for (const auto& [n, o] : shifts) {
      if (n > p) break;
      new_end = n;
      old_end = o;
    }
    return p - new_end + old_end;
  }
};

Cleaned replace_non_finite(std::string_view t) {
  Cleaned c;
  c.text.reserve(t.size());
  bool in_string = false;
  for (std::size_t i = 0; i < t.size();) {
    const char ch = t[i];
    if (in_string) {
      c.text += ch;
      if (ch == '\\' && i + 1 < t.size()) {
        c.text += t[i + 1];
        i += 2;
        continue;
      }
      if (ch == '"') in_string = false;
      ++i;
      continue;
    }
    if (ch == '"') in_string = true;
    std::size_t word = 0;
    for (const std::string_view w : {"NaN", "Infinity", "-Infinity"})
      if (t.substr(i, w.size()) == w) word = w.size();
    if (word) {
      c.text += "null";
      i += word;
      c.shifts.emplace_back(c.text.size(), i);
      continue;
    }
    c.text += ch;
    ++i;
  }
  return c;
}

// Line and column (1-based) of byte `p` of `t`.
std::pair<std::size_t, std::size_t> line_column(std::string_view t, std::size_t p) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < p && i < t.size(); ++i) {
    if (t[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

// nlohmann's message without its "[json.exception.parse_error.101] parse error at line 3,
// column 8: " prefix (the position is given in our own form).
std::string bare_message(const std::string& what) {
  std::string m = what;
  if (const auto b = m.find("] "); m.rfind("[json.exception", 0) == 0 && b != std::string::npos)
    m = m.substr(b + 2);
  if (m.rfind("parse error", 0) == 0)
    if (const auto c = m.find(": "); c != std::string::npos) m = m.substr(c + 2);
  return m;
}

void dump_to(std::string& out, const json& j, int indent, int depth) {
  auto newline = [&](int d) {
    if (indent < 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(indent * d), ' ');
  };
  if (j.is_object()) {
    if (j.empty()) {
      out += "{}";
      return;
    }
    out += '{';
    bool first = true;
    for (const auto& [k, v] : j.items()) {
      if (!first) out += indent < 0 ? ", " : ",";
      first = false;
      newline(depth + 1);
      out += json(k).dump(-1, ' ', false, json::error_handler_t::replace);
      out += ": ";
      dump_to(out, v, indent, depth + 1);
    }
    newline(depth);
    out += '}';
  } else if (j.is_array()) {
    if (j.empty()) {
      out += "[]";
      return;
    }
    bool flat = true;
    for (const auto& v : j) flat = flat && !v.is_structured();
    out += '[';
    bool first = true;
    for (const auto& v : j) {
      if (!first) out += flat || indent < 0 ? ", " : ",";
      first = false;
      if (!flat) newline(depth + 1);
      dump_to(out, v, indent, depth + 1);
    }
    if (!flat) newline(depth);
    out += ']';
  } else {
    // Scalars: nlohmann's text (shortest round-trip doubles, NaN and Infinity as null).
    out += j.dump(-1, ' ', false, json::error_handler_t::replace);
  }
}

}  // namespace

json parse_json(std::string_view text, const std::string& source) {
  const Cleaned c = replace_non_finite(text);
  try {
    return json::parse(c.text);
  } catch (const json::parse_error& e) {
    // e.byte: 1-based index of the last character read (size + 1 at the end of the input).
    std::size_t p = e.byte > 0 ? e.byte - 1 : 0;
    // A token ended by a newline is reported on the next line; point at the token instead.
    if (p < c.text.size() && p > 0 && c.text[p] == '\n') --p;
    const auto [line, col] = line_column(text, c.original_index(p));
    throw JsonError(source + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " +
                    bare_message(e.what()));
  } catch (const json::exception& e) {
    throw JsonError(source + ": " + bare_message(e.what()));
  }
}

json load_json(const std::filesystem::path& path) {
  return parse_json(read_file(path), path.string());
}

std::string dump_json(const json& j, int indent) {
  std::string out;
  dump_to(out, j, indent, 0);
  if (indent >= 0) out += '\n';
  return out;
}

double number_or(const json& j, std::string_view key, double fallback) {
  if (!j.is_object()) return fallback;
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : fallback;
}

double number_or_nan(const json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

std::string string_or(const json& j, std::string_view key, const std::string& fallback) {
  if (!j.is_object()) return fallback;
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : fallback;
}

}  // namespace skillab
