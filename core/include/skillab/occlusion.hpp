// How much of the cup the robot itself hides from its eyes: the ground truth `cup_occluded`,
// computed from a SceneView by casting rays from each camera to points on the cup's visible side. A
// simulator calls it in ground_truth(); nothing the robot learns from reads it.
#pragma once

#include <string_view>

#include <Eigen/Core>

#include "skillab/export.hpp"
#include "skillab/scene.hpp"

namespace skillab {

/// Whether a primitive is part of the robot (an occluder for cup_occluded): everything but the cup,
/// the table, the tray and the interactor (whose name starts with "interactor").
SKILLAB_EXPORT bool is_robot_primitive(std::string_view name);

/// Distance along the ray `origin + t * direction` (t > 0) at which it first enters `p`, or a
/// negative value when it misses. A ray that starts inside `p` misses it: the renderers cull back
/// faces, so an eye inside the head sees out. `direction` need not be unit length: t is in its
/// units.
SKILLAB_EXPORT double ray_hit(const Primitive& p, const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& direction);

/// The largest share, over the scene's cameras, of sample points on the cup's camera-facing side
/// (a 5 x 5 grid across its silhouette) whose line of sight is blocked by a robot primitive. 0 when
/// the scene has no primitive named "cup" or no camera.
SKILLAB_EXPORT double cup_occluded_share(const SceneView& scene);

/// The share above which the cup counts as occluded (cup_occluded).
inline constexpr double kCupOccludedShare = 0.25;

}  // namespace skillab
