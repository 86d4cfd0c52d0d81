// Binary helpers for checkpointed state (`skillab run --resume`): a random stream and small
// records, in the little-endian format of skillab/io.hpp.
#pragma once

#include <istream>
#include <ostream>
#include <stdexcept>

#include "skillab/io.hpp"
#include "skillab/rng.hpp"

namespace skillab {

inline void write_rng(std::ostream& out, const Rng& rng) {
  const Rng::State s = rng.state();
  for (auto v : s.s) write_u64(out, v);
  write_f64(out, s.spare);
  write_u64(out, s.has_spare ? 1 : 0);
}

/// Throws std::runtime_error on a truncated stream or an all-zero state (xoshiro's one invalid
/// state, which only corrupt input gives).
inline void read_rng(std::istream& in, Rng& rng) {
  Rng::State s{};
  for (auto& v : s.s) v = read_u64(in);
  s.spare = read_f64(in);
  const std::uint64_t spare = read_u64(in);
  if (spare > 1 || (s.s[0] | s.s[1] | s.s[2] | s.s[3]) == 0)
    throw std::runtime_error("corrupt random generator state");
  s.has_spare = spare == 1;
  rng.set_state(s);
}

}  // namespace skillab
