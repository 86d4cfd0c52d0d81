// ConfigReader: typed, range-checked reading of one config section, with unknown-key detection.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "skillab/config.hpp"
#include "skillab/io.hpp"

namespace skillab {

namespace {
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

std::string nearest_word(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  // Accept up to a third of the word's length in edits (at least 2), or a prefix match.
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  if (best_d <= limit) return best;
  for (const auto& c : candidates)
    if (!word.empty() && (c.rfind(word, 0) == 0 || word.rfind(c, 0) == 0)) return c;
  return "";
}

ConfigReader::ConfigReader(const ConfigNode& section, std::string path)
    : ConfigReader(&section, std::move(path)) {}

ConfigReader::ConfigReader(const ConfigNode* section, std::string path)
    : section_(section), path_(std::move(path)) {
  if (section_ && !section_->is_map() && !section_->is_null())
    throw ConfigError(section_->loc(),
                      "section '" + path_ + "' must be a map, got " + section_->type_name());
}

void ConfigReader::fail(std::string_view key, const std::string& message) const {
  const ConfigNode* v = section_ ? section_->find(key) : nullptr;
  const SourceLoc loc = v ? v->loc() : (section_ ? section_->loc() : SourceLoc{});
  throw ConfigError(loc, path_ + "." + std::string(key) + ": " + message);
}

const ConfigNode* ConfigReader::value(std::string_view key) {
  allow(key);
  if (!section_) return nullptr;
  const ConfigNode* v = section_->find(key);
  if (v && v->is_null()) return nullptr;  // `key:` with no value reads as the default
  return v;
}

void ConfigReader::allow(std::string_view key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
}

bool ConfigReader::has(std::string_view key) const { return section_ && section_->find(key); }

void ConfigReader::check_bounds(std::string_view key, const ConfigNode& node, double v,
                                const Bounds& b) const {
  const bool low = b.min_open ? !(v > b.min) : !(v >= b.min);
  const bool high = b.max_open ? !(v < b.max) : !(v <= b.max);
  if (!low && !high) return;
  std::string range;
  if (std::isfinite(b.min) && std::isfinite(b.max))
    range = std::string(b.min_open ? "(" : "[") + format_number(b.min) + ", " +
            format_number(b.max) + (b.max_open ? ")" : "]");
  else if (std::isfinite(b.min))
    range = std::string(b.min_open ? "> " : ">= ") + format_number(b.min);
  else
    range = std::string(b.max_open ? "< " : "<= ") + format_number(b.max);
  throw ConfigError(node.loc(), path_ + "." + std::string(key) + ": value " + node.text() +
                                    " is out of range (must be " + range + ")");
}

void ConfigReader::check_finite(std::string_view key, const ConfigNode& node, double v) const {
  if (std::isfinite(v)) return;
  throw ConfigError(node.loc(), path_ + "." + std::string(key) + ": value " + node.text() +
                                    " is not a finite number");
}

void ConfigReader::check_int_range(std::string_view key, const ConfigNode& node,
                                   std::int64_t v) const {
  constexpr std::int64_t lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  if (v >= lo && v <= hi) return;
  throw ConfigError(node.loc(), path_ + "." + std::string(key) + ": value " + node.text() +
                                    " is out of range (an integer from " + std::to_string(lo) +
                                    " to " + std::to_string(hi) + " is expected here)");
}

double ConfigReader::number(std::string_view key, double fallback, Bounds bounds) {
  const ConfigNode* v = value(key);
  if (!v) return fallback;
  double x;
  try {
    x = v->as_double();
  } catch (const ConfigError&) {
    fail(key, "expected a number, got " + v->type_name() +
                  (v->is_scalar() ? " '" + v->text() + "'" : ""));
  }
  check_finite(key, *v, x);
  check_bounds(key, *v, x, bounds);
  return x;
}

std::int64_t ConfigReader::integer(std::string_view key, std::int64_t fallback, Bounds bounds) {
  const ConfigNode* v = value(key);
  if (!v) return fallback;
  std::int64_t x;
  try {
    x = v->as_int();
  } catch (const ConfigError&) {
    fail(key, "expected an integer, got " + v->type_name() +
                  (v->is_scalar() ? " '" + v->text() + "'" : ""));
  }
  check_bounds(key, *v, static_cast<double>(x), bounds);
  return x;
}

bool ConfigReader::flag(std::string_view key, bool fallback) {
  const ConfigNode* v = value(key);
  if (!v) return fallback;
  try {
    return v->as_bool();
  } catch (const ConfigError&) {
    fail(key, "expected true or false, got " + v->type_name() +
                  (v->is_scalar() ? " '" + v->text() + "'" : ""));
  }
}

std::string ConfigReader::text(std::string_view key, std::string fallback,
                               const std::vector<std::string>& choices) {
  const ConfigNode* v = value(key);
  if (!v) return fallback;
  if (!v->is_scalar()) fail(key, "expected a string, got " + v->type_name());
  const std::string s = v->text();
  if (!choices.empty() && std::find(choices.begin(), choices.end(), s) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    const std::string near = nearest_word(s, choices);
    fail(key, "'" + s + "' is not one of: " + list +
                  (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  }
  return s;
}

std::vector<double> ConfigReader::numbers(std::string_view key, std::vector<double> fallback,
                                          std::size_t size, Bounds bounds) {
  const ConfigNode* v = value(key);
  if (!v) return fallback;
  if (!v->is_sequence()) fail(key, "expected a list of numbers, got " + v->type_name());
  if (size && v->items().size() != size)
    fail(key,
         "expected " + std::to_string(size) + " numbers, got " + std::to_string(v->items().size()));
  std::vector<double> out;
  for (const auto& item : v->items()) {
    const double x = item.as_double();
    check_finite(key, item, x);
    check_bounds(key, item, x, bounds);
    out.push_back(x);
  }
  return out;
}

std::vector<std::int64_t> ConfigReader::integers(std::string_view key,
                                                 std::vector<std::int64_t> fallback,
                                                 std::size_t size, Bounds bounds) {
  const ConfigNode* v = value(key);
  if (!v) return fallback;
  if (!v->is_sequence()) fail(key, "expected a list of integers, got " + v->type_name());
  if (size && v->items().size() != size)
    fail(key, "expected " + std::to_string(size) + " integers, got " +
                  std::to_string(v->items().size()));
  std::vector<std::int64_t> out;
  for (const auto& item : v->items()) {
    const std::int64_t x = item.as_int();
    check_bounds(key, item, static_cast<double>(x), bounds);
    out.push_back(x);
  }
  return out;
}

int ConfigReader::int_value(std::string_view key, int fallback, Bounds bounds) {
  const std::int64_t x = integer(key, fallback, bounds);
  if (const ConfigNode* v = section_ ? section_->find(key) : nullptr; v && !v->is_null())
    check_int_range(key, *v, x);
  return static_cast<int>(x);
}

std::vector<int> ConfigReader::int_values(std::string_view key, std::vector<int> fallback,
                                          std::size_t size, Bounds bounds) {
  const std::vector<std::int64_t> x =
      integers(key, std::vector<std::int64_t>(fallback.begin(), fallback.end()), size, bounds);
  const ConfigNode* v = section_ ? section_->find(key) : nullptr;
  std::vector<int> out;
  out.reserve(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (v && v->is_sequence() && i < v->items().size()) check_int_range(key, v->items()[i], x[i]);
    out.push_back(static_cast<int>(x[i]));
  }
  return out;
}

const ConfigNode* ConfigReader::child(std::string_view key) { return value(key); }

void ConfigReader::finish() const {
  if (!section_ || !section_->is_map()) return;
  for (const auto& e : section_->entries()) {
    if (std::find(known_.begin(), known_.end(), e.key) != known_.end()) continue;
    const std::string near = nearest_word(e.key, known_);
    std::string msg = "unknown key '" + e.key + "' in section '" + path_ + "'";
    if (!near.empty()) msg += " (did you mean '" + near + "'?)";
    throw ConfigError(e.key_loc, msg);
  }
}

}  // namespace skillab
