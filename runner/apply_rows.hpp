// What `skillab apply` computes, apart from its command line and files: the config's encoder (and
// clusterer) run over the rows of a 2-D array. Shared by cmd_apply.cpp and the fuzz target of
// apply's input (fuzz/fuzz_apply.cpp).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "skillab/components.hpp"
#include "skillab/config.hpp"
#include "skillab/npy.hpp"

namespace skillab::cli {

struct ApplyOptions {
  std::string input;   ///< the input file's name, for messages
  std::string config;  ///< the config file's name, for messages
  bool online = false;
  bool stages = false;  ///< also keep each encoder stage's output
};

struct ApplyOutput {
  std::size_t rows = 0, width = 0;  ///< the shape of `out`
  int out_dim = 0;                  ///< the encoder's J (the input's columns without one)
  std::vector<double> out;          ///< rows × width, row-major
  bool clusterer = false;           ///< the config names a clusterer
  // With ApplyOptions::stages: per stage its name, width and rows × width outputs.
  std::vector<std::string> stage_names;
  std::vector<std::size_t> stage_dim;
  std::vector<std::vector<double>> stage_out;
};

/// Runs the encoder and clusterer of `root` (made by `comps`) over the rows of the array `read`
/// returns (called once the config is known to name one; rows = time): trains online, then
/// (without ApplyOptions::online) applies the final abstraction to every row. Throws UsageError
/// for input the encoder cannot take (naming ApplyOptions::input, the row and column),
/// std::runtime_error for an encoder output that is not finite.
ApplyOutput apply_rows(Components& comps, const ConfigNode& root,
                       const std::function<NpyArray()>& read, const ApplyOptions& opts);

}  // namespace skillab::cli
