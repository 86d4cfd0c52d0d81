// A small JSON value with a strict reader and a writer, for sweep manifests,
// run status files and the summary.json of each run. Objects keep their keys in
// file order (results tables follow it).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace skillab::sweep {

/// A JSON syntax error; what() is "<source>:<line>:<column>: <message>".
class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Json {
 public:
  enum class Type { Null, Bool, Number, String, Array, Object };
  using Member = std::pair<std::string, Json>;

  Json() = default;
  Json(std::nullptr_t) {}
  Json(bool b) : type_(Type::Bool), bool_(b) {}
  Json(double d) : type_(Type::Number), number_(d) {}
  Json(int i) : type_(Type::Number), number_(i) {}
  Json(long i) : type_(Type::Number), number_(static_cast<double>(i)) {}
  Json(long long i) : type_(Type::Number), number_(static_cast<double>(i)) {}
  Json(unsigned long i) : type_(Type::Number), number_(static_cast<double>(i)) {}
  Json(unsigned long long i) : type_(Type::Number), number_(static_cast<double>(i)) {}
  Json(std::string s) : type_(Type::String), string_(std::move(s)) {}
  Json(const char* s) : type_(Type::String), string_(s) {}
  static Json array() {
    Json j;
    j.type_ = Type::Array;
    return j;
  }
  static Json object() {
    Json j;
    j.type_ = Type::Object;
    return j;
  }
  /// An array of strings.
  static Json strings(const std::vector<std::string>& v);

  /// Parses a whole JSON text (RFC 8259; NaN/Infinity are accepted as numbers,
  /// as Python writes them). `source` names the text in error messages.
  static Json parse(std::string_view text, const std::string& source = "<json>");
  /// Reads and parses a file; throws JsonError (syntax) or std::runtime_error
  /// (unreadable).
  static Json load(const std::string& path);

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::Null; }
  bool is_bool() const { return type_ == Type::Bool; }
  bool is_number() const { return type_ == Type::Number; }
  bool is_string() const { return type_ == Type::String; }
  bool is_array() const { return type_ == Type::Array; }
  bool is_object() const { return type_ == Type::Object; }

  // Accessors throw std::runtime_error on a wrong type.
  bool as_bool() const;
  double as_number() const;
  const std::string& as_string() const;
  const std::vector<Json>& items() const;
  const std::vector<Member>& members() const;

  /// Member `key` of an object, or nullptr (also for non-objects).
  const Json* find(std::string_view key) const;
  /// Member `key` as a string / number, or `fallback` when absent or of another
  /// type.
  std::string get_string(std::string_view key, const std::string& fallback = "") const;
  double get_number(std::string_view key, double fallback) const;

  /// Appends to an array (a null value becomes an array).
  Json& push_back(Json v);
  /// Sets member `key` of an object (a null value becomes an object); replaces
  /// an existing member.
  Json& set(const std::string& key, Json v);

  /// Writes JSON; `indent` < 0 writes one line.
  std::string dump(int indent = 2) const;

 private:
  void dump_to(std::string& out, int indent, int depth) const;

  Type type_ = Type::Null;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<Json> items_;
  std::vector<Member> members_;
};

/// Shortest text that reads back as the same double ("3", "0.1", "1e+300");
/// "nan", "inf", "-inf".
std::string format_number(double v);

}  // namespace skillab::sweep
