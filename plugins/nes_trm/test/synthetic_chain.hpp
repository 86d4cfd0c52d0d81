// A synthetic humanoid upper body with analytic forward kinematics, for testing the roadmap without
// a simulator: a 2-joint torso, a 2-joint head, a 7-joint right arm and a 2-joint left arm.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "skillab/roadmap.hpp"

namespace skillab::test {

// Link lengths, metres.
struct SyntheticGeometry {
  double upper_arm = 0.30;
  double forearm = 0.28;
  double hand = 0.07;
  double left_arm = 0.55;
};

// World frame: z up, the robot faces +y, its right side is +x.
class SyntheticHumanoid final : public KinematicModel {
 public:
  using Geometry = SyntheticGeometry;

  explicit SyntheticHumanoid(std::string id = "synthetic-humanoid-v1", Geometry g = Geometry{},
                             int cols = 10, int rows = 5)
      : id_(std::move(id)), g_(g), cols_(cols), rows_(rows) {
    joints_ = {{"torso_yaw", -0.6, 0.6},        {"torso_pitch", -0.2, 0.5},
               {"head_pan", -1.0, 1.0},         {"head_tilt", -0.3, 1.2},
               {"r_shoulder_pitch", -0.6, 2.8}, {"r_shoulder_roll", -1.4, 1.2},
               {"r_shoulder_yaw", -1.6, 1.6},   {"r_elbow", 0.0, 2.4},
               {"r_wrist_prosup", -1.6, 1.6},   {"r_wrist_pitch", -1.3, 1.3},
               {"r_wrist_yaw", -0.7, 0.7},      {"l_shoulder_pitch", -0.6, 2.0},
               {"l_shoulder_roll", -0.3, 1.4}};
  }

  std::string chain_id() const override { return id_; }
  const std::vector<JointInfo>& joints() const override { return joints_; }
  Eigen::VectorXd home_posture() const override { return Eigen::VectorXd::Zero(13); }
  RoadmapTask task() const override {
    RoadmapTask t;
    t.cols = cols_;
    t.rows = rows_;
    t.origin = {-0.15, 0.15, 0.10};
    t.dx = 0.06;
    t.dy = 0.06;
    t.left_hand_center = {-0.55, 0.05, 0.05};
    t.left_hand_radius = 0.08;
    t.gaze_target = {0.12, 0.40, 0.0};
    return t;
  }

  PostureFeatures forward(const Eigen::VectorXd& q) const override {
    using Eigen::AngleAxisd;
    using Eigen::Isometry3d;
    using Eigen::Vector3d;
    auto rot = [](double a, const Vector3d& axis) { return Isometry3d(AngleAxisd(a, axis)); };
    auto move = [](double x, double y, double z) {
      return Isometry3d(Eigen::Translation3d(x, y, z));
    };
    const Vector3d X = Vector3d::UnitX(), Y = Vector3d::UnitY(), Z = Vector3d::UnitZ();
    // Torso: yaw, then pitch forward (about -x).
    const Isometry3d torso = rot(q[0], Z) * rot(q[1], -X);
    // Head: pan, then tilt down (about -x); the eyes look along the head's +y.
    const Isometry3d head = torso * move(0, 0, 0.55) * rot(q[2], Z) * rot(q[3], -X);
    // Right arm hangs along -z at zero; the palm faces the hand frame's -y.
    const Isometry3d hand = torso * move(0.17, 0, 0.42) * rot(q[4], X) * rot(q[5], Y) *
                            rot(q[6], Z) * move(0, 0, -g_.upper_arm) * rot(q[7], X) *
                            move(0, 0, -g_.forearm) * rot(q[8], Z) * rot(q[9], X) * rot(q[10], Y) *
                            move(0, 0, -g_.hand);
    const Isometry3d left =
        torso * move(-0.17, 0, 0.42) * rot(q[11], X) * rot(q[12], Y) * move(0, 0, -g_.left_arm);
    PostureFeatures f;
    f.hand_position = hand.translation();
    f.palm_normal = hand.linear() * -Y;
    f.left_hand_position = left.translation();
    f.head_position = head * Vector3d(0, 0.07, 0.08);
    f.gaze_direction = head.linear() * Y;
    return f;
  }

 private:
  std::string id_;
  Geometry g_;
  int cols_, rows_;
  std::vector<JointInfo> joints_;
};

}  // namespace skillab::test
