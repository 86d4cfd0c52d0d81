// Which declarations of the pipeline (libskillab_pipeline) are part of its binary interface: what
// the `skillab` program and the Python module call. The library is built with hidden symbol
// visibility; its own tests link the static archive of the same objects and see everything.
#pragma once

#define SKILLAB_PIPELINE_EXPORT __attribute__((visibility("default")))
