// The humanoid upper body of the `bullet` simulator, described once as a kinematic tree: the
// analytic forward kinematics (KinematicModel) and the Bullet multibody are both built from this
// description.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skillab/roadmap.hpp"
#include "skillab/scene.hpp"

namespace skillab::bullet {

/// A rigid transform (rotation, translation), world or parent frame.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.p + p}; }
  Eigen::Vector3d operator*(const Eigen::Vector3d& v) const { return R * v + p; }
};

/// One link of the tree and the joint that connects it to its parent. At q = 0 every link frame is
/// aligned with its parent's; the link frame's origin is the joint pivot.
struct LinkSpec {
  enum class Joint { Revolute, Prismatic, Fixed };
  std::string name;
  int parent = -1;  ///< -1: the fixed base (pelvis)
  Joint joint = Joint::Revolute;
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();  ///< joint position in the parent's link frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< joint axis (unit), parent frame at q = 0
  double lower = 0.0, upper = 0.0;                  ///< joint limits (rad or m)
  double max_effort = 0.0;                          ///< motor torque (N m) or force (N)
  double mass = 0.05;                               ///< kg
  bool visible = false;                             ///< drawn in the scene
  Primitive::Shape shape = Primitive::Shape::Box;
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.01);  ///< as Primitive::size
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< centre of mass = shape centre, link frame
  float shade = 0.6f;
  bool collides = false;  ///< has a collider that touches the cup
};

/// Named link indices (the tree's order; also the Bullet link index).
enum Link : int {
  kTorsoYaw = 0,
  kTorsoPitch,
  kNeckPan,
  kNeckTilt,
  kRShoulderPitch,
  kRShoulderRoll,
  kRShoulderYaw,
  kRElbow,
  kRWristProsup,
  kRWristPitch,
  kRWristYaw,
  kRHandRot,
  kRFingerA,
  kRFingerB,
  kLShoulderPitch,
  kLShoulderRoll,
  kLShoulderYaw,
  kLElbow,
  kLHand,
  kNumLinks
};

/// Geometry of the robot and its surroundings that the kinematics depends on.
struct HumanoidGeometry {
  Eigen::Vector3d base_position{0.0, 0.0, 0.75};  ///< pelvis centre, world
  Eigen::Vector3d base_half{0.13, 0.09, 0.05};    ///< pelvis box half extents
  double table_top = 0.70;                        ///< table surface height, world z
  double hand_height = 0.125;     ///< palm's lower face above the table at every node
  double eye_separation = 0.068;  ///< metres between the eye centres
  double grip_yaw_deg =
      45.0;  ///< world yaw of the fingers' closing axis (kept by the hand-rotation joint)
  double finger_travel = 0.074;  ///< metres each finger slides from open to fully closed
  double palm_drop = 0.04;       ///< hand-rotation pivot to the palm's lower face, metres
  bool follow_pose = false;      ///< the roadmap drives torso and head (else both are held)
  double trunk_yaw = 0.0;        ///< held torso yaw (fixed gaze; the home posture otherwise), rad
  double trunk_pitch = 0.0;      ///< held torso pitch, rad (negative leans forward)
  int cols = 10, rows = 5;
  double cell = 0.06;
  Eigen::Vector3d grid_origin{-0.08, 0.20, 0.0};  ///< x, y of cell (0, 0); z is set from the table
  Eigen::Vector3d gaze_target{0.07, 0.32, 0.70};
  double left_hand_radius = 0.1;
};

/// The whole tree, the posture layout and the forward kinematics.
class Humanoid final : public KinematicModel {
 public:
  explicit Humanoid(const HumanoidGeometry& g);

  // KinematicModel
  std::string chain_id() const override { return chain_id_; }
  const std::vector<JointInfo>& joints() const override { return joints_; }
  Eigen::VectorXd home_posture() const override { return home_; }
  PostureFeatures forward(const Eigen::VectorXd& q) const override;
  RoadmapTask task() const override { return task_; }

  const HumanoidGeometry& geometry() const { return g_; }
  const std::vector<LinkSpec>& links() const { return links_; }
  /// Pelvis: the fixed base's pose and shape.
  Pose base_pose() const;
  LinkSpec base_spec() const;

  /// Physical joint vector (one entry per link; a fixed link's entry is unused) of a posture, with
  /// the held joints (torso, head in `fixed` gaze), the hand rotation and the fingers (`finger` =
  /// travel) set.
  Eigen::VectorXd expand(const Eigen::VectorXd& posture, double finger) const;
  /// Link frames (origin at the joint pivot) for a physical joint vector.
  std::array<Pose, kNumLinks> link_frames(const Eigen::VectorXd& full) const;
  /// Eye camera positions (left, right) and the head's forward and up axes for link frames.
  void eyes(const std::array<Pose, kNumLinks>& f, Eigen::Vector3d& left, Eigen::Vector3d& right,
            Eigen::Vector3d& forward, Eigen::Vector3d& up) const;
  /// Palm lower-face centre in the hand-rotation link frame.
  Eigen::Vector3d palm_point() const { return {0.0, 0.0, -g_.palm_drop}; }
  /// Left palm centre in the left-hand link frame.
  Eigen::Vector3d left_palm_point() const { return {0.0, 0.0, -0.04}; }
  /// Indices into the physical joint vector of the posture's entries.
  const std::vector<int>& posture_links() const { return posture_links_; }
  /// Angles of the torso (yaw, pitch) and head (pan, tilt) held in `fixed` gaze.
  const Eigen::Vector4d& held_torso_head() const { return held_; }

 private:
  double hand_rotation(const std::array<Pose, kNumLinks>& f) const;
  std::array<Pose, kNumLinks> frames_with_hand(Eigen::VectorXd& full) const;

  HumanoidGeometry g_;
  std::vector<LinkSpec> links_;
  std::vector<int> posture_links_;
  std::vector<JointInfo> joints_;
  Eigen::VectorXd home_;
  Eigen::Vector4d held_ = Eigen::Vector4d::Zero();
  RoadmapTask task_;
  std::string chain_id_;
};

/// Rotation about a unit axis.
inline Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

}  // namespace skillab::bullet
