// SceneView: where a simulator and a renderer meet. The simulator fills it; the renderer draws it.
// Neither includes the other's headers.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skillab {

/// One solid primitive in world coordinates (metres, right-handed, z up).
struct Primitive {
  enum class Shape { Box, Cylinder, Sphere };
  Shape shape = Shape::Box;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< centre
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  /// Box: half extents along local x, y, z. Cylinder: (radius, radius, half height), axis = local
  /// z. Sphere: (radius, radius, radius).
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);
  float shade = 0.5f;  ///< gray level of the surface under full light, in [0, 1]
  std::string name;    ///< for debugging and tests ("cup", "hand", "table", ...)
};

/// A named pinhole camera.
struct Camera {
  std::string name;                                    ///< e.g. "left_eye", "right_eye"
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< optical centre, world frame
  Eigen::Vector3d target = Eigen::Vector3d::UnitX();   ///< a point on the optical axis
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();       ///< approximate up direction of the image
  double fov_y_deg = 45.0;                             ///< vertical field of view, degrees
};

/// Everything a renderer needs to draw one instant of the world.
struct SceneView {
  std::vector<Primitive> primitives;
  std::vector<Camera> cameras;  ///< the renderer draws them in this order
  Eigen::Vector3d light_direction = Eigen::Vector3d(-0.3, -0.2, -1.0);  ///< direction light travels
  float background = 0.0f;  ///< gray level of empty pixels
  double time = 0.0;        ///< simulated seconds
};

}  // namespace skillab
