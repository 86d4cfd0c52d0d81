// Small file and text helpers used by every part that writes run outputs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include "skillab/export.hpp"

namespace skillab {

/// Writes `content` to `path` whole: a temporary file beside it, flushed, then renamed over it, so
/// a killed process never leaves a half-written file. Creates parent directories. Throws
/// std::runtime_error.
SKILLAB_EXPORT void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Reads a whole file. Throws std::runtime_error naming the path.
SKILLAB_EXPORT std::string read_file(const std::filesystem::path& path);

/// Binary helpers for save()/load() of plugin states: little-endian PODs and length-prefixed
/// blocks. Readers throw std::runtime_error("truncated ...") when the stream ends early.
SKILLAB_EXPORT void write_u64(std::ostream& out, std::uint64_t v);
SKILLAB_EXPORT std::uint64_t read_u64(std::istream& in);
SKILLAB_EXPORT void write_f64(std::ostream& out, double v);
SKILLAB_EXPORT double read_f64(std::istream& in);
SKILLAB_EXPORT void write_string(std::ostream& out, std::string_view s);
SKILLAB_EXPORT std::string read_string(std::istream& in, std::size_t max_size = 1 << 20);
SKILLAB_EXPORT void write_doubles(std::ostream& out, const double* data, std::size_t n);
SKILLAB_EXPORT void read_doubles(std::istream& in, double* data, std::size_t n);
/// Bytes left to read in `in` (a state being loaded), or the largest value when the stream cannot
/// tell. A state's reader compares the sizes it claims with it before allocating for them.
SKILLAB_EXPORT std::uint64_t remaining_bytes(std::istream& in);
/// Writes a header (tag + version) and checks it on read: "not a <tag> state" / "version N,
/// expected M".
SKILLAB_EXPORT void write_header(std::ostream& out, std::string_view tag, std::uint64_t version);
SKILLAB_EXPORT void read_header(std::istream& in, std::string_view tag, std::uint64_t version);

/// `s` with &, <, > and " escaped, for HTML text and attribute values.
SKILLAB_EXPORT std::string html_escape(std::string_view s);
/// `s` as one CSV field (RFC 4180): unchanged unless it holds a comma, a double quote, a CR or a
/// LF; then in double quotes with every double quote doubled.
SKILLAB_EXPORT std::string csv_field(std::string_view s);

/// FNV-1a 64-bit hash of bytes (hash.hpp), as 16 hex digits (for cache keys and file checks).
SKILLAB_EXPORT std::string hash_hex(std::string_view bytes);

/// The shortest text that reads back as the same double ("3", "0.3", "1e+300"); "nan", "inf" and
/// "-inf" for the non-finite (for tables and messages; JSON writes those as null).
SKILLAB_EXPORT std::string format_number(double v);

}  // namespace skillab
