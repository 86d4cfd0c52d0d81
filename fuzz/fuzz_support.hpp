// What the fuzz targets share: splitting one fuzz input into parts, and a scratch directory per
// process where a target writes the parts as the files the reader under test expects.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace skillab::fuzz {

/// The line that separates the parts of an input ("yaml text", "override lines", ...).
inline constexpr std::string_view kSeparator = "\n@@\n";

/// The input split at every kSeparator; at least one part.
inline std::vector<std::string> split_parts(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = all.find(kSeparator, start);
    if (at == std::string_view::npos) break;
    parts.emplace_back(all.substr(start, at - start));
    start = at + kSeparator.size();
  }
  parts.emplace_back(all.substr(start));
  return parts;
}

/// The lines of `text`, empty ones dropped.
inline std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

/// This process's scratch directory (created on first use, removed at exit).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::string tmpl = (std::filesystem::temp_directory_path() / "skillab-fuzz-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) std::abort();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return std::filesystem::path(tmpl);
  }();
  return dir;
}

/// Writes `content` to `file` (creating its directory), replacing what was there.
inline void write_file(const std::filesystem::path& file, const std::string& content) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  if (!out) std::abort();
}

/// Writes `content` to `file` when `present`, else removes `file` (so a missing file is tested).
inline void write_or_remove(const std::filesystem::path& file, bool present,
                            const std::string& content) {
  if (present) {
    write_file(file, content);
  } else {
    std::error_code ec;
    std::filesystem::remove(file, ec);
  }
}

/// With FUZZ_VERBOSE set, prints why an input was refused (to see how far a seed gets).
inline void refused(const std::exception& e) {
  static const bool verbose = std::getenv("FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
}

}  // namespace skillab::fuzz

// Each target's entry point is LLVMFuzzerTestOneInput; fuzz_corpus_test compiles every target
// once more with FUZZ_ENTRY set to a name of its own, so one test binary can call them all.
#ifndef FUZZ_ENTRY
#define FUZZ_ENTRY LLVMFuzzerTestOneInput
#endif
