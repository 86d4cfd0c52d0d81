// The humanoid's kinematic tree and its analytic forward kinematics.
#include "humanoid.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "skillab/io.hpp"

namespace skillab::bullet {
namespace {

using Shape = Primitive::Shape;
using Joint = LinkSpec::Joint;

LinkSpec revolute(const char* name, int parent, Eigen::Vector3d pivot, Eigen::Vector3d axis,
                  double lo, double hi, double effort, double mass) {
  LinkSpec l;
  l.name = name;
  l.parent = parent;
  l.joint = Joint::Revolute;
  l.pivot = pivot;
  l.axis = axis;
  l.lower = lo;
  l.upper = hi;
  l.max_effort = effort;
  l.mass = mass;
  return l;
}

LinkSpec& with_shape(LinkSpec& l, Shape s, Eigen::Vector3d size, Eigen::Vector3d com, float shade,
                     bool collides = false) {
  l.visible = true;
  l.shape = s;
  l.size = size;
  l.com = com;
  l.shade = shade;
  l.collides = collides;
  return l;
}

Eigen::Vector3d sphere(double r) { return Eigen::Vector3d::Constant(r); }
Eigen::Vector3d cylinder(double r, double half_h) { return {r, r, half_h}; }

}  // namespace

Humanoid::Humanoid(const HumanoidGeometry& g) : g_(g) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ(), O = Eigen::Vector3d::Zero();
  links_.resize(kNumLinks);
  auto& L = links_;
  // Torso: yaw, then pitch (negative pitch leans forward).
  L[kTorsoYaw] = revolute("torso_yaw", -1, {0, 0, g.base_half.z()}, Z, -0.5, 0.5, 200, 1.0);
  L[kTorsoPitch] = revolute("torso_pitch", kTorsoYaw, O, X, -0.5, 0.2, 200, 6.0);
  with_shape(L[kTorsoPitch], Shape::Box, {0.13, 0.08, 0.19}, {0, 0, 0.20}, 0.55f);
  // Head: pan, then tilt (negative tilt looks down). The eyes sit on the head sphere's front.
  L[kNeckPan] = revolute("neck_pan", kTorsoPitch, {0, 0, 0.40}, Z, -1.0, 1.0, 20, 0.3);
  with_shape(L[kNeckPan], Shape::Cylinder, cylinder(0.03, 0.10), {0, 0, 0.10}, 0.5f);
  L[kNeckTilt] = revolute("neck_tilt", kNeckPan, {0, 0, 0.20}, X, -1.2, 0.5, 20, 1.0);
  with_shape(L[kNeckTilt], Shape::Sphere, sphere(0.09), {0, 0, 0.09}, 0.65f);
  // Right arm: shoulder pitch/roll/yaw, elbow, wrist pronosupination/pitch/yaw; at q = 0 it hangs
  // down.
  L[kRShoulderPitch] =
      revolute("r_shoulder_pitch", kTorsoPitch, {0.19, 0, 0.35}, X, -0.6, 2.6, 60, 0.3);
  with_shape(L[kRShoulderPitch], Shape::Sphere, sphere(0.045), O, 0.5f);
  L[kRShoulderRoll] = revolute("r_shoulder_roll", kRShoulderPitch, O, Y, -1.6, 0.6, 60, 0.1);
  L[kRShoulderYaw] = revolute("r_shoulder_yaw", kRShoulderRoll, O, Z, -1.6, 1.6, 40, 0.8);
  with_shape(L[kRShoulderYaw], Shape::Cylinder, cylinder(0.035, 0.13), {0, 0, -0.15}, 0.6f);
  L[kRElbow] = revolute("r_elbow", kRShoulderYaw, {0, 0, -0.30}, X, 0.0, 2.5, 40, 0.05);
  with_shape(L[kRElbow], Shape::Sphere, sphere(0.035), O, 0.5f);
  L[kRWristProsup] = revolute("r_wrist_prosup", kRElbow, O, Z, -1.6, 1.6, 20, 0.5);
  with_shape(L[kRWristProsup], Shape::Cylinder, cylinder(0.03, 0.14), {0, 0, -0.16}, 0.6f, true);
  L[kRWristPitch] = revolute("r_wrist_pitch", kRWristProsup, {0, 0, -0.32}, X, -1.9, 1.9, 10, 0.05);
  with_shape(L[kRWristPitch], Shape::Sphere, sphere(0.025), O, 0.5f);
  L[kRWristYaw] = revolute("r_wrist_yaw", kRWristPitch, O, Y, -0.9, 0.9, 10, 0.05);
  // Hand rotation about the hand's axis: set by the simulator so the fingers close along grip_yaw.
  L[kRHandRot] = revolute("r_hand_rotation", kRWristYaw, {0, 0, -0.02}, Z, -1.7, 1.7, 10, 0.2);
  with_shape(L[kRHandRot], Shape::Box, {0.045, 0.03, 0.01}, {0, 0, -(g.palm_drop - 0.01)}, 0.7f,
             true);
  // Parallel gripper: two plates that slide down and inward (slope 2:1) from beside the palm.
  for (int k = 0; k < 2; ++k) {
    const double s = k == 0 ? 1.0 : -1.0;
    LinkSpec f;
    f.name = k == 0 ? "r_finger_a" : "r_finger_b";
    f.parent = kRHandRot;
    f.joint = Joint::Prismatic;
    f.pivot = {s * 0.059, 0.0, -(g.palm_drop - 0.005) + 0.025};
    f.axis = Eigen::Vector3d(-s, 0.0, -2.0).normalized();
    f.lower = 0.0;
    f.upper = g.finger_travel;
    f.max_effort = 5.0;
    f.mass = 0.02;
    with_shape(f, Shape::Box, {0.004, 0.009, 0.025}, O, 0.45f, true);
    L[k == 0 ? kRFingerA : kRFingerB] = f;
  }
  // Left arm: shoulder pitch/roll/yaw, elbow, and a rigid hand. The roadmap keeps its hand in a
  // region beside the torso, out of the right hand's way.
  L[kLShoulderPitch] =
      revolute("l_shoulder_pitch", kTorsoPitch, {-0.19, 0, 0.35}, X, -0.6, 2.6, 60, 0.3);
  with_shape(L[kLShoulderPitch], Shape::Sphere, sphere(0.045), O, 0.5f);
  L[kLShoulderRoll] = revolute("l_shoulder_roll", kLShoulderPitch, O, Y, -0.6, 1.6, 60, 0.1);
  L[kLShoulderYaw] = revolute("l_shoulder_yaw", kLShoulderRoll, O, Z, -1.6, 1.6, 40, 0.8);
  with_shape(L[kLShoulderYaw], Shape::Cylinder, cylinder(0.035, 0.13), {0, 0, -0.15}, 0.6f);
  L[kLElbow] = revolute("l_elbow", kLShoulderYaw, {0, 0, -0.30}, X, 0.0, 2.5, 40, 0.5);
  with_shape(L[kLElbow], Shape::Cylinder, cylinder(0.03, 0.13), {0, 0, -0.15}, 0.6f);
  L[kLHand] = LinkSpec{};
  L[kLHand].name = "l_hand";
  L[kLHand].parent = kLElbow;
  L[kLHand].joint = Joint::Fixed;
  L[kLHand].pivot = {0, 0, -0.30};
  L[kLHand].mass = 0.2;
  with_shape(L[kLHand], Shape::Box, {0.035, 0.02, 0.04}, {0, 0, -0.04}, 0.7f);

  // Posture layout.
  if (g.follow_pose) posture_links_ = {kTorsoYaw, kTorsoPitch, kNeckPan, kNeckTilt};
  for (int l : {kRShoulderPitch, kRShoulderRoll, kRShoulderYaw, kRElbow, kRWristProsup,
                kRWristPitch, kRWristYaw, kLShoulderPitch, kLShoulderRoll, kLShoulderYaw, kLElbow})
    posture_links_.push_back(l);
  for (int l : posture_links_) joints_.push_back({L[l].name, L[l].lower, L[l].upper});

  // Held head: looks at the gaze target with the torso at its held angles (fixed-point iteration
  // on the eye centre).
  Eigen::VectorXd full = Eigen::VectorXd::Zero(kNumLinks);
  full[kTorsoYaw] = g.trunk_yaw;
  full[kTorsoPitch] = g.trunk_pitch;
  for (int it = 0; it < 30; ++it) {
    const auto f = link_frames(full);
    Eigen::Vector3d le, re, fw, up;
    eyes(f, le, re, fw, up);
    const Eigen::Vector3d d =
        f[kTorsoPitch].R.transpose() * (g.gaze_target - 0.5 * (le + re)).normalized();
    full[kNeckPan] = std::atan2(-d.x(), d.y());
    full[kNeckTilt] = std::atan2(d.z(), std::hypot(d.x(), d.y()));
  }
  held_ = {g.trunk_yaw, g.trunk_pitch, full[kNeckPan], full[kNeckTilt]};

  // Home: right hand above the middle of the grid, palm down; left hand beside the torso.
  const double right_home[7] = {0.24, -0.73, 0.68, 1.67, -0.31, -1.40, 0.41};
  const double left_home[4] = {0.35, 0.3, 0.0, 1.2};
  home_.resize(static_cast<Eigen::Index>(posture_links_.size()));
  int i = 0;
  if (g.follow_pose) {
    for (int k = 0; k < 4; ++k) home_[i++] = held_[k];
  }
  for (double v : right_home) home_[i++] = v;
  for (double v : left_home) home_[i++] = v;

  task_.cols = g.cols;
  task_.rows = g.rows;
  task_.origin = {g.grid_origin.x(), g.grid_origin.y(), g.table_top + g.hand_height};
  task_.dx = task_.dy = g.cell;
  task_.left_hand_center = forward(home_).left_hand_position;
  task_.left_hand_radius = g.left_hand_radius;
  task_.gaze_target = g.gaze_target;

  // Chain id: every number the kinematics and the task depend on.
  std::ostringstream s;
  s.precision(17);
  s << "bullet-humanoid-1|" << (g.follow_pose ? "follow" : "fixed") << '|'
    << g.base_position.transpose() << '|' << g.base_half.transpose() << '|' << g.grip_yaw_deg << '|'
    << g.palm_drop << '|' << g.eye_separation << '|' << held_.transpose() << '|'
    << g.gaze_target.transpose();
  s << '|' << task_.cols << ',' << task_.rows << ',' << task_.origin.transpose() << ',' << task_.dx
    << ',' << task_.dy << ',' << task_.left_hand_center.transpose() << ','
    << task_.left_hand_radius;
  for (const auto& l : links_)
    s << '|' << l.name << ',' << l.parent << ',' << static_cast<int>(l.joint) << ','
      << l.pivot.transpose() << ',' << l.axis.transpose() << ',' << l.lower << ',' << l.upper;
  chain_id_ = "bullet-humanoid-" + hash_hex(s.str()).substr(0, 16);
}

Pose Humanoid::base_pose() const { return {Eigen::Matrix3d::Identity(), g_.base_position}; }

LinkSpec Humanoid::base_spec() const {
  LinkSpec b;
  b.name = "pelvis";
  b.mass = 0.0;
  b.visible = true;
  b.shape = Shape::Box;
  b.size = g_.base_half;
  b.shade = 0.5f;
  return b;
}

std::array<Pose, kNumLinks> Humanoid::link_frames(const Eigen::VectorXd& full) const {
  std::array<Pose, kNumLinks> f;
  const Pose base = base_pose();
  for (int i = 0; i < kNumLinks; ++i) {
    const LinkSpec& l = links_[static_cast<std::size_t>(i)];
    const Pose& parent = l.parent < 0 ? base : f[static_cast<std::size_t>(l.parent)];
    Pose local;
    local.p = l.pivot;
    if (l.joint == Joint::Revolute) local.R = axis_rotation(l.axis, full[i]);
    if (l.joint == Joint::Prismatic) local.p += l.axis * full[i];
    f[static_cast<std::size_t>(i)] = parent * local;
  }
  return f;
}

double Humanoid::hand_rotation(const std::array<Pose, kNumLinks>& f) const {
  const double psi = g_.grip_yaw_deg * std::numbers::pi / 180.0;
  const Eigen::Vector3d d =
      f[kRWristYaw].R.transpose() * Eigen::Vector3d(std::cos(psi), std::sin(psi), 0);
  double th = std::atan2(d.y(), d.x());
  // The gripper is symmetric under a half turn: keep the angle in (-pi/2, pi/2].
  if (th > std::numbers::pi / 2) th -= std::numbers::pi;
  if (th <= -std::numbers::pi / 2) th += std::numbers::pi;
  return th;
}

Eigen::VectorXd Humanoid::expand(const Eigen::VectorXd& posture, double finger) const {
  Eigen::VectorXd full = Eigen::VectorXd::Zero(kNumLinks);
  if (!g_.follow_pose) {
    full[kTorsoYaw] = held_[0];
    full[kTorsoPitch] = held_[1];
    full[kNeckPan] = held_[2];
    full[kNeckTilt] = held_[3];
  }
  for (std::size_t k = 0; k < posture_links_.size(); ++k)
    full[posture_links_[k]] = posture[static_cast<Eigen::Index>(k)];
  full[kRFingerA] = full[kRFingerB] = finger;
  full[kRHandRot] = hand_rotation(link_frames(full));
  return full;
}

void Humanoid::eyes(const std::array<Pose, kNumLinks>& f, Eigen::Vector3d& left,
                    Eigen::Vector3d& right, Eigen::Vector3d& forward, Eigen::Vector3d& up) const {
  const Pose& h = f[kNeckTilt];
  const double s = 0.5 * g_.eye_separation;
  left = h * Eigen::Vector3d(-s, 0.095, 0.09);
  right = h * Eigen::Vector3d(s, 0.095, 0.09);
  forward = h.R.col(1);
  up = h.R.col(2);
}

PostureFeatures Humanoid::forward(const Eigen::VectorXd& q) const {
  if (q.size() != static_cast<Eigen::Index>(joints_.size()))
    throw std::invalid_argument("bullet humanoid: posture has " + std::to_string(q.size()) +
                                " entries, the chain has " + std::to_string(joints_.size()) +
                                " joints");
  const auto f = link_frames(expand(q, 0.0));
  PostureFeatures out;
  out.hand_position = f[kRHandRot] * palm_point();
  out.palm_normal = -f[kRHandRot].R.col(2);
  out.left_hand_position = f[kLHand] * left_palm_point();
  Eigen::Vector3d le, re, up;
  eyes(f, le, re, out.gaze_direction, up);
  out.head_position = 0.5 * (le + re);
  return out;
}

}  // namespace skillab::bullet
