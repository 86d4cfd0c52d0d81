// The error of bad command-line usage or input found after parsing (exit code 2, main.cpp), in a
// header of its own so that code shared with the fuzz targets can throw it without CLI11.
#pragma once

#include <stdexcept>

namespace skillab::cli {

/// Bad command-line usage found after parsing (exit code 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace skillab::cli
