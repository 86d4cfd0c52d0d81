// A small damped-least-squares roadmap for tests and benchmarks of the `bullet` simulator: for
// every grid cell it finds a posture with the hand on the target, the palm facing down, the left
// hand at its region's centre and (when the chain has head joints) the gaze on the gaze target,
// warm-started from a solved neighbour. It stands in for the roadmap plugin so the simulator can be
// tested on its own.
#pragma once

#include <algorithm>
#include <cmath>
#include <deque>
#include <vector>

#include <Eigen/Dense>

#include "skillab/roadmap.hpp"

namespace skillab::testing {

inline Eigen::VectorXd ik_residual(const KinematicModel& m, const RoadmapTask& t,
                                   const Eigen::VectorXd& q, const Eigen::VectorXd& ref,
                                   const Eigen::Vector3d& target) {
  const PostureFeatures f = m.forward(q);
  Eigen::VectorXd r(12 + q.size());
  r.segment<3>(0) = f.hand_position - target;
  r.segment<3>(3) = 0.3 * (f.palm_normal - Eigen::Vector3d(0, 0, -1));
  r.segment<3>(6) = 0.3 * (f.left_hand_position - t.left_hand_center);
  r.segment<3>(9) = 0.3 * (f.gaze_direction - (t.gaze_target - f.head_position).normalized());
  r.tail(q.size()) = 0.003 * (q - ref);
  return r;
}

/// Solves one node from `start` (also the regularisation reference). Returns the posture.
inline Eigen::VectorXd ik_solve(const KinematicModel& m, const RoadmapTask& t,
                                const Eigen::VectorXd& start, const Eigen::Vector3d& target,
                                int iterations = 300) {
  const auto& joints = m.joints();
  Eigen::VectorXd q = start;
  const Eigen::Index n = q.size();
  double lambda = 1e-3;
  Eigen::VectorXd r = ik_residual(m, t, q, start, target);
  for (int it = 0; it < iterations; ++it) {
    Eigen::MatrixXd J(r.size(), n);
    for (Eigen::Index j = 0; j < n; ++j) {
      Eigen::VectorXd qp = q;
      qp[j] += 1e-6;
      J.col(j) = (ik_residual(m, t, qp, start, target) - r) / 1e-6;
    }
    const Eigen::MatrixXd A = J.transpose() * J + lambda * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd qn = q - A.ldlt().solve(J.transpose() * r);
    for (Eigen::Index j = 0; j < n; ++j)
      qn[j] = std::clamp(qn[j], joints[static_cast<std::size_t>(j)].lower,
                         joints[static_cast<std::size_t>(j)].upper);
    const Eigen::VectorXd rn = ik_residual(m, t, qn, start, target);
    if (rn.squaredNorm() < r.squaredNorm()) {
      q = qn;
      r = rn;
      lambda = std::max(1e-7, lambda * 0.5);
    } else {
      lambda *= 4.0;
    }
    if (r.head<3>().norm() < 1e-5 && lambda > 1e3) break;
  }
  return q;
}

/// The whole roadmap, grown outward from the cell nearest the grid's middle.
inline Roadmap ik_roadmap(const KinematicModel& m) {
  const RoadmapTask t = m.task();
  Roadmap rm;
  rm.cols = t.cols;
  rm.rows = t.rows;
  rm.chain_id = m.chain_id();
  rm.nodes.resize(static_cast<std::size_t>(t.cols * t.rows));
  std::vector<bool> done(rm.nodes.size(), false);
  std::deque<std::pair<GridCell, Eigen::VectorXd>> queue;
  queue.push_back({GridCell{t.cols / 2, t.rows / 2}, m.home_posture()});
  while (!queue.empty()) {
    auto [c, start] = queue.front();
    queue.pop_front();
    const int idx = rm.index(c);
    if (done[static_cast<std::size_t>(idx)]) continue;
    done[static_cast<std::size_t>(idx)] = true;
    RoadmapNode& node = rm.nodes[static_cast<std::size_t>(idx)];
    node.cell = c;
    node.target = t.target(c);
    node.posture = ik_solve(m, t, start, node.target);
    const PostureFeatures f = m.forward(node.posture);
    node.task_error = (f.hand_position - node.target).norm();
    node.palm_tilt_deg = std::acos(std::clamp(-f.palm_normal.z(), -1.0, 1.0)) * 180.0 / M_PI;
    for (GridCell d : {GridCell{1, 0}, GridCell{-1, 0}, GridCell{0, 1}, GridCell{0, -1}}) {
      const GridCell nb{c.x + d.x, c.y + d.y};
      if (rm.contains(nb) && !done[static_cast<std::size_t>(rm.index(nb))])
        queue.push_back({nb, node.posture});
    }
  }
  return rm;
}

}  // namespace skillab::testing
