// Growing, measuring and caching the task-relevant roadmap.
#include "trm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <spdlog/spdlog.h>
#include <Eigen/Cholesky>

#include "skillab/io.hpp"
#include "skillab/rng.hpp"

namespace skillab::nes_trm {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += num(v[i]);
  }
  return s;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (na == 0.0 || nb == 0.0) return 180.0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) * kDeg;
}

// The unit direction from the head to the gaze target (zero when they coincide).
Eigen::Vector3d gaze_wanted(const PostureFeatures& f, const RoadmapTask& task) {
  const Eigen::Vector3d d = task.gaze_target - f.head_position;
  const double n = d.norm();
  return n > 1e-12 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::Zero();
}

bool acceptable(const Metrics& m, const Config& cfg) {
  return m.task_error <= cfg.max_task_error && m.palm_tilt_deg <= cfg.max_palm_tilt_deg &&
         m.in_limits;
}

}  // namespace

std::string Config::describe() const {
  std::string s;
  s += "optimizer=" + std::string(optimizer == nes::Variant::Xnes ? "xnes" : "snes");
  s += ";population=" + std::to_string(population);
  s += ";seed_generations=" + std::to_string(seed_generations);
  s += ";node_generations=" + std::to_string(node_generations);
  s += ";seed_sigma=" + num(seed_sigma);
  s += ";node_sigma=" + num(node_sigma);
  s += ";warm_shape=" + num(warm_shape);
  s += ";seed_restarts=" + std::to_string(seed_restarts);
  s += ";retries=" + std::to_string(retries);
  s += ";x_tol=" + num(x_tol);
  s += ";task_weight=" + num(task_weight);
  s += ";palm_weight=" + num(palm_weight);
  s += ";gaze_weight=" + num(gaze_weight);
  s += ";left_hand_weight=" + num(left_hand_weight);
  s += ";limit_weight=" + num(limit_weight);
  s += ";smooth_weight=" + num(smooth_weight);
  s += ";refine_steps=" + std::to_string(refine_steps);
  s += ";refine_damping=" + num(refine_damping);
  s += ";seed_cell=" + std::to_string(seed_x) + "," + std::to_string(seed_y);
  s += ";max_task_error=" + num(max_task_error);
  s += ";max_palm_tilt_deg=" + num(max_palm_tilt_deg);
  s += ";strict=" + std::string(strict ? "true" : "false");
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// The posture cost.

PostureCost::PostureCost(const KinematicModel& model, const RoadmapTask& task, const Config& cfg)
    : model_(model), task_(task), cfg_(cfg) {
  const auto& joints = model.joints();
  const auto d = static_cast<Eigen::Index>(joints.size());
  lower_.resize(d);
  upper_.resize(d);
  for (Eigen::Index i = 0; i < d; ++i) {
    lower_[i] = joints[static_cast<std::size_t>(i)].lower;
    upper_[i] = joints[static_cast<std::size_t>(i)].upper;
  }
  reference_ = model.home_posture();
}

void PostureCost::set_target(const Eigen::Vector3d& target, const Eigen::VectorXd& reference) {
  target_ = target;
  reference_ = reference;
}

Eigen::VectorXd PostureCost::clamp(const Eigen::VectorXd& q) const {
  return q.cwiseMax(lower_).cwiseMin(upper_);
}

Eigen::VectorXd PostureCost::residuals(const Eigen::VectorXd& q) const {
  const PostureFeatures f = model_.forward(q);
  const auto d = q.size();
  Eigen::VectorXd r(10 + d);
  // |n + z|^2 = 2 (1 - cos tilt) for unit vectors, so weight/2 on the squared vector difference.
  r.segment<3>(0) = std::sqrt(cfg_.task_weight) * (f.hand_position - target_);
  const Eigen::Vector3d n = f.palm_normal.normalized();
  r.segment<3>(3) = std::sqrt(0.5 * cfg_.palm_weight) * (n + Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d want = gaze_wanted(f, task_);
  r.segment<3>(6) = want.isZero() ? Eigen::Vector3d::Zero()
                                  : Eigen::Vector3d(std::sqrt(0.5 * cfg_.gaze_weight) *
                                                    (f.gaze_direction.normalized() - want));
  const double out =
      (f.left_hand_position - task_.left_hand_center).norm() - task_.left_hand_radius;
  r[9] = std::sqrt(cfg_.left_hand_weight) * std::max(0.0, out);
  r.tail(d) = std::sqrt(cfg_.smooth_weight) * (q - reference_);
  return r;
}

double PostureCost::operator()(const Eigen::VectorXd& q) const {
  const Eigen::VectorXd c = clamp(q);
  const double outside = (q - c).squaredNorm();
  const double v = residuals(c).squaredNorm() + cfg_.limit_weight * outside;
  return std::isfinite(v) ? v : INFINITY;
}

Metrics PostureCost::metrics(const Eigen::VectorXd& q) const {
  return measure(model_, task_, q, target_);
}

Eigen::VectorXd PostureCost::refine(Eigen::VectorXd q, int steps) const {
  q = clamp(q);
  const auto d = q.size();
  Eigen::VectorXd r = residuals(q);
  double cost = r.squaredNorm();
  double lambda = cfg_.refine_damping;
  Eigen::MatrixXd J(r.size(), d);
  for (int step = 0; step < steps; ++step) {
    // Central differences; at a limit, the one-sided difference that stays inside.
    for (Eigen::Index j = 0; j < d; ++j) {
      const double h = 1e-6;
      Eigen::VectorXd qp = q, qm = q;
      qp[j] = std::min(q[j] + h, upper_[j]);
      qm[j] = std::max(q[j] - h, lower_[j]);
      const double span = qp[j] - qm[j];
      if (span <= 0.0) {
        J.col(j).setZero();
        continue;
      }
      J.col(j) = (residuals(qp) - residuals(qm)) / span;
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal().array() += lambda * (1.0 + JtJ.diagonal().array());
      const Eigen::VectorXd step_q = A.ldlt().solve(-g);
      const Eigen::VectorXd cand = clamp(q + step_q);
      const Eigen::VectorXd rc = residuals(cand);
      const double cc = rc.squaredNorm();
      if (std::isfinite(cc) && cc < cost) {
        q = cand;
        r = rc;
        cost = cc;
        lambda = std::max(lambda * 0.3, 1e-12);
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  return q;
}

Metrics measure(const KinematicModel& model, const RoadmapTask& task, const Eigen::VectorXd& q,
                const Eigen::Vector3d& target) {
  const PostureFeatures f = model.forward(q);
  Metrics m;
  m.task_error = (f.hand_position - target).norm();
  m.palm_tilt_deg = angle_deg(f.palm_normal, -Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d want = gaze_wanted(f, task);
  m.gaze_error_deg = want.isZero() ? 0.0 : angle_deg(f.gaze_direction, want);
  m.left_hand_excess =
      std::max(0.0, (f.left_hand_position - task.left_hand_center).norm() - task.left_hand_radius);
  const auto& joints = model.joints();
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const double v = q[static_cast<Eigen::Index>(i)];
    if (!(v >= joints[i].lower && v <= joints[i].upper)) m.in_limits = false;
  }
  return m;
}

// ---------------------------------------------------------------------------------------------------------
// Growth.

namespace {

struct Solved {
  bool done = false;
  RoadmapNode node;
  Metrics metrics;
  nes::SearchDistribution dist;  // final search distribution (shape reused by neighbours)
};

// Is `a` a better result than `b` (acceptable first, then lower cost)?
bool better(const Solved& a, const Solved& b, const Config& cfg) {
  if (!b.done) return true;
  const bool oa = acceptable(a.metrics, cfg), ob = acceptable(b.metrics, cfg);
  if (oa != ob) return oa;
  return a.node.cost < b.node.cost;
}

class Grower {
 public:
  Grower(const KinematicModel& model, const Config& cfg, std::uint64_t seed)
      : model_(model), task_(model.task()), cfg_(cfg), seed_(seed), cost_(model, task_, cfg) {}

  // One search for `cell` from `start` (a distribution), regularised towards `reference`.
  Solved search(GridCell cell, const nes::SearchDistribution& start,
                const Eigen::VectorXd& reference, int generations, const std::string& stream) {
    const Eigen::Vector3d target = task_.target(cell);
    cost_.set_target(target, reference);
    nes::Options o;
    o.variant = cfg_.optimizer;
    o.population = cfg_.population;
    o.max_generations = generations;
    o.x_tol = cfg_.x_tol;
    Rng rng(derive_seed(seed_, stream));
    const nes::Result res =
        nes::minimize([this](const Eigen::VectorXd& q) { return cost_(q); }, start, o, rng);
    stats.evaluations += res.evaluations;
    ++stats.searches;
    Eigen::VectorXd q = cost_.clamp(res.best_x);
    if (cfg_.refine_steps > 0) q = cost_.refine(q, cfg_.refine_steps);
    Solved s;
    s.done = true;
    s.node.cell = cell;
    s.node.target = target;
    s.node.posture = q;
    s.node.cost = cost_(q);
    s.metrics = cost_.metrics(q);
    s.node.task_error = s.metrics.task_error;
    s.node.palm_tilt_deg = s.metrics.palm_tilt_deg;
    s.dist = res.final;
    return s;
  }

  static std::string cell_stream(GridCell c, int attempt) {
    return "nes_trm/node/" + std::to_string(c.x) + "/" + std::to_string(c.y) + "/" +
           std::to_string(attempt);
  }

  // A warm start from a solved neighbour: its posture, step size `sigma`, and a shape that blends
  // the neighbour's final covariance (weight warm_shape, normalised to a largest variance of 1)
  // with the identity. The neighbour's own shape alone is too narrow across the task directions:
  // the target moved.
  nes::SearchDistribution warm(const Solved& from, double sigma) const {
    nes::SearchDistribution s;
    const auto d = from.node.posture.size();
    s.mu = from.node.posture;
    s.sigma = sigma;
    s.B = Eigen::MatrixXd::Identity(d, d);
    if (cfg_.warm_shape > 0.0 && from.dist.B.rows() == d && from.dist.B.allFinite()) {
      Eigen::MatrixXd C = from.dist.B * from.dist.B.transpose();
      const double top = C.diagonal().maxCoeff();
      if (top > 0.0) {
        C = cfg_.warm_shape * (C / top) + (1.0 - cfg_.warm_shape) * Eigen::MatrixXd::Identity(d, d);
        Eigen::LLT<Eigen::MatrixXd> llt(C);
        if (llt.info() == Eigen::Success) s.B = llt.matrixL();
      }
    }
    return s;
  }

  Roadmap run() {
    const auto& joints = model_.joints();
    const auto d = static_cast<Eigen::Index>(joints.size());
    if (d == 0)
      throw std::runtime_error(
          "nes_trm: the kinematic chain '" + model_.chain_id() +
          "' has no joints; use a roadmap plugin for worlds without an arm (grid_trm)");
    if (task_.cols < 1 || task_.rows < 1)
      throw std::runtime_error("nes_trm: the task grid is empty (" + std::to_string(task_.cols) +
                               " x " + std::to_string(task_.rows) + ")");
    for (const auto& j : joints)
      if (!(j.lower <= j.upper))
        throw std::runtime_error("nes_trm: joint '" + j.name +
                                 "' has lower limit above its upper limit");
    if (model_.home_posture().size() != d)
      throw std::runtime_error("nes_trm: home_posture() size differs from joints()");
    const Eigen::VectorXd home = cost_.clamp(model_.home_posture());

    Roadmap map;
    map.cols = task_.cols;
    map.rows = task_.rows;
    map.chain_id = model_.chain_id();
    solved_.assign(static_cast<std::size_t>(map.size()), Solved{});
    const GridCell seed_cell{
        cfg_.seed_x >= 0 ? std::min(cfg_.seed_x, map.cols - 1) : (map.cols - 1) / 2,
        cfg_.seed_y >= 0 ? std::min(cfg_.seed_y, map.rows - 1) : (map.rows - 1) / 2};

    // The seed node: from the home posture, then from random postures inside the limits.
    {
      Solved best;
      Rng starts(derive_seed(seed_, "nes_trm/seed_starts"));
      for (int attempt = 0; attempt <= cfg_.seed_restarts; ++attempt) {
        nes::SearchDistribution s;
        s.mu = home;
        if (attempt > 0)
          for (Eigen::Index i = 0; i < d; ++i)
            s.mu[i] = starts.uniform(joints[static_cast<std::size_t>(i)].lower,
                                     joints[static_cast<std::size_t>(i)].upper);
        s.sigma = cfg_.seed_sigma;
        s.B = Eigen::MatrixXd::Identity(d, d);
        Solved r =
            search(seed_cell, s, home, cfg_.seed_generations, cell_stream(seed_cell, attempt));
        if (better(r, best, cfg_)) best = std::move(r);
      }
      solved_[static_cast<std::size_t>(map.index(seed_cell))] = std::move(best);
    }

    // Breadth-first outward from the seed; each node warm-started from its best solved 4-neighbour.
    std::vector<GridCell> order;
    {
      std::vector<bool> seen(static_cast<std::size_t>(map.size()), false);
      std::deque<GridCell> queue{seed_cell};
      seen[static_cast<std::size_t>(map.index(seed_cell))] = true;
      while (!queue.empty()) {
        const GridCell c = queue.front();
        queue.pop_front();
        order.push_back(c);
        for (const GridCell n : neighbours(map, c)) {
          if (seen[static_cast<std::size_t>(map.index(n))]) continue;
          seen[static_cast<std::size_t>(map.index(n))] = true;
          queue.push_back(n);
        }
      }
    }
    for (std::size_t k = 1; k < order.size(); ++k) solve_from_neighbours(map, order[k]);
    // A second pass for nodes still outside tolerance: neighbours solved after them may start
    // better.
    for (std::size_t k = 0; k < order.size(); ++k) {
      Solved& s = solved_[static_cast<std::size_t>(map.index(order[k]))];
      if (!acceptable(s.metrics, cfg_)) solve_from_neighbours(map, order[k], 100);
    }

    for (auto& s : solved_) map.nodes.push_back(s.node);
    return map;
  }

  GrowStats stats;

 private:
  static std::vector<GridCell> neighbours(const Roadmap& map, GridCell c) {
    std::vector<GridCell> out;
    for (const GridCell n : {GridCell{c.x + 1, c.y}, GridCell{c.x - 1, c.y}, GridCell{c.x, c.y + 1},
                             GridCell{c.x, c.y - 1}})
      if (map.contains(n)) out.push_back(n);
    return out;
  }

  void solve_from_neighbours(const Roadmap& map, GridCell c, int attempt_base = 0) {
    std::vector<const Solved*> from;
    for (const GridCell n : neighbours(map, c)) {
      const Solved& s = solved_[static_cast<std::size_t>(map.index(n))];
      if (s.done) from.push_back(&s);
    }
    if (from.empty()) return;  // cannot happen in breadth-first order
    std::stable_sort(from.begin(), from.end(),
                     [this](const Solved* a, const Solved* b) { return better(*a, *b, cfg_); });
    Solved& best = solved_[static_cast<std::size_t>(map.index(c))];
    int attempt = attempt_base;
    // The best neighbour first; then the other neighbours and wider steps while outside tolerance.
    for (int tries = 0; tries <= cfg_.retries; ++tries) {
      const Solved& n = *from[static_cast<std::size_t>(tries) % from.size()];
      const double sigma = cfg_.node_sigma * std::pow(2.0, tries);
      Solved r = search(c, warm(n, sigma), n.node.posture, cfg_.node_generations,
                        cell_stream(c, attempt++));
      if (better(r, best, cfg_)) best = std::move(r);
      if (acceptable(best.metrics, cfg_)) break;
    }
  }

  const KinematicModel& model_;
  RoadmapTask task_;
  Config cfg_;
  std::uint64_t seed_;
  PostureCost cost_;
  std::vector<Solved> solved_;
};

}  // namespace

Roadmap grow(const KinematicModel& model, const Config& cfg, std::uint64_t seed, GrowStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  Grower g(model, cfg, seed);
  Roadmap map = g.run();
  g.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = g.stats;

  std::vector<std::string> bad;
  for (const auto& n : map.nodes)
    if (n.task_error > cfg.max_task_error || n.palm_tilt_deg > cfg.max_palm_tilt_deg) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "(%d,%d): %.1f mm, %.1f deg", n.cell.x, n.cell.y,
                    n.task_error * 1e3, n.palm_tilt_deg);
      bad.emplace_back(buf);
    }
  if (!bad.empty()) {
    std::string list;
    for (std::size_t i = 0; i < bad.size(); ++i) {
      if (i) list += "; ";
      list += bad[i];
    }
    const std::string msg = "nes_trm: " + std::to_string(bad.size()) + " of " +
                            std::to_string(map.size()) + " nodes of chain '" + map.chain_id +
                            "' are outside tolerance (" + num(cfg.max_task_error * 1e3) + " mm, " +
                            num(cfg.max_palm_tilt_deg) + " deg): " + list;
    if (cfg.strict) throw std::runtime_error(msg);
    spdlog::warn("{}", msg);
  }
  return map;
}

// ---------------------------------------------------------------------------------------------------------
// The cache.

std::string cache_key_text(const KinematicModel& model, const Config& cfg, std::uint64_t seed) {
  const RoadmapTask t = model.task();
  std::string s =
      "nes_trm " + std::string(kVersion) + " format " + std::to_string(kCacheFormat) + "\n";
  s += "chain_id=" + model.chain_id() + "\n";
  s += "joints=";
  for (const auto& j : model.joints()) s += j.name + ":" + num(j.lower) + ":" + num(j.upper) + ";";
  s += "\nhome=" + vec(model.home_posture()) + "\n";
  s += "task=cols:" + std::to_string(t.cols) + ";rows:" + std::to_string(t.rows) +
       ";origin:" + vec(t.origin) + ";dx:" + num(t.dx) + ";dy:" + num(t.dy) +
       ";left_hand_center:" + vec(t.left_hand_center) +
       ";left_hand_radius:" + num(t.left_hand_radius) + ";gaze_target:" + vec(t.gaze_target) + "\n";
  s += "config=" + cfg.describe() + "\n";
  s += "seed=" + std::to_string(seed) + "\n";
  return s;
}

namespace {
constexpr const char* kTag = "skillab-nes-trm-roadmap";
// A checksum trailer: write_string(hash_hex(...)) = 8-byte length + 16 hex digits.
constexpr std::size_t kTrailer = 8 + 16;
}  // namespace

std::string serialise(const Roadmap& map, const std::string& key) {
  std::ostringstream out(std::ios::binary);
  write_header(out, kTag, kCacheFormat);
  write_string(out, key);
  write_string(out, map.chain_id);
  write_u64(out, static_cast<std::uint64_t>(map.cols));
  write_u64(out, static_cast<std::uint64_t>(map.rows));
  const std::uint64_t d =
      map.nodes.empty() ? 0 : static_cast<std::uint64_t>(map.nodes[0].posture.size());
  write_u64(out, d);
  for (const auto& n : map.nodes) {
    if (static_cast<std::uint64_t>(n.posture.size()) != d)
      throw std::logic_error("nes_trm: ragged postures");
    write_u64(out, static_cast<std::uint64_t>(n.cell.x));
    write_u64(out, static_cast<std::uint64_t>(n.cell.y));
    write_doubles(out, n.target.data(), 3);
    write_doubles(out, n.posture.data(), static_cast<std::size_t>(d));
    write_f64(out, n.task_error);
    write_f64(out, n.palm_tilt_deg);
    write_f64(out, n.cost);
  }
  std::string body = out.str();
  std::ostringstream trailer(std::ios::binary);
  write_string(trailer, hash_hex(body));
  return body + trailer.str();
}

Roadmap deserialise(const std::string& content, const std::string& key,
                    const KinematicModel& model) {
  if (content.size() < kTrailer) throw std::runtime_error("the file is truncated");
  const std::string body = content.substr(0, content.size() - kTrailer);
  {
    std::istringstream t(content.substr(content.size() - kTrailer), std::ios::binary);
    std::string sum;
    try {
      sum = read_string(t, 16);
    } catch (const std::runtime_error&) {
      throw std::runtime_error("the checksum trailer is unreadable");
    }
    if (sum != hash_hex(body)) throw std::runtime_error("the checksum does not match (corrupted)");
  }
  std::istringstream in(body, std::ios::binary);
  read_header(in, kTag, kCacheFormat);
  const std::string stored_key = read_string(in);
  const std::string chain = read_string(in);
  if (chain != model.chain_id())
    throw std::runtime_error("it was made for chain '" + chain + "', not '" + model.chain_id() +
                             "'");
  if (stored_key != key) throw std::runtime_error("it was made for other inputs (its key differs)");
  const RoadmapTask task = model.task();
  Roadmap map;
  map.chain_id = chain;
  map.cols = static_cast<int>(read_u64(in));
  map.rows = static_cast<int>(read_u64(in));
  if (map.cols != task.cols || map.rows != task.rows)
    throw std::runtime_error("its grid is " + std::to_string(map.cols) + " x " +
                             std::to_string(map.rows) + ", the task's " +
                             std::to_string(task.cols) + " x " + std::to_string(task.rows));
  const std::uint64_t d = read_u64(in);
  if (d != model.joints().size())
    throw std::runtime_error("its postures have " + std::to_string(d) + " joints, the chain " +
                             std::to_string(model.joints().size()));
  for (int i = 0; i < map.size(); ++i) {
    RoadmapNode n;
    n.cell.x = static_cast<int>(read_u64(in));
    n.cell.y = static_cast<int>(read_u64(in));
    read_doubles(in, n.target.data(), 3);
    n.posture.resize(static_cast<Eigen::Index>(d));
    read_doubles(in, n.posture.data(), static_cast<std::size_t>(d));
    n.task_error = read_f64(in);
    n.palm_tilt_deg = read_f64(in);
    n.cost = read_f64(in);
    if (n.cell.x != map.cell(i).x || n.cell.y != map.cell(i).y)
      throw std::runtime_error("node " + std::to_string(i) + " is out of order");
    if (!n.posture.allFinite())
      throw std::runtime_error("node " + std::to_string(i) + " is not finite");
    // The chain's own forward kinematics must reproduce what the file says (catches a changed chain
    // that kept its id).
    const Metrics m = measure(model, task, n.posture, task.target(n.cell));
    if (!m.in_limits)
      throw std::runtime_error("node " + std::to_string(i) + " is outside the joint limits");
    if ((n.target - task.target(n.cell)).norm() > 1e-12 ||
        std::abs(m.task_error - n.task_error) > 1e-9 ||
        std::abs(m.palm_tilt_deg - n.palm_tilt_deg) > 1e-6)
      throw std::runtime_error("node " + std::to_string(i) +
                               " does not match the chain's forward kinematics (stale)");
    map.nodes.push_back(std::move(n));
  }
  if (in.peek() != std::char_traits<char>::eof())
    throw std::runtime_error("trailing bytes after the nodes");
  return map;
}

Roadmap build_cached(const KinematicModel& model, const Config& cfg, std::uint64_t seed,
                     const std::filesystem::path& cache_dir) {
  const std::string key_text = cache_key_text(model, cfg, seed);
  const std::string key = hash_hex(key_text);
  std::filesystem::path file;
  if (!cache_dir.empty()) {
    file = cache_dir / ("nes_trm-" + key + ".trm");
    std::error_code ec;
    if (std::filesystem::exists(file, ec)) {
      try {
        Roadmap map = deserialise(read_file(file), key_text, model);
        map.from_cache = true;
        spdlog::info("nes_trm: loaded the roadmap of chain '{}' from {}", map.chain_id,
                     file.string());
        return map;
      } catch (const std::exception& e) {
        spdlog::warn("nes_trm: ignoring the roadmap cache {}: {}; rebuilding it", file.string(),
                     e.what());
      }
    }
  }
  GrowStats stats;
  Roadmap map = grow(model, cfg, seed, &stats);
  map.from_cache = false;
  double worst_err = 0.0, worst_tilt = 0.0;
  for (const auto& n : map.nodes) {
    worst_err = std::max(worst_err, n.task_error);
    worst_tilt = std::max(worst_tilt, n.palm_tilt_deg);
  }
  spdlog::info(
      "nes_trm: grew {} nodes for chain '{}' in {:.2f} s ({} searches, {} cost evaluations); "
      "worst error {:.3f} mm, worst palm tilt {:.3f} deg",
      map.size(), map.chain_id, stats.seconds, stats.searches, stats.evaluations, worst_err * 1e3,
      worst_tilt);
  if (!file.empty()) {
    try {
      write_file_atomic(file, serialise(map, key_text));
    } catch (const std::exception& e) {
      spdlog::warn("nes_trm: could not write the roadmap cache {}: {}", file.string(), e.what());
    }
  }
  return map;
}

}  // namespace skillab::nes_trm
