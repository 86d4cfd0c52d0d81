// Simulator `bullet`: a Bullet 3 humanoid upper body (btMultiBody with joint motors) at a table
// with a light cup, an interactor that puts a toppled cup back, and optionally a tray.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include "humanoid.hpp"
#include "skillab/config.hpp"
#include "skillab/occlusion.hpp"
#include "skillab/plugin.hpp"
#include "skillab/rng.hpp"
#include "skillab/simulator.hpp"
#include "skillab/world_knobs.hpp"

namespace skillab::bullet {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kGroupRobot = 1 << 6;
constexpr int kGroupCup = 1 << 7;
constexpr int kGroupStatic = 1 << 8;
constexpr int kGroupInteractor = 1 << 9;

/// Everything the config sets; immutable after construction.
struct Config {
  HumanoidGeometry geometry;
  WorldKnobs w;  ///< the knobs every world shares (skillab/world_knobs.hpp)
  double physics_hz = 240.0;
  int move_substeps = 16;
  int hand_substeps = 10;
  int settle_substeps = 2;
  double gravity = 9.81;
  int solver_iterations = 10;
  double motor_gain = 1.0;
  double effort_scale = 1.0;
  bool joint_limits = true;
  bool left_arm_dynamic = false;  ///< `left_arm`: dynamic (motors) or kinematic (at its targets)
  double inertia_floor = 3e-3;
  double cup_mass = 0.05;
  double cup_friction = 1.0, cup_rolling_friction = 0.02, cup_spinning_friction = 0.002;
  double cup_damping = 0.3;
  double table_friction = 1.2, finger_friction = 1.0;
  double cup_home_jitter = 0.002;
  double topple_deg = 60.0;
  bool grasp = true;
  double grasp_contact_distance = 0.002;
  int grasp_stable_substeps = 2;
  double grasp_max_tilt_deg = 30.0;
  bool interactor = true;
  bool grasp_upright = false;            // hold a grasped cup upright, set it down upright
  bool release_home = false;             // an upright release in the home cell sets the cup at home
  double interactor_return_radii = 0.5;  // displaced: farther than this many cup radii from home
  int interactor_reach_steps = 4, interactor_carry_steps = 4, interactor_retract_steps = 4;
};

// The Bullet world's defaults and bounds for the knobs every world shares
// (plugins/bullet/README.md). The bounds are the physics': the fingers close on a cup of 2 to 4 cm
// radius, and a cup must stand 1 cm below the palm.
WorldKnobDefaults bullet_defaults(const HumanoidGeometry& g) {
  WorldKnobDefaults d;
  d.cup_home = {2, 2};
  d.cup_radius = {0.03, Bounds::range(0.02, 0.04)};
  d.cup_height = {0.10, Bounds::range(0.06, g.hand_height - 0.01)};
  d.cup_lift = {0.015, Bounds::range(0, 0.03)};
  d.cup_shade = 0.95f;
  d.delay_min = 100;
  d.delay_max = 300;
  d.returns_displaced = true;  // also a standing cup pushed or put away from home
  d.interactor_shade = 0.75f;
  d.tray_size = {0.08, 0.08, 0.01};
  d.tray_shade = 0.7f;
  d.table_shade = 0.55f;
  d.gaze_point.reset();  // derived from the cup's home (read_config)
  d.baseline = {g.eye_separation, Bounds::range(0.0, 0.15)};
  d.fov_y_deg = {30.0, Bounds::open(1, 170)};
  d.left_hand_radius = g.left_hand_radius;
  d.background = 0.55f;
  return d;
}

Config read_config(const PluginArgs& args) {
  Config c;
  WorldKnobReader knobs(args, "bullet");
  ConfigReader& r = knobs.top();
  auto& g = c.geometry;
  c.physics_hz = r.number("physics_hz", c.physics_hz, Bounds::range(60, 2000));
  c.move_substeps =
      static_cast<int>(r.integer("move_substeps", c.move_substeps, Bounds::range(1, 200)));
  c.hand_substeps =
      static_cast<int>(r.integer("hand_substeps", c.hand_substeps, Bounds::range(1, 200)));
  if (c.hand_substeps > c.move_substeps) r.fail("hand_substeps", "must not exceed move_substeps");
  c.settle_substeps =
      static_cast<int>(r.integer("settle_substeps", c.settle_substeps, Bounds::range(0, 100)));
  if (c.settle_substeps >= c.move_substeps)
    r.fail("settle_substeps", "must be less than move_substeps");
  c.gravity = r.number("gravity", c.gravity, Bounds::range(0, 100));
  c.solver_iterations =
      static_cast<int>(r.integer("solver_iterations", c.solver_iterations, Bounds::range(1, 200)));
  c.motor_gain = r.number("motor_gain", c.motor_gain, Bounds{0.0, 1.0, true, false});
  c.effort_scale = r.number("effort_scale", c.effort_scale, Bounds::positive());
  c.joint_limits = r.flag("joint_limits", c.joint_limits);
  c.left_arm_dynamic = r.text("left_arm", "kinematic", {"kinematic", "dynamic"}) == "dynamic";
  c.inertia_floor = r.number("inertia_floor", c.inertia_floor, Bounds::range(0, 0.1));
  g.hand_height = r.number("hand_height", g.hand_height, Bounds::range(0.11, 0.3));
  g.grip_yaw_deg = r.number("grip_yaw_deg", g.grip_yaw_deg, Bounds::range(-180, 180));
  // Where the eyes are: the robot's seat (pelvis height) and how its trunk is held.
  g.base_position.z() = r.number("seat_height", g.base_position.z(), Bounds::range(0.6, 1.0));
  g.trunk_pitch = r.number("trunk_pitch_deg", 0.0, Bounds::range(-28.0, 11.0)) * kPi / 180.0;
  g.trunk_yaw = r.number("trunk_yaw_deg", 0.0, Bounds::range(-28.0, 28.0)) * kPi / 180.0;

  c.w = knobs.read(bullet_defaults(g), g.cols, g.rows);
  const WorldKnobs& k = c.w;
  g.follow_pose = k.gaze_follows_pose;
  g.eye_separation = k.baseline;
  g.left_hand_radius = k.left_hand_radius;
  // The gaze follows the cup's home unless it is given: 3 cm east of the home cell's centre, on the
  // table (for the default home (2, 2): [0.07, 0.32, 0.70]), so moving the cup keeps it in view.
  if (k.gaze_point)
    g.gaze_target = *k.gaze_point;
  else
    g.gaze_target = {g.grid_origin.x() + k.cup_home.x * g.cell + 0.03,
                     g.grid_origin.y() + k.cup_home.y * g.cell, g.table_top};

  ConfigReader& q = knobs.cup();
  c.cup_mass = q.number("mass", c.cup_mass, Bounds::range(0.005, 2.0));
  c.cup_friction = q.number("friction", c.cup_friction, Bounds::range(0, 5));
  c.cup_rolling_friction =
      q.number("rolling_friction", c.cup_rolling_friction, Bounds::range(0, 1));
  c.cup_spinning_friction =
      q.number("spinning_friction", c.cup_spinning_friction, Bounds::range(0, 1));
  c.cup_damping = q.number("damping", c.cup_damping, Bounds::range(0, 1));
  c.cup_home_jitter = q.number("home_jitter", c.cup_home_jitter, Bounds::range(0, 0.01));
  c.topple_deg = q.number("topple_deg", c.topple_deg, Bounds::open(0, 90));
  c.table_friction = knobs.table().number("friction", c.table_friction, Bounds::range(0, 5));
  c.finger_friction = r.number("finger_friction", c.finger_friction, Bounds::range(0, 5));

  // The tray: a thin box on the table under a cell's hand target, clear of the cup at its home.
  ConfigReader& t = knobs.tray();
  if (k.tray_size.x() > 0.15 || k.tray_size.y() > 0.15)
    t.fail("size", "x and y must be at most 0.15 m (the tray must lie on the table)");
  const double max_thickness = g.hand_height - 0.01 - k.cup_height;
  if (k.tray_size.z() > max_thickness)
    t.fail("size",
           "is too thick: a cup standing on the tray must stay 1 cm below the palm, so "
           "the thickness must be at most hand_height - cup.height - 0.01 = " +
               std::to_string(max_thickness) + " m");
  if (k.tray_cell) {
    const double dx =
        std::max(0.0, std::abs(k.tray_cell->x - k.cup_home.x) * g.cell - 0.5 * k.tray_size.x());
    const double dy =
        std::max(0.0, std::abs(k.tray_cell->y - k.cup_home.y) * g.cell - 0.5 * k.tray_size.y());
    if (std::hypot(dx, dy) < k.cup_radius + std::sqrt(2.0) * c.cup_home_jitter)
      t.fail("cell",
             "the tray (tray.size) would reach under the cup at its home (cup.home): pick a "
             "cell farther from it or a smaller tray");
  }

  c.grasp = r.flag("grasp", c.grasp);
  c.grasp_contact_distance =
      r.number("grasp_contact_distance", c.grasp_contact_distance, Bounds::range(0, 0.02));
  c.grasp_stable_substeps = static_cast<int>(
      r.integer("grasp_stable_substeps", c.grasp_stable_substeps, Bounds::range(1, 100)));
  c.grasp_max_tilt_deg = r.number("grasp_max_tilt_deg", c.grasp_max_tilt_deg, Bounds::range(0, 90));
  c.grasp_upright = r.text("grasp_hold", "as_touched", {"as_touched", "upright"}) == "upright";
  c.release_home = r.flag("release_home", c.release_home);
  if (c.release_home && !c.grasp_upright)
    r.fail("release_home", "needs grasp_hold: upright (an as_touched release drops the cup)");

  ConfigReader& i = knobs.interactor();
  c.interactor = i.flag("enabled", c.interactor);
  c.interactor_return_radii =
      i.number("return_radii", c.interactor_return_radii, Bounds::range(0.01, 10));
  c.interactor_reach_steps = i.int_value("reach_steps", 4, Bounds::range(1, 100));
  c.interactor_carry_steps = i.int_value("carry_steps", 4, Bounds::range(1, 100));
  c.interactor_retract_steps = i.int_value("retract_steps", 4, Bounds::range(1, 100));
  knobs.finish();
  g.table_top = 0.70;
  return c;
}

btVector3 btv(const Eigen::Vector3d& v) {
  return {btScalar(v.x()), btScalar(v.y()), btScalar(v.z())};
}
Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btMatrix3x3 btm(const Eigen::Matrix3d& m) {
  return btMatrix3x3(btScalar(m(0, 0)), btScalar(m(0, 1)), btScalar(m(0, 2)), btScalar(m(1, 0)),
                     btScalar(m(1, 1)), btScalar(m(1, 2)), btScalar(m(2, 0)), btScalar(m(2, 1)),
                     btScalar(m(2, 2)));
}
Eigen::Matrix3d eig(const btMatrix3x3& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}

std::unique_ptr<btCollisionShape> make_shape(Primitive::Shape s, const Eigen::Vector3d& size) {
  switch (s) {
    case Primitive::Shape::Box:
      return std::make_unique<btBoxShape>(btv(size));
    case Primitive::Shape::Cylinder:
      return std::make_unique<btCylinderShapeZ>(btv(size));
    case Primitive::Shape::Sphere:
      return std::make_unique<btSphereShape>(btScalar(size.x()));
  }
  return nullptr;
}

/// The Bullet world of one episode. Rebuilt by every reset(), so an episode depends only on its
/// inputs.
struct Physics {
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  /// The robot's multibodies: one, or with the trunk welded (fixed gaze) one per arm.
  std::vector<std::unique_ptr<btMultiBody>> bodies;
  std::array<btMultiBody*, kNumLinks> body_of{};  ///< null: not simulated (the welded trunk)
  std::array<int, kNumLinks> local{};             ///< the link's index in its multibody
  std::array<btMultiBodyLinkCollider*, kNumLinks> collider{};  ///< null when not simulated
  std::array<bool, kNumLinks> kinematic{};  ///< follows its joint target exactly (kin_q)
  std::array<double, kNumLinks> kin_q{};    ///< a kinematic link's joint position
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>>
      motors;  ///< indexed by link; null for fixed links
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::vector<std::unique_ptr<btRigidBody>> statics;
  std::unique_ptr<btRigidBody> cup;
  std::unique_ptr<btRigidBody> interactor_arm;
  std::unique_ptr<btMultiBodyFixedConstraint> grasp;
  bool cup_in_world = false;

  ~Physics() {
    if (!world) return;
    if (grasp) world->removeMultiBodyConstraint(grasp.get());
    for (auto& m : motors)
      if (m) world->removeMultiBodyConstraint(m.get());
    for (auto& l : limits) world->removeMultiBodyConstraint(l.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    for (auto& b : bodies) world->removeMultiBody(b.get());
    if (cup && cup_in_world) world->removeRigidBody(cup.get());
    if (interactor_arm) world->removeRigidBody(interactor_arm.get());
    for (auto& s : statics) world->removeRigidBody(s.get());
    for (auto* b : {cup.get(), interactor_arm.get()})
      if (b) delete b->getMotionState();
    for (auto& s : statics) delete s->getMotionState();
  }
};

enum class Phase { Idle, Waiting, Reach, Carry, Retract };

class BulletWorld final : public Simulator {
 public:
  explicit BulletWorld(const PluginArgs& args)
      : cfg_(read_config(args)),
        model_(cfg_.geometry),
        rng_(derive_seed(args.seed, "bullet.world")) {
    dt_ = 1.0 / cfg_.physics_hz;
    const RoadmapTask t = model_.task();
    home_ = t.target({cfg_.w.cup_home.x, cfg_.w.cup_home.y});
    home_.z() = cfg_.geometry.table_top + 0.5 * cfg_.w.cup_height;
    if (cfg_.w.tray_cell.has_value()) {
      tray_center_ = t.target({cfg_.w.tray_cell->x, cfg_.w.tray_cell->y});
      tray_center_.z() = cfg_.geometry.table_top + 0.5 * cfg_.w.tray_size.z();
    }
  }

  const KinematicModel& kinematics() const override { return model_; }

  void set_roadmap(const Roadmap& roadmap) override {
    if (roadmap.chain_id != model_.chain_id())
      throw std::invalid_argument("bullet: roadmap was grown for chain '" + roadmap.chain_id +
                                  "', this robot is '" + model_.chain_id() + "'");
    const RoadmapTask t = model_.task();
    if (roadmap.nodes.empty() || roadmap.cols != t.cols || roadmap.rows != t.rows ||
        static_cast<int>(roadmap.nodes.size()) != roadmap.size())
      throw std::invalid_argument("bullet: roadmap needs " + std::to_string(t.cols) + " x " +
                                  std::to_string(t.rows) + " nodes");
    std::vector<Eigen::VectorXd> full;
    for (const auto& n : roadmap.nodes) {
      if (n.posture.size() != static_cast<Eigen::Index>(model_.joints().size()))
        throw std::invalid_argument("bullet: a roadmap node's posture has " +
                                    std::to_string(n.posture.size()) + " joints, the chain has " +
                                    std::to_string(model_.joints().size()));
      full.push_back(model_.expand(n.posture, 0.0));
    }
    roadmap_ = roadmap;
    node_full_ = std::move(full);
    has_roadmap_ = true;
  }

  using Simulator::reset;
  void reset(GridCell start, bool hand_closed) override {
    if (!has_roadmap_) throw std::logic_error("bullet: reset() before set_roadmap()");
    if (!roadmap_.contains(start))
      throw std::out_of_range("bullet: start cell (" + std::to_string(start.x) + ", " +
                              std::to_string(start.y) + ") is off the grid");
    phys_.reset();
    phys_ = std::make_unique<Physics>();
    cell_ = start;
    // A closed hand at reset is built with the fingers closed, so the first frame and the first
    // push look and act as after a HandClose (built open and closed during the first step, a push
    // from a cell next to the cup only tilted it 7-25 degrees). Only in the cup's own cell, where
    // closed fingers would be built inside the cup, are they built open and closed during the
    // first control step.
    hand_closed_ = hand_closed;
    finger_target_ = hand_closed_ ? cfg_.geometry.finger_travel : 0.0;
    const bool in_cup_cell = start.x == cfg_.w.cup_home.x && start.y == cfg_.w.cup_home.y;
    close_on_first_step_ = hand_closed_ && in_cup_cell;
    grasped_ = false;
    restore_cup_mask_ = false;
    contact_run_ = 0;
    phase_ = Phase::Idle;
    phase_step_ = 0;
    delay_left_ = 0;
    time_ = 0.0;
    target_ = node_full_[static_cast<std::size_t>(roadmap_.index(start))];
    if (hand_closed_ && !close_on_first_step_) {
      target_[kRFingerA] = finger_target_;
      target_[kRFingerB] = finger_target_;
    }
    build(target_, placement());
    was_reset_ = true;
  }

  void step(Action action) override {
    if (!was_reset_) throw std::logic_error("bullet: step() before reset()");
    Physics& P = *phys_;
    Eigen::VectorXd from = target_, to = target_;
    const double finger_from = close_on_first_step_ ? 0.0 : finger_target_;
    bool closing = close_on_first_step_ && finger_target_ > 0.0;
    close_on_first_step_ = false;
    switch (action) {
      case Action::North:
      case Action::East:
      case Action::South:
      case Action::West: {
        const GridCell n = neighbour(cell_, action);
        if (roadmap_.contains(n)) {
          cell_ = n;
          to = node_full_[static_cast<std::size_t>(roadmap_.index(n))];
        }
        break;
      }
      case Action::HandClose:
        hand_closed_ = true;
        if (!grasped_) finger_target_ = cfg_.geometry.finger_travel;
        closing = !grasped_;
        break;
      case Action::HandOpen:
        hand_closed_ = false;
        finger_target_ = 0.0;
        if (grasped_) release();
        break;
    }
    contact_run_ = 0;
    const int n = cfg_.move_substeps;
    for (int k = 1; k <= n; ++k) {
      const double a = std::min(1.0, static_cast<double>(k) / (n - cfg_.settle_substeps));
      const double b = std::min(1.0, static_cast<double>(k) / cfg_.hand_substeps);
      for (int i = 0; i < kNumLinks; ++i) {
        const auto li = static_cast<std::size_t>(i);
        if (!P.motors[li]) continue;
        double q = from[i] + (to[i] - from[i]) * a;
        if (i == kRFingerA || i == kRFingerB)
          q = grasped_ ? held_finger_[i - kRFingerA]
                       : finger_from + (finger_target_ - finger_from) * b;
        P.motors[static_cast<std::size_t>(i)]->setPositionTarget(btScalar(q),
                                                                 btScalar(cfg_.motor_gain));
      }
      P.world->stepSimulation(btScalar(dt_), 0, btScalar(dt_));
      time_ += dt_;
      if (phase_ == Phase::Carry) carry_substep(k, n);
      if (closing && !grasped_ && cfg_.grasp) try_grasp();
    }
    target_ = to;
    // A kinematic link is only ever drawn after the step, when it is at its target.
    for (int i = 0; i < kNumLinks; ++i)
      if (P.kinematic[static_cast<std::size_t>(i)]) P.kin_q[static_cast<std::size_t>(i)] = to[i];
    if (restore_cup_mask_) {
      set_cup_mask(kGroupRobot | kGroupStatic);
      restore_cup_mask_ = false;
    }
    interactor_step();
  }

  GridCell hand_cell() const override { return cell_; }

  void scene(SceneView& out) const override {
    out.primitives.clear();
    out.cameras.clear();
    if (!phys_) return;
    const Physics& P = *phys_;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(kNumLinks);
    for (int i = 0; i < kNumLinks; ++i)
      if (model_.links()[static_cast<std::size_t>(i)].joint != LinkSpec::Joint::Fixed)
        q[i] = joint_pos(i);
    const auto f = model_.link_frames(q);
    const LinkSpec base = model_.base_spec();
    out.primitives.push_back(prim(base, model_.base_pose()));
    for (int i = 0; i < kNumLinks; ++i) {
      const LinkSpec& l = model_.links()[static_cast<std::size_t>(i)];
      if (!l.visible) continue;
      const btMultiBodyLinkCollider* c = P.collider[static_cast<std::size_t>(i)];
      if (c) {
        const btTransform& tr = c->getWorldTransform();
        out.primitives.push_back(prim(l, Pose{eig(tr.getBasis()), eig(tr.getOrigin())}, true));
      } else {
        out.primitives.push_back(prim(l, f[static_cast<std::size_t>(i)]));
      }
    }
    Primitive table;
    table.shape = Primitive::Shape::Box;
    table.position = table_center();
    table.size = table_half();
    table.shade = cfg_.w.table_shade;
    table.name = "table";
    out.primitives.push_back(table);
    if (cfg_.w.tray_cell.has_value()) {
      Primitive tray;
      tray.shape = Primitive::Shape::Box;
      tray.position = tray_center_;
      tray.size = 0.5 * cfg_.w.tray_size;
      tray.shade = cfg_.w.tray_shade;
      tray.name = "tray";
      out.primitives.push_back(tray);
    }
    Primitive cup;
    cup.shape = Primitive::Shape::Cylinder;
    const Pose cp = cup_pose();
    cup.position = cp.p;
    cup.orientation = Eigen::Quaterniond(cp.R);
    cup.size = {cfg_.w.cup_radius, cfg_.w.cup_radius, 0.5 * cfg_.w.cup_height};
    cup.shade = cfg_.w.cup_shade;
    cup.name = "cup";
    out.primitives.push_back(cup);
    if (interactor_active()) {
      const Eigen::Vector3d s = interactor_shoulder(), h = interactor_hand_;
      Primitive arm;
      arm.shape = Primitive::Shape::Box;
      arm.position = 0.5 * (s + h);
      arm.orientation =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitY(), (h - s).normalized());
      arm.size = {0.035, 0.5 * (h - s).norm(), 0.035};
      arm.shade = cfg_.w.interactor_shade;
      arm.name = "interactor_arm";
      out.primitives.push_back(arm);
      Primitive hand = arm;
      hand.position = h;
      hand.size = {0.045, 0.05, 0.02};
      hand.name = "interactor_hand";
      out.primitives.push_back(hand);
    }
    Eigen::Vector3d le, re, fw, up;
    model_.eyes(f, le, re, fw, up);
    for (int e = 0; e < 2; ++e) {
      Camera cam;
      cam.name = e == 0 ? "left_eye" : "right_eye";
      cam.position = e == 0 ? le : re;
      cam.target = cam.position + fw;
      cam.up = up;
      cam.fov_y_deg = cfg_.w.fov_y_deg;
      out.cameras.push_back(cam);
    }
    out.background = cfg_.w.background;
    out.time = time_;
  }

  GroundTruth ground_truth() const override {
    GroundTruth g;
    g.hand = cell_;
    g.hand_closed = hand_closed_;
    g.cup_grasped = grasped_;
    g.interactor_active = interactor_active();
    if (!phys_) return g;
    const Pose cp = cup_pose();
    g.cup_position = cp.p;
    g.cup_tilt_deg = std::acos(std::clamp(cp.R(2, 2), -1.0, 1.0)) * 180.0 / kPi;
    g.cup_toppled = toppled(cp);
    g.cup_on_tray = on_tray(cp);
    g.cup_displaced = !g.cup_toppled && !grasped_ && phase_ != Phase::Carry && !g.cup_on_tray &&
                      (cp.p.head<2>() - home_.head<2>()).norm() > kCupDisplacedMetres;
    SceneView view;  // how much of the cup the robot's own body hides (for evaluation only)
    scene(view);
    g.cup_occluded_share = cup_occluded_share(view);
    g.cup_occluded = g.cup_occluded_share > kCupOccludedShare;
    return g;
  }

 private:
  Eigen::Vector3d table_half() const { return {0.5, 0.36, 0.5 * cfg_.geometry.table_top}; }
  Eigen::Vector3d table_center() const { return {0.15, 0.485, 0.5 * cfg_.geometry.table_top}; }
  bool interactor_active() const {
    return phase_ == Phase::Reach || phase_ == Phase::Carry || phase_ == Phase::Retract;
  }
  Eigen::Vector3d interactor_shoulder() const {
    return {home_.x(), table_center().y() + table_half().y() + 0.3, cfg_.geometry.table_top + 0.45};
  }
  Eigen::Vector3d interactor_rest() const {
    return interactor_shoulder() + Eigen::Vector3d(0, -0.25, -0.1);
  }

  Primitive prim(const LinkSpec& l, const Pose& frame, bool at_com = false) const {
    Primitive p;
    p.shape = l.shape;
    p.position = at_com ? frame.p : frame * l.com;
    p.orientation = Eigen::Quaterniond(frame.R);
    p.size = l.size;
    p.shade = l.shade;
    p.name = l.name;
    return p;
  }

  Pose cup_pose() const {
    if (phase_ == Phase::Carry) return carried_;
    const btTransform& tr = phys_->cup->getWorldTransform();
    return {eig(tr.getBasis()), eig(tr.getOrigin())};
  }

  /// `R` without its tilt: the rotation about the vertical that keeps R's heading.
  static Eigen::Matrix3d upright(const Eigen::Matrix3d& R) {
    Eigen::Vector3d x = R.col(0);
    x.z() = 0.0;
    if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
    x.normalize();
    Eigen::Matrix3d U;
    U.col(0) = x;
    U.col(2) = Eigen::Vector3d::UnitZ();
    U.col(1) = U.col(2).cross(x);
    return U;
  }

  bool toppled(const Pose& cp) const {
    const double tilt = std::acos(std::clamp(cp.R(2, 2), -1.0, 1.0)) * 180.0 / kPi;
    return tilt > cfg_.topple_deg || cp.p.z() < cfg_.geometry.table_top - 0.02;
  }

  double tray_top() const { return cfg_.geometry.table_top + cfg_.w.tray_size.z(); }

  /// The cup stands on the tray: not toppled, not held (by the hand or the interactor), its centre
  /// within the tray's footprint and its lowest point within 5 mm of the tray's top.
  bool on_tray(const Pose& cp) const {
    if (!cfg_.w.tray_cell.has_value() || grasped_ || phase_ == Phase::Carry || toppled(cp))
      return false;
    if (std::abs(cp.p.x() - tray_center_.x()) > 0.5 * cfg_.w.tray_size.x() ||
        std::abs(cp.p.y() - tray_center_.y()) > 0.5 * cfg_.w.tray_size.y())
      return false;
    const double c = std::min(1.0, std::abs(cp.R(2, 2)));
    const double lowest =
        cp.p.z() - 0.5 * cfg_.w.cup_height * c - cfg_.w.cup_radius * std::sqrt(1.0 - c * c);
    return std::abs(lowest - tray_top()) < 0.005;
  }

  /// Where an upright cup set down at `p` (x, y) stands, at rest: on the tray's top when its
  /// centre is over the tray; on the table otherwise, moved out just clear of the tray's edge if
  /// it would stand partly on it (it would tip over the edge, or in Bullet balance on it).
  Eigen::Vector3d set_down(Eigen::Vector3d p) const {
    p.z() = cfg_.geometry.table_top + 0.5 * cfg_.w.cup_height;
    if (!cfg_.w.tray_cell.has_value()) return p;
    const Eigen::Vector2d half = 0.5 * cfg_.w.tray_size.head<2>();
    const Eigen::Vector2d rel = p.head<2>() - tray_center_.head<2>();
    if (std::abs(rel.x()) <= half.x() && std::abs(rel.y()) <= half.y()) {
      p.z() = tray_top() + 0.5 * cfg_.w.cup_height;
      return p;
    }
    // Nearest point of the tray's footprint; the cup's disc must clear it (with 1 mm to spare).
    const Eigen::Vector2d nearest = rel.cwiseMax(-half).cwiseMin(half);
    const Eigen::Vector2d out = rel - nearest;
    const double clear = cfg_.w.cup_radius + 0.001;
    if (out.norm() < clear)
      p.head<2>() = tray_center_.head<2>() + nearest + clear * out.normalized();
    return p;
  }

  bool in_tray_cell() const {
    return cfg_.w.tray_cell.has_value() && cell_.x == cfg_.w.tray_cell->x &&
           cell_.y == cfg_.w.tray_cell->y;
  }

  /// Cup home pose with the placement jitter.
  Pose placement() {
    Pose p;
    p.p = home_;
    if (cfg_.cup_home_jitter > 0) {
      p.p.x() += rng_.uniform(-cfg_.cup_home_jitter, cfg_.cup_home_jitter);
      p.p.y() += rng_.uniform(-cfg_.cup_home_jitter, cfg_.cup_home_jitter);
    }
    return p;
  }

  // In `fixed` gaze the torso and head joints are welded at their held angles: held by motors they
  // gave under the arm's reaction torques, and the view tilted with the arm pose (the cup's image
  // row moved by up to 9 pixels, sd 2.1), which hides the cup (docs/stand-in-world.md, point 1).
  bool rigid(int i) const {
    return !cfg_.geometry.follow_pose &&
           (i == kTorsoYaw || i == kTorsoPitch || i == kNeckPan || i == kNeckTilt);
  }
  double joint_pos(int i) const {
    if (rigid(i)) return held_angle(i);
    const auto k = static_cast<std::size_t>(i);
    if (phys_->kinematic[k]) return phys_->kin_q[k];
    return phys_->body_of[k]->getJointPos(phys_->local[k]);
  }
  double held_angle(int i) const { return model_.held_torso_head()[i - kTorsoYaw]; }

  btCollisionShape* keep(std::unique_ptr<btCollisionShape> s) {
    phys_->shapes.push_back(std::move(s));
    return phys_->shapes.back().get();
  }

  void build(const Eigen::VectorXd& q0, const Pose& cup_at) {
    Physics& P = *phys_;
    P.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
    P.dispatcher = std::make_unique<btCollisionDispatcher>(P.collision_config.get());
    P.broadphase = std::make_unique<btDbvtBroadphase>();
    P.solver = std::make_unique<btMultiBodyConstraintSolver>();
    P.world = std::make_unique<btMultiBodyDynamicsWorld>(P.dispatcher.get(), P.broadphase.get(),
                                                         P.solver.get(), P.collision_config.get());
    P.world->setGravity(btVector3(0, 0, btScalar(-cfg_.gravity)));
    P.world->getSolverInfo().m_numIterations = cfg_.solver_iterations;

    // Robot: fixed-base multibodies, one link per LinkSpec, motors on every joint. With the trunk
    // welded (fixed gaze) each arm hangs from a body that cannot move, so each arm is its own
    // fixed-base multibody rooted at the torso's frame: the same dynamics, but a constraint row
    // (every motor is one) only walks its own arm's links, and Bullet's cost per row grows with
    // the multibody's link count. The welded trunk is drawn from the analytic frames.
    const auto& links = model_.links();
    Eigen::VectorXd q_full = q0;
    for (int i = 0; i < kNumLinks; ++i)
      if (rigid(i)) q_full[i] = held_angle(i);
    const auto frames = model_.link_frames(q_full);
    // root[i]: the first link of link i's multibody; -1: not simulated.
    std::array<int, kNumLinks> root{};
    std::vector<std::vector<int>> groups;
    for (int i = 0; i < kNumLinks; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const int parent = links[k].parent;
      root[k] = rigid(i) ? -1
                : parent >= 0 && root[static_cast<std::size_t>(parent)] >= 0
                    ? root[static_cast<std::size_t>(parent)]
                    : i;
      if (root[k] == i) groups.emplace_back();
      for (auto& g : groups)
        if (root[k] >= 0 && (g.empty() || g.front() == root[k])) {
          g.push_back(i);
          break;
        }
    }
    for (const auto& g : groups) {
      // The left arm touches nothing (no collider of it meets the cup): unless `left_arm` is
      // dynamic it follows its joint targets exactly, which is what its motors do to within their
      // tracking error, and costs no physics.
      if (g.front() == kLShoulderPitch && !cfg_.left_arm_dynamic) {
        for (int i : g) {
          P.kinematic[static_cast<std::size_t>(i)] = true;
          P.kin_q[static_cast<std::size_t>(i)] = q0[i];
        }
        continue;
      }
      const int n = static_cast<int>(g.size());
      auto body = std::make_unique<btMultiBody>(n, btScalar(0), btVector3(0, 0, 0), true, false);
      const int parent = links[static_cast<std::size_t>(g.front())].parent;
      if (parent < 0) {
        body->setBaseWorldTransform(
            btTransform(btQuaternion::getIdentity(), btv(model_.base_pose().p)));
      } else {
        // Bullet's link frame is the link's centre of mass with the link's orientation.
        const Pose& pf = frames[static_cast<std::size_t>(parent)];
        body->setBaseWorldTransform(
            btTransform(btm(pf.R), btv(pf * links[static_cast<std::size_t>(parent)].com)));
      }
      for (int j = 0; j < n; ++j) {
        P.body_of[static_cast<std::size_t>(g[static_cast<std::size_t>(j)])] = body.get();
        P.local[static_cast<std::size_t>(g[static_cast<std::size_t>(j)])] = j;
      }
      for (int j = 0; j < n; ++j) {
        const int i = g[static_cast<std::size_t>(j)];
        const LinkSpec& l = links[static_cast<std::size_t>(i)];
        btVector3 inertia(0, 0, 0);
        if (l.visible) {
          make_shape(l.shape, l.size)->calculateLocalInertia(btScalar(l.mass), inertia);
        } else {
          btSphereShape(0.02f).calculateLocalInertia(btScalar(l.mass), inertia);
        }
        // A floor on the inertia keeps the light wrist links from making the motor rows
        // ill-conditioned.
        inertia.setMax(btVector3(1, 1, 1) * btScalar(cfg_.inertia_floor));
        const Eigen::Vector3d parent_com =
            l.parent < 0 ? Eigen::Vector3d::Zero() : links[static_cast<std::size_t>(l.parent)].com;
        const btVector3 e = btv(l.pivot - parent_com), d = btv(l.com);
        const int lp = l.parent >= 0 && P.body_of[static_cast<std::size_t>(l.parent)] == body.get()
                           ? P.local[static_cast<std::size_t>(l.parent)]
                           : -1;
        if (rigid(i)) {
          // Bullet's revolute frame at angle q rotates parent vectors by quat(axis, -q).
          body->setupFixed(j, btScalar(l.mass), inertia, lp,
                           btQuaternion(btv(l.axis), btScalar(-held_angle(i))), e, d, true);
          continue;
        }
        switch (l.joint) {
          case LinkSpec::Joint::Revolute:
            body->setupRevolute(j, btScalar(l.mass), inertia, lp, btQuaternion::getIdentity(),
                                btv(l.axis), e, d, true);
            break;
          case LinkSpec::Joint::Prismatic:
            body->setupPrismatic(j, btScalar(l.mass), inertia, lp, btQuaternion::getIdentity(),
                                 btv(l.axis), e, d, true);
            break;
          case LinkSpec::Joint::Fixed:
            body->setupFixed(j, btScalar(l.mass), inertia, lp, btQuaternion::getIdentity(), e, d,
                             true);
            break;
        }
      }
      body->finalizeMultiDof();
      body->setHasSelfCollision(false);
      body->setLinearDamping(0.01f);
      body->setAngularDamping(0.01f);
      for (int j = 0; j < n; ++j) {
        const int i = g[static_cast<std::size_t>(j)];
        if (links[static_cast<std::size_t>(i)].joint != LinkSpec::Joint::Fixed && !rigid(i))
          body->setJointPos(j, btScalar(q0[i]));
      }
      P.world->addMultiBody(body.get());
      btAlignedObjectArray<btQuaternion> scratch_q;
      btAlignedObjectArray<btVector3> scratch_m;
      body->forwardKinematics(scratch_q, scratch_m);
      body->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
      // Every link gets a collider: Bullet solves a link's motor only when the link has one.
      // Links that do not touch the cup get an empty collision mask.
      for (int j = 0; j < n; ++j) {
        const int i = g[static_cast<std::size_t>(j)];
        const LinkSpec& l = links[static_cast<std::size_t>(i)];
        auto c = std::make_unique<btMultiBodyLinkCollider>(body.get(), j);
        c->setCollisionShape(
            keep(l.visible ? make_shape(l.shape, l.size) : std::make_unique<btSphereShape>(0.01f)));
        c->setFriction(btScalar(i == kRFingerA || i == kRFingerB ? cfg_.finger_friction : 0.5));
        const btVector3 pos = body->localPosToWorld(j, btVector3(0, 0, 0));
        const btMatrix3x3 rot = body->localFrameToWorld(j, btMatrix3x3::getIdentity());
        c->setWorldTransform(btTransform(rot, pos));
        P.world->addCollisionObject(c.get(), kGroupRobot, l.collides ? kGroupCup : 0);
        body->getLink(j).m_collider = c.get();
        P.collider[static_cast<std::size_t>(i)] = c.get();
        P.colliders.push_back(std::move(c));
      }
      P.bodies.push_back(std::move(body));
    }
    P.motors.resize(kNumLinks);
    const double finger_scale = 1.0;
    for (int i = 0; i < kNumLinks; ++i) {
      const LinkSpec& l = links[static_cast<std::size_t>(i)];
      if (l.joint == LinkSpec::Joint::Fixed || rigid(i) || !P.body_of[static_cast<std::size_t>(i)])
        continue;
      const double effort =
          l.max_effort * (i == kRFingerA || i == kRFingerB ? finger_scale : cfg_.effort_scale);
      btMultiBody* body = P.body_of[static_cast<std::size_t>(i)];
      const int j = P.local[static_cast<std::size_t>(i)];
      auto m =
          std::make_unique<btMultiBodyJointMotor>(body, j, btScalar(0), btScalar(effort * dt_));
      m->setVelocityTarget(0, 1);
      m->setPositionTarget(btScalar(q0[i]), btScalar(cfg_.motor_gain));
      P.world->addMultiBodyConstraint(m.get());
      P.motors[static_cast<std::size_t>(i)] = std::move(m);
      if (cfg_.joint_limits) {
        auto lim = std::make_unique<btMultiBodyJointLimitConstraint>(body, j, btScalar(l.lower),
                                                                     btScalar(l.upper));
        P.world->addMultiBodyConstraint(lim.get());
        P.limits.push_back(std::move(lim));
      }
    }

    // Table (a block standing on the floor) and the floor.
    auto add_static = [&](btCollisionShape* s, const btVector3& at) {
      btRigidBody::btRigidBodyConstructionInfo info(
          0, new btDefaultMotionState(btTransform(btQuaternion::getIdentity(), at)), s);
      info.m_friction = btScalar(cfg_.table_friction);
      auto b = std::make_unique<btRigidBody>(info);
      P.world->addRigidBody(b.get(), kGroupStatic, kGroupCup);
      P.statics.push_back(std::move(b));
    };
    add_static(keep(std::make_unique<btBoxShape>(btv(table_half()))), btv(table_center()));
    add_static(keep(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0)),
               btVector3(0, 0, 0));
    // The tray (with `tray_cell`): a thin static box on the table, touched only by the cup.
    if (cfg_.w.tray_cell.has_value())
      add_static(keep(std::make_unique<btBoxShape>(btv(0.5 * cfg_.w.tray_size))),
                 btv(tray_center_));

    // Cup: a light cylinder standing upright.
    {
      btCollisionShape* s = keep(std::make_unique<btCylinderShapeZ>(
          btVector3(btScalar(cfg_.w.cup_radius), btScalar(cfg_.w.cup_radius),
                    btScalar(0.5 * cfg_.w.cup_height))));
      btVector3 inertia;
      s->calculateLocalInertia(btScalar(cfg_.cup_mass), inertia);
      btRigidBody::btRigidBodyConstructionInfo info(btScalar(cfg_.cup_mass),
                                                    new btDefaultMotionState(), s, inertia);
      info.m_friction = btScalar(cfg_.cup_friction);
      info.m_rollingFriction = btScalar(cfg_.cup_rolling_friction);
      info.m_spinningFriction = btScalar(cfg_.cup_spinning_friction);
      info.m_linearDamping = btScalar(cfg_.cup_damping);
      info.m_angularDamping = btScalar(cfg_.cup_damping);
      P.cup = std::make_unique<btRigidBody>(info);
      // It may sleep only when truly at rest (Bullet's default thresholds would freeze a slowly
      // tipping cup).
      P.cup->setSleepingThresholds(0.01f, 0.02f);
      place_cup(cup_at);
      P.world->addRigidBody(P.cup.get(), kGroupCup, kGroupRobot | kGroupStatic);
      P.cup_in_world = true;
    }

    // Interactor's arm: a kinematic body that touches nothing (it moves the cup by placing it).
    {
      btCollisionShape* s = keep(std::make_unique<btBoxShape>(btVector3(0.035f, 0.15f, 0.035f)));
      btRigidBody::btRigidBodyConstructionInfo info(
          0,
          new btDefaultMotionState(
              btTransform(btQuaternion::getIdentity(), btv(interactor_rest()))),
          s);
      P.interactor_arm = std::make_unique<btRigidBody>(info);
      P.interactor_arm->setCollisionFlags(P.interactor_arm->getCollisionFlags() |
                                          btCollisionObject::CF_KINEMATIC_OBJECT);
      P.interactor_arm->setActivationState(DISABLE_DEACTIVATION);
      P.world->addRigidBody(P.interactor_arm.get(), kGroupInteractor, 0);
    }
    interactor_hand_ = interactor_rest();
  }

  void place_cup(const Pose& p) {
    btRigidBody* c = phys_->cup.get();
    const btTransform tr(btm(p.R), btv(p.p));
    c->setWorldTransform(tr);
    c->setInterpolationWorldTransform(tr);
    c->getMotionState()->setWorldTransform(tr);
    c->setLinearVelocity(btVector3(0, 0, 0));
    c->setAngularVelocity(btVector3(0, 0, 0));
    c->setInterpolationLinearVelocity(btVector3(0, 0, 0));
    c->setInterpolationAngularVelocity(btVector3(0, 0, 0));
    c->clearForces();
    c->activate(true);
  }

  void set_cup_mask(int mask) {
    Physics& P = *phys_;
    if (!P.cup_in_world) return;
    P.world->removeRigidBody(P.cup.get());
    P.world->addRigidBody(P.cup.get(), kGroupCup, mask);
    P.cup->activate(true);
  }

  /// Both fingers touching the cup (closer than grasp_contact_distance) for grasp_stable_substeps
  /// substeps in a row, with the cup nearly upright: the cup is fixed to the palm.
  void try_grasp() {
    Physics& P = *phys_;
    if (!P.cup_in_world || phase_ != Phase::Idle) return;
    bool touch[2] = {false, false};
    const btCollisionObject* fingers[2] = {P.collider[kRFingerA], P.collider[kRFingerB]};
    const int nm = P.dispatcher->getNumManifolds();
    for (int m = 0; m < nm; ++m) {
      const btPersistentManifold* man = P.dispatcher->getManifoldByIndexInternal(m);
      const btCollisionObject* a = man->getBody0();
      const btCollisionObject* b = man->getBody1();
      const btCollisionObject* other = a == P.cup.get() ? b : (b == P.cup.get() ? a : nullptr);
      if (!other) continue;
      for (int k = 0; k < 2; ++k) {
        if (other != fingers[k]) continue;
        for (int c = 0; c < man->getNumContacts(); ++c)
          if (man->getContactPoint(c).getDistance() < cfg_.grasp_contact_distance) touch[k] = true;
      }
    }
    const Pose cp = cup_pose();
    const double tilt = std::acos(std::clamp(cp.R(2, 2), -1.0, 1.0)) * 180.0 / kPi;
    if (touch[0] && touch[1] && tilt < cfg_.grasp_max_tilt_deg) {
      ++contact_run_;
    } else {
      contact_run_ = 0;
    }
    if (contact_run_ < cfg_.grasp_stable_substeps) return;
    // The cup is held where it is, lifted by grasp_lift, and stops colliding with the hand.
    btMultiBody* hand = P.body_of[kRHandRot];
    const int hand_link = P.local[kRHandRot];
    const btVector3 link_pos = hand->localPosToWorld(hand_link, btVector3(0, 0, 0));
    const btMatrix3x3 link_rot = hand->localFrameToWorld(hand_link, btMatrix3x3::getIdentity());
    const btVector3 cup_target = btv(cp.p) + btVector3(0, 0, btScalar(cfg_.w.cup_lift));
    const btVector3 pivot_in_hand = link_rot.transpose() * (cup_target - link_pos);
    // grasp_hold: upright holds it upright (its yaw kept): a grasp straightens a slightly leaning
    // cup, so repeated grasps and releases do not add up its tilt.
    const btMatrix3x3 frame_in_hand =
        link_rot.transpose() * btm(cfg_.grasp_upright ? upright(cp.R) : cp.R);
    P.grasp = std::make_unique<btMultiBodyFixedConstraint>(
        hand, hand_link, P.cup.get(), pivot_in_hand, btVector3(0, 0, 0), frame_in_hand,
        btMatrix3x3::getIdentity());
    P.grasp->setMaxAppliedImpulse(btScalar(5.0 * cfg_.cup_mass));
    P.world->addMultiBodyConstraint(P.grasp.get());
    set_cup_mask(kGroupStatic);
    held_finger_[0] = joint_pos(kRFingerA);
    held_finger_[1] = joint_pos(kRFingerB);
    grasped_ = true;
  }

  void release() {
    Physics& P = *phys_;
    if (P.grasp) {
      P.world->removeMultiBodyConstraint(P.grasp.get());
      P.grasp.reset();
    }
    // grasp_hold: upright sets it down upright on the table under where it was held, at rest
    // (dropped from the lift height it lands a few millimetres off and leaning, and repeated grasps
    // walk it away: 5 of 20 grasp-carry-release cycles at the home cell held, 20 of 20 upright).
    // Released in the home cell with release_home, it goes on its home spot; released in the tray's
    // cell, on the tray's centre; elsewhere next to the tray, clear of its edge (set_down).
    if (cfg_.grasp_upright) {
      const Pose held = cup_pose();
      Pose down{upright(held.R), held.p};
      if (cfg_.release_home && in_home_cell()) {
        down.p.x() = home_.x();
        down.p.y() = home_.y();
      } else if (in_tray_cell()) {
        down.p.x() = tray_center_.x();
        down.p.y() = tray_center_.y();
      }
      down.p = set_down(down.p);
      place_cup(down);
    }
    grasped_ = false;
    P.cup->activate(true);
    restore_cup_mask_ = true;  // after this step, once the fingers have opened
  }

  // ---- the interactor (one decision per control step) ----
  /// The cup lies toppled, stands on the tray, or (with `interactor_returns: displaced`) stands
  /// more than `interactor_return_radii` cup radii from its home, where a release left it.
  bool needs_return(const Pose& cp) const {
    if (toppled(cp) || on_tray(cp)) return true;
    if (!cfg_.w.returns_displaced) return false;
    return (cp.p.head<2>() - home_.head<2>()).norm() >
           cfg_.interactor_return_radii * cfg_.w.cup_radius;
  }

  bool hand_in_interactor_region() const {
    const auto& r = cfg_.w.hand_cells;
    return cell_.x >= r[0] && cell_.y >= r[1] && cell_.x <= r[2] && cell_.y <= r[3];
  }

  /// A closed hand in the home cell: the interactor would set the cup down into the fingers, so it
  /// neither starts nor finishes a return then (an open hand's fingers are above the cup's rim).
  bool home_blocked() const { return hand_closed_ && in_home_cell(); }

  bool in_home_cell() const { return cell_.x == cfg_.w.cup_home.x && cell_.y == cfg_.w.cup_home.y; }

  void interactor_step() {
    if (!cfg_.interactor) return;
    Physics& P = *phys_;
    const Pose cp = cup_pose();
    switch (phase_) {
      case Phase::Idle:
        if (!grasped_ && needs_return(cp)) {
          phase_ = Phase::Waiting;
          // A cup set on the tray waits the tray's delay, any other the interactor's.
          delay_left_ = on_tray(cp) ? rng_.integer(cfg_.w.tray_delay_min, cfg_.w.tray_delay_max)
                                    : rng_.integer(cfg_.w.delay_min, cfg_.w.delay_max);
        }
        break;
      case Phase::Waiting:
        if (grasped_ || !needs_return(cp)) {
          phase_ = Phase::Idle;
          break;
        }
        if (delay_left_ > 0) --delay_left_;
        if (delay_left_ == 0 && hand_in_interactor_region() && !home_blocked()) {
          phase_ = Phase::Reach;
          phase_step_ = 0;
          reach_from_ = interactor_rest();
        }
        break;
      case Phase::Reach: {
        ++phase_step_;
        const double a = static_cast<double>(phase_step_) / cfg_.interactor_reach_steps;
        interactor_hand_ = reach_from_ + a * (cp.p + Eigen::Vector3d(0, 0, 0.06) - reach_from_);
        if (phase_step_ >= cfg_.interactor_reach_steps) {
          // Picks the cup up: it leaves the physics world until it is set down at home.
          phase_ = Phase::Carry;
          phase_step_ = 0;
          carry_from_ = cp;
          carry_to_ = placement();
          carried_ = cp;
          P.world->removeRigidBody(P.cup.get());
          P.cup_in_world = false;
        }
        break;
      }
      case Phase::Carry:
        if (phase_step_ < cfg_.interactor_carry_steps) ++phase_step_;  // holds it over home
        if (phase_step_ >= cfg_.interactor_carry_steps && !home_blocked()) {
          place_cup(carry_to_);
          P.world->addRigidBody(P.cup.get(), kGroupCup, kGroupRobot | kGroupStatic);
          P.cup_in_world = true;
          phase_ = Phase::Retract;
          phase_step_ = 0;
          reach_from_ = interactor_hand_;
        }
        break;
      case Phase::Retract: {
        ++phase_step_;
        const double a = static_cast<double>(phase_step_) / cfg_.interactor_retract_steps;
        interactor_hand_ = reach_from_ + a * (interactor_rest() - reach_from_);
        if (phase_step_ >= cfg_.interactor_retract_steps) {
          phase_ = Phase::Idle;
          interactor_hand_ = interactor_rest();
        }
        break;
      }
    }
    const Eigen::Vector3d s = interactor_shoulder();
    const Eigen::Quaterniond rot = Eigen::Quaterniond::FromTwoVectors(
        Eigen::Vector3d::UnitY(), (interactor_hand_ - s).normalized());
    const btTransform tr(
        btQuaternion(btScalar(rot.x()), btScalar(rot.y()), btScalar(rot.z()), btScalar(rot.w())),
        btv(0.5 * (s + interactor_hand_)));
    P.interactor_arm->getMotionState()->setWorldTransform(tr);
    P.interactor_arm->setWorldTransform(tr);
  }

  /// Carry phase, per substep: the cup moves with the interactor's hand from where it lay to home.
  void carry_substep(int k, int n) {
    const double a =
        std::min(1.0, (phase_step_ + static_cast<double>(k) / n) / cfg_.interactor_carry_steps);
    carried_.p = carry_from_.p + a * (carry_to_.p - carry_from_.p);
    const Eigen::Quaterniond q0(carry_from_.R), q1(carry_to_.R);
    carried_.R = q0.slerp(a, q1).toRotationMatrix();
    interactor_hand_ = carried_.p + Eigen::Vector3d(0, 0, 0.06);
  }

  const Config cfg_;
  const Humanoid model_;
  Rng rng_;
  double dt_ = 1.0 / 240.0;
  Eigen::Vector3d home_;
  Eigen::Vector3d tray_center_ = Eigen::Vector3d::Zero();  ///< centre of the tray box (with one)

  Roadmap roadmap_;
  std::vector<Eigen::VectorXd> node_full_;
  bool has_roadmap_ = false;

  std::unique_ptr<Physics> phys_;
  bool was_reset_ = false;
  GridCell cell_;
  Eigen::VectorXd target_;
  bool hand_closed_ = false;
  double finger_target_ = 0.0;
  bool close_on_first_step_ = false;
  double held_finger_[2] = {0.0, 0.0};
  bool grasped_ = false;
  bool restore_cup_mask_ = false;
  int contact_run_ = 0;
  double time_ = 0.0;

  Phase phase_ = Phase::Idle;
  int phase_step_ = 0;
  int delay_left_ = 0;
  Eigen::Vector3d interactor_hand_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d reach_from_ = Eigen::Vector3d::Zero();
  Pose carry_from_, carry_to_, carried_;
};

}  // namespace
}  // namespace skillab::bullet

SKILLAB_PLUGIN(skillab::Simulator, "bullet", "0.1.0", skillab::bullet::BulletWorld)
