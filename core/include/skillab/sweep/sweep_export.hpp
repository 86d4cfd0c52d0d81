// Which declarations of the sweep (libskillab_sweep) are part of its binary interface: what the
// `skillab sweep` command calls. The library is built with hidden symbol visibility; its own tests
// link the static archive of the same objects and see everything.
#pragma once

#define SKILLAB_SWEEP_EXPORT __attribute__((visibility("default")))
