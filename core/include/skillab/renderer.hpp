// The renderer interface: turns a SceneView into the observation vector x(t).
#pragma once

#include <istream>
#include <ostream>
#include <stdexcept>

#include <Eigen/Core>

#include "skillab/export.hpp"
#include "skillab/plugin.hpp"
#include "skillab/scene.hpp"

namespace skillab {

/// Layout of an observation: `cameras` gray images of width x height, concatenated camera after
/// camera, each row-major with the top row first, values in [0, 1].
struct ImageSpec {
  int width = 100;
  int height = 75;
  int cameras = 2;
  int size() const { return width * height * cameras; }
  friend bool operator==(const ImageSpec&, const ImageSpec&) = default;
};

class SKILLAB_EXPORT Renderer {
 public:
  virtual ~Renderer() = default;
  /// The layout render() writes. Fixed for the renderer's lifetime.
  virtual ImageSpec spec() const = 0;
  /// Draws every camera of `scene`, in order, into `out` (size spec().size()).
  /// Throws std::invalid_argument if the scene has a different number of cameras than
  /// spec().cameras or `out` has the wrong size. Pixel noise, if configured, comes from the
  /// renderer's seeded stream.
  ///
  /// Threads: a run with `threads: 2` calls render() on a thread of its own, not the one that made
  /// the renderer, while the simulator steps on the run's thread; render() is never called from
  /// two threads at once, and always on the same thread once that thread exists. A renderer that
  /// needs per-thread state (an OpenGL context) makes it current in render().
  virtual void render(const SceneView& scene, Eigen::Ref<Eigen::VectorXf> out) = 0;

  /// Writes what changes from frame to frame (the pixel noise's random stream), for a checkpoint
  /// (`skillab run --resume`). Returns false, writing nothing, when the renderer cannot.
  virtual bool save_state(std::ostream& out) const {
    (void)out;
    return false;
  }
  /// Reads what save_state() wrote. Throws std::runtime_error on input it did not write.
  virtual void load_state(std::istream& in) {
    (void)in;
    throw std::runtime_error("this renderer cannot restore a saved state");
  }
};

template <>
struct PluginKindOf<Renderer> {
  static constexpr PluginKind value = PluginKind::Renderer;
};

}  // namespace skillab
