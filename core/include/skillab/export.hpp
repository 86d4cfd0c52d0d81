// Which declarations of the kernel (libskillab) are part of its binary interface. The library is
// built with hidden symbol visibility; SKILLAB_EXPORT marks what plugins, the pipeline, the sweep,
// the `skillab` program and the Python module call. Everything else stays inside the library.
#pragma once

#define SKILLAB_EXPORT __attribute__((visibility("default")))
