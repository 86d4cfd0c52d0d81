// Always-on checks of internal invariants (also in Release builds). A failed check is a bug in
// skillab, not in the user's input: it prints where and why, then aborts. User input is checked
// with exceptions that carry a message (ConfigError, std::invalid_argument); the code's own
// assumptions with assert().
#pragma once

#include <cstdio>
#include <cstdlib>

/// Aborts with `msg`, the file and the line when `cond` is false.
#define SKILLAB_CHECK(cond, msg)                                                                   \
  do {                                                                                             \
    if (!(cond)) {                                                                                 \
      std::fprintf(stderr, "skillab: internal error at %s:%d: %s (%s)\n", __FILE__, __LINE__, msg, \
                   #cond);                                                                         \
      std::abort();                                                                                \
    }                                                                                              \
  } while (false)
