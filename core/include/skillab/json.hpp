// The one JSON of skillab: nlohmann-json's ordered_json (objects keep their keys in the order they
// were set or read), with a reader whose errors name file, line and column, and a writer that
// keeps arrays of numbers on one line. Every JSON file skillab writes (summary.json, skill.json,
// abstraction.json, sweep.json, status.json) goes through dump_json().
//
// Numbers: a double is written as the shortest text that reads back as the same double ("0.3",
// not "0.29999999999999999"). JSON has no NaN or Infinity: a non-finite number is written as
// null, and each file's documentation says which fields can be null and why (usually "not
// measured"). Readers take null in a number field as NaN (number_or_nan()).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include "skillab/export.hpp"

namespace skillab {

using json = nlohmann::ordered_json;

/// A JSON syntax error; what() is "<source>:<line>:<column>: <message>".
class SKILLAB_EXPORT JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses a whole JSON text (RFC 8259). The words NaN, Infinity and -Infinity outside strings,
/// which Python's json module and skillab's sweep files before nlohmann-json wrote, are read as
/// null, so old files still load. `source` names the text in error messages. Throws JsonError.
SKILLAB_EXPORT json parse_json(std::string_view text, const std::string& source = "<json>");

/// Reads and parses a file. Throws JsonError (syntax, named by the path) or std::runtime_error
/// (unreadable).
SKILLAB_EXPORT json load_json(const std::filesystem::path& path);

/// The text of `j`: `indent` spaces per level (< 0: one line), arrays whose items are all scalars
/// on one line, numbers shortest round-trip, non-finite numbers as null, a final newline when
/// indented. Invalid UTF-8 in strings is replaced by U+FFFD rather than refused.
SKILLAB_EXPORT std::string dump_json(const json& j, int indent = 2);

/// Member `key` of object `j` as a number, or `fallback` when `j` is not an object or the member
/// is absent, null or not a number (pass NaN to read null as "not measured").
SKILLAB_EXPORT double number_or(const json& j, std::string_view key, double fallback);
/// `j` as a number: NaN when it is null (how a non-finite number is written). Throws
/// json::type_error for other types.
SKILLAB_EXPORT double number_or_nan(const json& j);
/// Member `key` of object `j` as a string, or `fallback` when absent or not a string.
SKILLAB_EXPORT std::string string_or(const json& j, std::string_view key,
                                     const std::string& fallback = "");

}  // namespace skillab
