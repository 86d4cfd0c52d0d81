// The configuration tree: YAML with the source of every node (file, line, column, or the
// command-line override that set it), and ConfigReader, which a plugin uses to read and validate
// its own section.
//
// Configs are immutable once resolved: plugins read them in their constructors and keep typed
// copies.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>
#include "skillab/export.hpp"

namespace skillab {

/// Where a config value came from.
struct SKILLAB_EXPORT SourceLoc {
  std::string file;      ///< YAML file path; empty for overrides and built-in values
  int line = 0;          ///< 1-based; 0 when unknown
  int column = 0;        ///< 1-based; 0 when unknown
  std::string override;  ///< the command-line override that set the value ("a.b=3"), if any
  /// "file:line:column", "override `a.b=3`", or "<built-in>".
  std::string describe() const;
};

/// A user-facing configuration error. `what()` starts with the location.
class SKILLAB_EXPORT ConfigError : public std::runtime_error {
 public:
  ConfigError(const SourceLoc& where, const std::string& message);
  explicit ConfigError(const std::string& message) : std::runtime_error(message) {}
  const SourceLoc& where() const { return where_; }

 private:
  SourceLoc where_;
};

/// Bounds on what one YAML text may cost to read; each is an error (ConfigError naming the file,
/// and the line and column where known, and the limit) rather than unbounded memory or time.
/// Aliases
/// (`*name`) are expanded into copies, so a few lines of nested aliases could otherwise describe
/// billions of nodes.
struct YamlLimits {
  std::size_t max_bytes = 16u << 20;  ///< size of the text (16 MiB)
  std::size_t max_depth = 100;        ///< nesting of maps and lists
  std::size_t max_aliases = 10'000;   ///< alias uses
  std::size_t max_nodes = 1'000'000;  ///< nodes after expanding every alias (keys count too)
};

/// A node of the configuration tree (a YAML value with its source).
class SKILLAB_EXPORT ConfigNode {
 public:
  enum class Type { Null, Scalar, Sequence, Map };
  struct Entry;  // key, key location, value

  ConfigNode() = default;
  static ConfigNode scalar(std::string value, SourceLoc loc = {}, bool quoted = false);
  static ConfigNode map(SourceLoc loc = {});
  static ConfigNode sequence(SourceLoc loc = {});

  /// Parses YAML text; `file` names the source in messages. Throws ConfigError on a syntax error,
  /// a duplicate key or a text beyond `limits`.
  static ConfigNode parse(const std::string& text, const std::string& file,
                          const YamlLimits& limits = {});
  /// Reads and parses a YAML file. Throws ConfigError if it cannot be read or parsed.
  static ConfigNode load_file(const std::string& path, const YamlLimits& limits = {});
  /// Parses one override value (YAML flow syntax: `3`, `[1, 2]`, `{a: 1}`); every node gets `loc`.
  static ConfigNode parse_value(const std::string& text, const SourceLoc& loc);

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::Null; }
  bool is_scalar() const { return type_ == Type::Scalar; }
  bool is_map() const { return type_ == Type::Map; }
  bool is_sequence() const { return type_ == Type::Sequence; }
  const SourceLoc& loc() const { return loc_; }
  void set_loc(const SourceLoc& loc) { loc_ = loc; }
  /// "a scalar", "a map", ... for messages.
  std::string type_name() const;

  // Scalars. Each throws ConfigError naming this node's location on a wrong type.
  const std::string& text() const;  ///< the raw scalar text
  bool quoted() const { return quoted_; }
  double as_double() const;
  std::int64_t as_int() const;
  bool as_bool() const;
  std::string as_string() const;

  // Maps (insertion order kept).
  const std::vector<Entry>& entries() const;
  std::vector<Entry>& entries();
  const ConfigNode* find(std::string_view key) const;
  ConfigNode* find(std::string_view key);
  /// Location of `key` itself (not its value); this node's location if absent.
  SourceLoc key_loc(std::string_view key) const;
  /// Inserts or replaces `key`; a map node is required (a null node becomes a map).
  ConfigNode& set(const std::string& key, ConfigNode value, SourceLoc key_loc = {});
  bool erase(std::string_view key);

  // Sequences.
  const std::vector<ConfigNode>& items() const;
  std::vector<ConfigNode>& items();
  void push_back(ConfigNode value);

  /// Node at a dotted path ("encoder.whitening.max_dim"), or nullptr.
  const ConfigNode* at_path(std::string_view dotted) const;
  /// Deep merge: maps merge key by key, anything else is replaced by `over`.
  void merge(const ConfigNode& over);

  /// Emits this node as block YAML.
  std::string to_yaml() const;

 private:
  Type type_ = Type::Null;
  std::string scalar_;
  bool quoted_ = false;
  std::vector<Entry> entries_;
  std::vector<ConfigNode> items_;
  SourceLoc loc_;
};

struct ConfigNode::Entry {
  std::string key;
  SourceLoc key_loc;
  ConfigNode value;
};

/// Closest candidate to `word` by edit distance, or "" if none is reasonably close.
SKILLAB_EXPORT std::string nearest_word(std::string_view word,
                                        const std::vector<std::string>& candidates);

/// Numeric bounds for ConfigReader; open bounds exclude the limit itself.
struct Bounds {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  bool max_open = false;
  static Bounds any() { return {}; }
  static Bounds at_least(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, false};
  }
  static Bounds positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Bounds range(double lo, double hi) { return {lo, hi, false, false}; }
  /// (lo, hi): both ends excluded.
  static Bounds open(double lo, double hi) { return {lo, hi, true, true}; }
};

/// Reads one config section with defaults, type and range checks, and rejects unknown keys.
///
///     ConfigReader r(section, "encoder");
///     cfg.rate = r.number("mca_rate", 0.01, Bounds::positive());
///     r.finish();  // throws on any key that was never read, suggesting the nearest known key
///
/// Every method throws ConfigError with the file, line and column (or the override) of the bad
/// value.
class SKILLAB_EXPORT ConfigReader {
 public:
  using Bounds = skillab::Bounds;

  /// `section` must be a map or null (an absent section reads as all defaults). `path` names the
  /// section in messages ("encoder", "curiosity.options[1]").
  ConfigReader(const ConfigNode& section, std::string path);
  ConfigReader(const ConfigNode* section, std::string path);

  /// A finite number (`.inf` and values beyond the range of a double are refused).
  double number(std::string_view key, double fallback, Bounds bounds = Bounds::any());
  std::int64_t integer(std::string_view key, std::int64_t fallback, Bounds bounds = Bounds::any());
  bool flag(std::string_view key, bool fallback);
  /// A string; when `choices` is non-empty the value must be one of them.
  std::string text(std::string_view key, std::string fallback,
                   const std::vector<std::string>& choices = {});
  /// A sequence of finite numbers; `size` > 0 requires exactly that many.
  std::vector<double> numbers(std::string_view key, std::vector<double> fallback,
                              std::size_t size = 0, Bounds bounds = Bounds::any());
  std::vector<std::int64_t> integers(std::string_view key, std::vector<std::int64_t> fallback,
                                     std::size_t size = 0, Bounds bounds = Bounds::any());
  /// An integer that must also fit an `int` (cells, counts of steps, sizes): a value beyond
  /// [-2147483648, 2147483647] is refused here, where it is read, with its location, rather than
  /// wrapped where it is used.
  int int_value(std::string_view key, int fallback, Bounds bounds = Bounds::any());
  /// A sequence of integers that each fit an `int` (see int_value).
  std::vector<int> int_values(std::string_view key, std::vector<int> fallback, std::size_t size = 0,
                              Bounds bounds = Bounds::any());
  /// A nested node (map or sequence) if present, else nullptr. Marks the key as known.
  const ConfigNode* child(std::string_view key);
  bool has(std::string_view key) const;
  /// Declares a key as known without reading it (e.g. read by someone else).
  void allow(std::string_view key);

  /// Throws on the first key of the section that no call above named.
  void finish() const;

  const std::string& path() const { return path_; }
  const ConfigNode* section() const { return section_; }

  /// Throws a ConfigError located at `key`'s value (or the section when absent).
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

 private:
  const ConfigNode* value(std::string_view key);
  void check_bounds(std::string_view key, const ConfigNode& node, double v, const Bounds& b) const;
  void check_finite(std::string_view key, const ConfigNode& node, double v) const;
  void check_int_range(std::string_view key, const ConfigNode& node, std::int64_t v) const;

  const ConfigNode* section_;
  std::string path_;
  std::vector<std::string> known_;
};

}  // namespace skillab
