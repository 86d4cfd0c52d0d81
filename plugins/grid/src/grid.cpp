// Simulator `grid`: the fast kinematic stand-in for the Bullet world. A hand jumps between the
// cells of the pose grid, a cup stands in one cell, topples when the hand moves into that cell, can
// be grasped by Hand-close there, and an interactor puts a toppled cup back at its home after a
// random delay, only while the hand is out of a region. No physics: every rule is a discrete event,
// so a step costs well under a microsecond. The scene is physically laid out (metres, z up, table
// top at z = 0) so that any renderer can draw it.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "skillab/config.hpp"
#include "skillab/occlusion.hpp"
#include "skillab/plugin.hpp"
#include "skillab/rng.hpp"
#include "skillab/simulator.hpp"
#include "skillab/state_io.hpp"
#include "skillab/world_knobs.hpp"

namespace skillab {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector2d;
using Eigen::Vector3d;

// Where a toppled cup falls: a fixed compass direction, or the direction the hand was moving.
enum class Fall { North, East, South, West, Push };
// The side from which an open hand may enter the upright cup's cell without toppling it (Any: every
// side, so only a closed hand topples it, as in the bullet world).
enum class Side { None, North, East, South, West, Any };

Vector3d to3(const std::vector<double>& v) { return Vector3d(v[0], v[1], v[2]); }

// The typed, immutable configuration.
struct GridConfig {
  int cols = 10;
  int rows = 5;
  double dx = 0.06, dy = 0.06;
  Vector3d origin{-0.27, 0.18, 0.07};  // hand target of cell (0, 0)
  double control_period = 0.125;       // seconds a control step stands for
  Vector3d light_direction{-0.3, -0.2, -1.0};

  WorldKnobs w;  // the knobs every world shares (skillab/world_knobs.hpp)

  // Cup.
  double topple_probability = 1.0;
  Fall topple_direction = Fall::West;
  Side safe_approach = Side::None;
  double grasp_probability = 0.8;
  bool failed_grasp_topples = false;  // as in the bullet world (README)
  bool release_topples = false;

  // Hand and arm.
  Vector3d hand_open_half{0.05, 0.04, 0.01};
  Vector3d hand_closed_half{0.035, 0.035, 0.028};
  float hand_shade = 0.6f;
  bool draw_arm = true;
  Vector3d shoulder{0.30, -0.08, 0.15};
  double arm_half_thickness = 0.02;
  float arm_shade = 0.5f;

  // Interactor.
  int arm_steps = 6;
  Vector3d interactor_shoulder{-0.05, 0.85, 0.30};

  // Table.
  Vector3d table_center{0.0, 0.35, -0.02};
  Vector3d table_half{0.70, 0.40, 0.02};

  // Eyes.
  Vector3d head{0.0, -0.10, 0.40};
  double pan_amplitude_deg = 8.0;
  double tilt_amplitude_deg = 4.0;

  Vector3d left_hand_center{-0.40, -0.05, 0.10};
};

// Positions and directions, in metres: finite and within a kilometre of the origin.
const Bounds kCoord = Bounds::range(-1000, 1000);

// The grid world's defaults for the knobs every world shares (plugins/grid/README.md).
WorldKnobDefaults grid_defaults() {
  WorldKnobDefaults d;
  d.cup_home = {2, 2};
  d.cup_radius = {0.03, Bounds::positive()};
  d.cup_height = {0.10, Bounds::positive()};
  d.cup_lift = {0.02, Bounds::at_least(0)};
  d.cup_shade = 0.9f;
  d.delay_min = 100;
  d.delay_max = 300;
  d.returns_displaced = false;
  d.interactor_shade = 0.8f;
  d.tray_size = {0.08, 0.08, 0.01};
  d.tray_shade = 0.7f;
  d.table_shade = 0.45f;
  d.gaze_point = Vector3d(0.0, 0.30, 0.0);
  d.baseline = {0.068, Bounds::at_least(0)};
  d.fov_y_deg = {50.0, Bounds::open(0, 180)};
  d.left_hand_radius = 0.10;
  d.background = 0.2f;
  return d;
}

GridConfig read_config(const PluginArgs& args) {
  GridConfig c;
  WorldKnobReader knobs(args, "grid");
  ConfigReader& r = knobs.top();
  c.cols = r.int_value("cols", c.cols, Bounds::range(1, 1000));
  c.rows = r.int_value("rows", c.rows, Bounds::range(1, 1000));
  const auto cell = r.numbers("cell_size", {c.dx, c.dy}, 2, Bounds::positive());
  c.dx = cell[0];
  c.dy = cell[1];
  c.origin = to3(r.numbers("grid_origin", {c.origin.x(), c.origin.y(), c.origin.z()}, 3, kCoord));
  c.control_period = r.number("control_period_s", c.control_period, Bounds::positive());
  c.light_direction = to3(r.numbers("light_direction", {-0.3, -0.2, -1.0}, 3, kCoord));
  if (c.light_direction.norm() == 0.0) r.fail("light_direction", "must not be the zero vector");

  c.w = knobs.read(grid_defaults(), c.cols, c.rows);

  {
    ConfigReader& q = knobs.cup();
    c.topple_probability =
        q.number("topple_probability", c.topple_probability, Bounds::range(0, 1));
    const std::string fall =
        q.text("topple_direction", "west", {"north", "east", "south", "west", "push"});
    c.topple_direction = fall == "north"   ? Fall::North
                         : fall == "east"  ? Fall::East
                         : fall == "south" ? Fall::South
                         : fall == "west"  ? Fall::West
                                           : Fall::Push;
    const std::string safe =
        q.text("safe_approach", "none", {"none", "north", "east", "south", "west", "any"});
    c.safe_approach = safe == "north"   ? Side::North
                      : safe == "east"  ? Side::East
                      : safe == "south" ? Side::South
                      : safe == "west"  ? Side::West
                      : safe == "any"   ? Side::Any
                                        : Side::None;
    c.grasp_probability = q.number("grasp_probability", c.grasp_probability, Bounds::range(0, 1));
    c.failed_grasp_topples = q.flag("failed_grasp_topples", c.failed_grasp_topples);
    c.release_topples = q.text("release", "upright", {"upright", "topple"}) == "topple";
  }
  {
    ConfigReader q(r.child("hand"), r.path() + ".hand");
    c.hand_open_half = to3(q.numbers("open_half_size", {0.05, 0.04, 0.01}, 3, Bounds::positive()));
    c.hand_closed_half =
        to3(q.numbers("closed_half_size", {0.035, 0.035, 0.028}, 3, Bounds::positive()));
    c.hand_shade = static_cast<float>(q.number("shade", c.hand_shade, Bounds::range(0, 1)));
    c.draw_arm = q.flag("draw_arm", c.draw_arm);
    c.shoulder = to3(q.numbers("shoulder", {0.30, -0.08, 0.15}, 3, kCoord));
    c.arm_half_thickness = q.number("arm_half_thickness", c.arm_half_thickness, Bounds::positive());
    c.arm_shade = static_cast<float>(q.number("arm_shade", c.arm_shade, Bounds::range(0, 1)));
    q.finish();
  }
  {
    ConfigReader& q = knobs.interactor();
    c.arm_steps = q.int_value("arm_steps", c.arm_steps, Bounds::range(1, 1000));
    c.interactor_shoulder = to3(q.numbers("shoulder", {-0.05, 0.85, 0.30}, 3, kCoord));
  }
  {
    ConfigReader& q = knobs.table();
    const auto ctr = q.numbers("center", {0.0, 0.35}, 2, kCoord);
    const auto size = q.numbers("size", {1.40, 0.80, 0.04}, 3, Bounds::positive());
    c.table_half = 0.5 * to3(size);
    c.table_center = Vector3d(ctr[0], ctr[1], -c.table_half.z());  // top at z = 0
  }
  {
    ConfigReader& q = knobs.eyes();
    c.head = to3(q.numbers("head", {0.0, -0.10, 0.40}, 3, kCoord));
    if ((*c.w.gaze_point - c.head).norm() < 1e-6) q.fail("gaze_point", "must differ from the head");
    c.pan_amplitude_deg = q.number("pan_amplitude_deg", c.pan_amplitude_deg, Bounds::range(0, 90));
    c.tilt_amplitude_deg =
        q.number("tilt_amplitude_deg", c.tilt_amplitude_deg, Bounds::range(0, 90));
  }
  c.left_hand_center = to3(knobs.left_hand().numbers("center", {-0.40, -0.05, 0.10}, 3, kCoord));
  knobs.finish();
  return c;
}

std::string fmt_num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The grid world has no joints: its "chain" is the grid geometry itself.
class GridKinematics final : public KinematicModel {
 public:
  explicit GridKinematics(const GridConfig& c) : c_(c) {
    id_ = "grid/v1 cols=" + std::to_string(c.cols) + " rows=" + std::to_string(c.rows) +
          " dx=" + fmt_num(c.dx) + " dy=" + fmt_num(c.dy) + " origin=(" + fmt_num(c.origin.x()) +
          "," + fmt_num(c.origin.y()) + "," + fmt_num(c.origin.z()) + ")";
  }
  std::string chain_id() const override { return id_; }
  const std::vector<JointInfo>& joints() const override { return joints_; }
  Eigen::VectorXd home_posture() const override { return Eigen::VectorXd(); }
  PostureFeatures forward(const Eigen::VectorXd& q) const override {
    if (q.size() != 0)
      throw std::invalid_argument("grid: the chain has no joints, got a posture of " +
                                  std::to_string(q.size()) + " values");
    PostureFeatures f;
    f.hand_position = c_.origin;
    f.palm_normal = -Vector3d::UnitZ();
    f.left_hand_position = c_.left_hand_center;
    f.head_position = c_.head;
    f.gaze_direction = (*c_.w.gaze_point - c_.head).normalized();
    return f;
  }
  RoadmapTask task() const override {
    RoadmapTask t;
    t.cols = c_.cols;
    t.rows = c_.rows;
    t.origin = c_.origin;
    t.dx = c_.dx;
    t.dy = c_.dy;
    t.left_hand_center = c_.left_hand_center;
    t.left_hand_radius = c_.w.left_hand_radius;
    t.gaze_target = *c_.w.gaze_point;
    return t;
  }

 private:
  const GridConfig& c_;
  std::string id_;
  std::vector<JointInfo> joints_;
};

enum class Cup { Upright, Toppled, Grasped };

// Unit vector of a move action in the table plane.
Vector2d move_dir(Action a) {
  switch (a) {
    case Action::North:
      return {0, 1};
    case Action::East:
      return {1, 0};
    case Action::South:
      return {0, -1};
    case Action::West:
      return {-1, 0};
    default:
      return {0, 1};
  }
}

Vector2d fall_dir(Fall f) {
  switch (f) {
    case Fall::North:
      return {0, 1};
    case Fall::East:
      return {1, 0};
    case Fall::South:
      return {0, -1};
    case Fall::West:
      return {-1, 0};
    case Fall::Push:
      break;
  }
  return {0, 1};
}

// The side of the cell the hand came from when it entered with `a`.
Side entry_side(Action a) {
  switch (a) {
    case Action::North:
      return Side::South;
    case Action::East:
      return Side::West;
    case Action::South:
      return Side::North;
    case Action::West:
      return Side::East;
    default:
      return Side::None;
  }
}

// The shortest rotation taking unit vector a to unit vector b (Eigen's FromTwoVectors, without the
// SVD it keeps for the antiparallel case).
Quaterniond rotation_between(const Vector3d& a, const Vector3d& b) {
  const double c = a.dot(b);
  if (c < -1.0 + 1e-12) {
    Vector3d axis = a.cross(Vector3d::UnitX());
    if (axis.norm() < 1e-6) axis = a.cross(Vector3d::UnitY());
    return Quaterniond(Eigen::AngleAxisd(std::numbers::pi, axis.normalized()));
  }
  const Vector3d v = a.cross(b);
  return Quaterniond(1.0 + c, v.x(), v.y(), v.z()).normalized();
}

// A box primitive spanning the segment a → b, `half` thick.
Primitive segment_box(const Vector3d& a, const Vector3d& b, double half, float shade,
                      const char* name) {
  Primitive p;
  p.shape = Primitive::Shape::Box;
  const Vector3d d = b - a;
  const double len = d.norm();
  p.position = 0.5 * (a + b);
  p.orientation =
      len > 1e-9 ? rotation_between(Vector3d::UnitX(), d / len) : Quaterniond::Identity();
  p.size = Vector3d(0.5 * len, half, half);
  p.shade = shade;
  p.name = name;
  return p;
}

class GridWorld final : public Simulator {
 public:
  explicit GridWorld(const PluginArgs& args) : c_(read_config(args)), kin_(c_), rng_(args.seed) {}

  const KinematicModel& kinematics() const override { return kin_; }

  void set_roadmap(const Roadmap& roadmap) override {
    if (roadmap.nodes.empty()) throw std::invalid_argument("grid: the roadmap has no nodes");
    if (roadmap.chain_id != kin_.chain_id())
      throw std::invalid_argument("grid: the roadmap was grown for chain '" + roadmap.chain_id +
                                  "', this world is '" + kin_.chain_id() + "'");
    if (roadmap.cols != c_.cols || roadmap.rows != c_.rows ||
        static_cast<int>(roadmap.nodes.size()) != roadmap.size())
      throw std::invalid_argument("grid: the roadmap is " + std::to_string(roadmap.cols) + " x " +
                                  std::to_string(roadmap.rows) + " with " +
                                  std::to_string(roadmap.nodes.size()) + " nodes, expected " +
                                  std::to_string(c_.cols) + " x " + std::to_string(c_.rows));
    targets_.assign(roadmap.nodes.size(), Vector3d::Zero());
    for (const auto& n : roadmap.nodes) {
      if (!roadmap.contains(n.cell))
        throw std::invalid_argument("grid: a roadmap node has a cell off the grid");
      targets_[static_cast<std::size_t>(roadmap.index(n.cell))] = n.target;
    }
    cols_ = roadmap.cols;
    rows_ = roadmap.rows;
    has_roadmap_ = true;
    started_ = false;
  }

  using Simulator::reset;
  void reset(GridCell start, bool hand_closed) override {
    if (!has_roadmap_) throw std::logic_error("grid: reset() before set_roadmap()");
    if (!on_grid(start))
      throw std::out_of_range("grid: start cell (" + std::to_string(start.x) + ", " +
                              std::to_string(start.y) + ") is off the " + std::to_string(cols_) +
                              " x " + std::to_string(rows_) + " grid");
    hand_ = start;
    closed_ = hand_closed;
    cup_ = Cup::Upright;
    cup_cell_ = c_.w.cup_home;
    fall_ = Vector2d(0, 1);
    since_topple_ = 0;
    delay_ = 0;
    active_ = false;
    arm_k_ = 0;
    steps_ = 0;
    started_ = true;
  }

  bool save_state(std::ostream& out) const override {
    write_header(out, "grid-state", 1);
    write_rng(out, rng_);
    const std::int64_t v[] = {
        started_,    hand_.x,     hand_.y,       closed_, static_cast<int>(cup_),
        cup_cell_.x, cup_cell_.y, since_topple_, delay_,  active_,
        arm_k_,      steps_};
    for (auto x : v) write_u64(out, static_cast<std::uint64_t>(x));
    write_f64(out, fall_.x());
    write_f64(out, fall_.y());
    return true;
  }

  void load_state(std::istream& in) override {
    read_header(in, "grid-state", 1);
    read_rng(in, rng_);
    std::int64_t v[12];
    for (auto& x : v) x = static_cast<std::int64_t>(read_u64(in));
    const double fx = read_f64(in), fy = read_f64(in);
    const GridCell hand{static_cast<int>(v[1]), static_cast<int>(v[2])};
    const GridCell cup{static_cast<int>(v[5]), static_cast<int>(v[6])};
    auto flag = [](std::int64_t x) { return x == 0 || x == 1; };
    if (!flag(v[0]) || !flag(v[3]) || !flag(v[9]) || v[4] < 0 || v[4] > 2 || !on_grid(hand) ||
        !on_grid(cup) || v[7] < -1 || v[7] > (1 << 30) || v[8] < 0 || v[8] > (1 << 30) ||
        v[10] < 0 || v[10] > (1 << 30) || v[11] < 0 || !std::isfinite(fx) || !std::isfinite(fy))
      throw std::runtime_error("grid state: corrupt values");
    started_ = v[0] != 0;
    hand_ = hand;
    closed_ = v[3] != 0;
    cup_ = static_cast<Cup>(v[4]);
    cup_cell_ = cup;
    since_topple_ = static_cast<int>(v[7]);
    delay_ = static_cast<int>(v[8]);
    active_ = v[9] != 0;
    arm_k_ = static_cast<int>(v[10]);
    steps_ = static_cast<long>(v[11]);
    fall_ = Vector2d(fx, fy);
  }

  void step(Action action) override {
    if (!started_) throw std::logic_error("grid: step() before reset()");
    switch (action) {
      case Action::North:
      case Action::East:
      case Action::South:
      case Action::West: {
        const GridCell next = neighbour(hand_, action);
        if (!on_grid(next)) break;  // off the grid: the pose is unchanged
        hand_ = next;
        if (cup_ == Cup::Upright && hand_ == cup_cell_) {
          const bool safe =
              !closed_ &&
              (c_.safe_approach == Side::Any ||
               (c_.safe_approach != Side::None && entry_side(action) == c_.safe_approach));
          if (!safe && rng_.bernoulli(c_.topple_probability))
            topple(c_.topple_direction == Fall::Push ? move_dir(action)
                                                     : fall_dir(c_.topple_direction));
        }
        break;
      }
      case Action::HandClose:
        if (closed_) break;
        closed_ = true;
        if (cup_ == Cup::Upright && hand_ == cup_cell_) {
          if (rng_.bernoulli(c_.grasp_probability))
            cup_ = Cup::Grasped;
          else if (c_.failed_grasp_topples)
            topple(c_.topple_direction == Fall::Push ? Vector2d(0, 1)
                                                     : fall_dir(c_.topple_direction));
        }
        break;
      case Action::HandOpen:
        if (!closed_) break;
        closed_ = false;
        if (cup_ == Cup::Grasped) {
          cup_cell_ = hand_;
          cup_ = Cup::Upright;
          if (c_.release_topples)
            topple(c_.topple_direction == Fall::Push ? Vector2d(0, 1)
                                                     : fall_dir(c_.topple_direction));
          else if (needs_return())
            start_wait();
        }
        break;
    }
    advance_interactor();
    ++steps_;
  }

  GridCell hand_cell() const override { return hand_; }

  void scene(SceneView& out) const override {
    out.primitives.clear();
    out.cameras.clear();
    out.light_direction = c_.light_direction;
    out.background = c_.w.background;
    out.time = static_cast<double>(steps_) * c_.control_period;

    Primitive table;
    table.shape = Primitive::Shape::Box;
    table.position = c_.table_center;
    table.size = c_.table_half;
    table.shade = c_.w.table_shade;
    table.name = "table";
    out.primitives.push_back(table);

    if (started_ && c_.w.tray_cell.has_value()) {
      const Vector3d t = cell_target(*c_.w.tray_cell);
      Primitive tray;
      tray.shape = Primitive::Shape::Box;
      tray.position = Vector3d(t.x(), t.y(), tray_half().z());
      tray.size = tray_half();
      tray.shade = c_.w.tray_shade;
      tray.name = "tray";
      out.primitives.push_back(tray);
    }

    if (started_) {
      Primitive cup;
      cup.shape = Primitive::Shape::Cylinder;
      cup.position = cup_position();
      if (cup_ == Cup::Toppled)
        cup.orientation = rotation_between(Vector3d::UnitZ(), Vector3d(fall_.x(), fall_.y(), 0));
      cup.size = Vector3d(c_.w.cup_radius, c_.w.cup_radius, 0.5 * c_.w.cup_height);
      cup.shade = c_.w.cup_shade;
      cup.name = "cup";
      out.primitives.push_back(cup);

      const Vector3d h = hand_position();
      Primitive hand;
      hand.shape = Primitive::Shape::Box;
      hand.position = h;
      hand.size = closed_ ? c_.hand_closed_half : c_.hand_open_half;
      hand.shade = c_.hand_shade;
      hand.name = "hand";
      out.primitives.push_back(hand);

      if (c_.draw_arm) {
        // The forearm reaches from the robot's shoulder to the back (south side) of the hand.
        const Vector3d wrist = h - Vector3d(0, hand.size.y(), 0);
        out.primitives.push_back(
            segment_box(c_.shoulder, wrist, c_.arm_half_thickness, c_.arm_shade, "arm"));
      }

      if (active_) {
        // The interactor reaches in from across the table (north) towards the cup's home.
        const double f = std::sin(std::numbers::pi * (arm_k_ + 1) / (c_.arm_steps + 1));
        const Vector3d home = cell_target(c_.w.cup_home);
        const Vector3d grab(home.x(), home.y() + c_.w.cup_radius + 0.03, c_.w.cup_height * 0.8);
        const Vector3d rest = c_.interactor_shoulder + Vector3d(0, -0.12, -0.05);
        const Vector3d wrist = rest + f * (grab - rest);
        out.primitives.push_back(segment_box(c_.interactor_shoulder, wrist, 0.03,
                                             c_.w.interactor_shade, "interactor_arm"));
        Primitive ih;
        ih.shape = Primitive::Shape::Sphere;
        ih.position = wrist;
        ih.size = Vector3d::Constant(0.035);
        ih.shade = c_.w.interactor_shade;
        ih.name = "interactor_hand";
        out.primitives.push_back(ih);
      }
    }
    add_eyes(out);
  }

  GroundTruth ground_truth() const override {
    GroundTruth g;
    g.hand = hand_;
    g.cup_toppled = cup_ == Cup::Toppled;
    g.cup_grasped = cup_ == Cup::Grasped;
    g.hand_closed = closed_;
    g.interactor_active = active_;
    g.cup_on_tray = cup_ == Cup::Upright && on_tray();
    // Upright in another cell than home (set down there): cells lie well over
    // kCupDisplacedMetres apart, so this is the shared distance rule on the grid's positions.
    g.cup_displaced = cup_ == Cup::Upright && !g.cup_on_tray && !(cup_cell_ == c_.w.cup_home);
    g.cup_position = started_ ? cup_position() : Vector3d::Zero();
    g.cup_tilt_deg = cup_ == Cup::Toppled ? 90.0 : 0.0;
    if (started_) {
      // How much of the cup the robot's own body hides (for evaluation only).
      SceneView view;
      scene(view);
      g.cup_occluded_share = cup_occluded_share(view);
      g.cup_occluded = g.cup_occluded_share > kCupOccludedShare;
    }
    return g;
  }

 private:
  bool on_grid(GridCell c) const { return c.x >= 0 && c.y >= 0 && c.x < cols_ && c.y < rows_; }
  Vector3d cell_target(GridCell c) const {
    return targets_[static_cast<std::size_t>(c.y * cols_ + c.x)];
  }
  Vector3d hand_position() const { return cell_target(hand_); }

  Vector3d cup_position() const {
    const double hh = 0.5 * c_.w.cup_height;
    switch (cup_) {
      case Cup::Upright: {
        const Vector3d t = cell_target(cup_cell_);
        return {t.x(), t.y(), base_height() + hh};
      }
      case Cup::Toppled: {
        // Lying on its side, pivoted over the rim in the fall direction.
        const Vector3d t = cell_target(cup_cell_);
        return {t.x() + fall_.x() * hh, t.y() + fall_.y() * hh, base_height() + c_.w.cup_radius};
      }
      case Cup::Grasped: {
        const Vector3d t = hand_position();
        return {t.x(), t.y(), hh + c_.w.cup_lift};
      }
    }
    return Vector3d::Zero();
  }

  // The cup's cell is the tray's.
  bool on_tray() const { return c_.w.tray_cell.has_value() && cup_cell_ == *c_.w.tray_cell; }
  // What the cup stands or lies on: the tray's top in its cell, else the table (z = 0).
  double base_height() const { return on_tray() ? 2.0 * tray_half().z() : 0.0; }
  Vector3d tray_half() const { return 0.5 * c_.w.tray_size; }

  void topple(const Vector2d& dir) {
    cup_ = Cup::Toppled;
    fall_ = dir;
    start_wait();
  }

  // A cup set on the tray waits the tray's delay, any other the interactor's.
  void start_wait() {
    since_topple_ = -1;  // 0 at the end of this step
    delay_ = cup_ == Cup::Upright && on_tray()
                 ? rng_.integer(c_.w.tray_delay_min, c_.w.tray_delay_max)
                 : rng_.integer(c_.w.delay_min, c_.w.delay_max);
  }

  // The cup lies toppled, stands on the tray, or (returns: displaced) stands upright away from
  // home.
  bool needs_return() const {
    return cup_ == Cup::Toppled || (cup_ == Cup::Upright && on_tray()) ||
           (c_.w.returns_displaced && cup_ == Cup::Upright && !(cup_cell_ == c_.w.cup_home));
  }

  // A closed hand in the home cell: the interactor would set the cup into it, so it waits.
  bool home_blocked() const { return closed_ && hand_ == c_.w.cup_home; }

  bool interactor_acts_at(GridCell h) const {
    return h.x >= c_.w.hand_cells[0] && h.y >= c_.w.hand_cells[1] && h.x <= c_.w.hand_cells[2] &&
           h.y <= c_.w.hand_cells[3];
  }

  // The interactor: waits `delay_` steps after a topple, then (when the hand is in
  // interactor.hand_cells) reaches in for arm_steps steps and puts the cup back upright at home
  // half-way through.
  void advance_interactor() {
    if (active_) {
      if (++arm_k_ >= c_.arm_steps) active_ = false;
    } else if (needs_return()) {
      ++since_topple_;
      if (since_topple_ >= delay_ && interactor_acts_at(hand_) && !home_blocked()) {
        active_ = true;
        arm_k_ = 0;
      }
    }
    if (active_ && arm_k_ == (c_.arm_steps - 1) / 2 && needs_return() && !home_blocked()) {
      cup_ = Cup::Upright;
      cup_cell_ = c_.w.cup_home;
    }
  }

  void add_eyes(SceneView& out) const {
    Vector3d fwd = *c_.w.gaze_point - c_.head;
    const double dist = fwd.norm();
    fwd /= dist;
    if (c_.w.gaze_follows_pose && started_) {
      // The head turns with the hand: pan with its column, tilt with its row, each in [-amp, +amp].
      const double u = cols_ > 1 ? 2.0 * hand_.x / (cols_ - 1) - 1.0 : 0.0;
      const double v = rows_ > 1 ? 2.0 * hand_.y / (rows_ - 1) - 1.0 : 0.0;
      const double deg = std::numbers::pi / 180.0;
      Vector3d right = fwd.cross(Vector3d::UnitZ());
      if (right.norm() < 1e-9) right = Vector3d::UnitX();
      right.normalize();
      fwd = Eigen::AngleAxisd(-c_.pan_amplitude_deg * deg * u, Vector3d::UnitZ()) *
            (Eigen::AngleAxisd(c_.tilt_amplitude_deg * deg * v, right) * fwd);
    }
    Vector3d right = fwd.cross(Vector3d::UnitZ());
    if (right.norm() < 1e-9) right = Vector3d::UnitX();
    right.normalize();
    const Vector3d target = c_.head + dist * fwd;  // both eyes verge on the same point
    Camera left;
    left.name = "left_eye";
    left.position = c_.head - 0.5 * c_.w.baseline * right;
    left.target = target;
    left.up = Vector3d::UnitZ();
    left.fov_y_deg = c_.w.fov_y_deg;
    Camera rightc = left;
    rightc.name = "right_eye";
    rightc.position = c_.head + 0.5 * c_.w.baseline * right;
    out.cameras.push_back(left);
    out.cameras.push_back(rightc);
  }

  const GridConfig c_;
  GridKinematics kin_;
  Rng rng_;

  std::vector<Vector3d> targets_;
  int cols_ = 0, rows_ = 0;
  bool has_roadmap_ = false;
  bool started_ = false;

  GridCell hand_;
  bool closed_ = false;
  Cup cup_ = Cup::Upright;
  GridCell cup_cell_;
  Vector2d fall_{0, 1};
  int since_topple_ = 0;
  int delay_ = 0;
  bool active_ = false;
  int arm_k_ = 0;
  long steps_ = 0;
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::Simulator, "grid", "0.1.0", skillab::GridWorld)
