// The task-relevant roadmap grown with xNES: its typed configuration, the posture cost, the growth
// over the grid, and the cache file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <Eigen/Core>

#include "skillab/roadmap.hpp"
#include "xnes.hpp"

namespace skillab::nes_trm {

inline constexpr const char* kVersion = "0.1.0";
inline constexpr std::uint64_t kCacheFormat = 1;

/// Every parameter of the `nes_trm` section (defaults: configs/roadmap/nes_trm.yaml).
struct Config {
  nes::Variant optimizer = nes::Variant::Xnes;
  int population = 0;           ///< 0 = 4 + floor(3 ln d)
  int seed_generations = 3000;  ///< xNES generations for the seed node (from the home posture)
  int node_generations = 800;   ///< xNES generations for a warm-started node
  double seed_sigma = 0.3;      ///< rad, initial step size of the seed node
  double node_sigma = 0.05;     ///< rad, initial step size of a warm-started node
  double warm_shape =
      0.5;  ///< weight of the neighbour's search shape in a warm start (0 = isotropic)
  int seed_restarts = 3;       ///< extra seed searches from random postures (the best is kept)
  int retries = 3;             ///< extra searches for a node outside tolerance
  double x_tol = 1e-6;         ///< rad, stop a search when every joint's std. deviation is below it
  double task_weight = 1e4;    ///< cost per m^2 of hand error
  double palm_weight = 100.0;  ///< cost per unit of (1 - cos palm tilt)
  double gaze_weight = 10.0;   ///< cost per unit of (1 - cos gaze error)
  double left_hand_weight = 1e4;  ///< cost per m^2 of left-hand distance outside its region
  double limit_weight = 1e4;  ///< cost per rad^2 outside the joint limits (samples are clamped too)
  double smooth_weight = 1e-3;     ///< cost per rad^2 of distance from the warm-start posture
  int refine_steps = 0;            ///< damped least-squares steps after xNES (0 = none)
  double refine_damping = 1e-3;    ///< initial Levenberg-Marquardt damping of the refinement
  int seed_x = -1;                 ///< seed cell column (-1 = the middle)
  int seed_y = -1;                 ///< seed cell row (-1 = the middle)
  double max_task_error = 0.002;   ///< m, a node beyond it is retried and reported
  double max_palm_tilt_deg = 3.0;  ///< deg, likewise
  bool strict = false;             ///< throw when a node stays outside tolerance (else warn)

  /// Canonical text of every parameter (part of the cache key).
  std::string describe() const;
};

/// What a posture achieves against one target.
struct Metrics {
  double task_error = 0.0;        ///< m
  double palm_tilt_deg = 0.0;     ///< deg from straight down
  double gaze_error_deg = 0.0;    ///< deg between gaze and the direction to the gaze target
  double left_hand_excess = 0.0;  ///< m outside the left hand's region (0 inside)
  bool in_limits = true;
};

/// The cost of a posture for one target: weighted residuals (task, palm, gaze, left hand,
/// smoothness) plus a penalty outside the joint limits. cost(q) = |residuals(clamp(q))|^2 +
/// limit_weight |q - clamp(q)|^2.
class PostureCost {
 public:
  PostureCost(const KinematicModel& model, const RoadmapTask& task, const Config& cfg);
  void set_target(const Eigen::Vector3d& target, const Eigen::VectorXd& reference);
  Eigen::VectorXd clamp(const Eigen::VectorXd& q) const;
  Eigen::VectorXd residuals(const Eigen::VectorXd& q_in_limits) const;
  double operator()(const Eigen::VectorXd& q) const;
  Metrics metrics(const Eigen::VectorXd& q) const;
  /// Projected Levenberg-Marquardt on the residuals (numerical Jacobian), never leaving the limits.
  Eigen::VectorXd refine(Eigen::VectorXd q, int steps) const;

 private:
  const KinematicModel& model_;
  RoadmapTask task_;
  Config cfg_;
  Eigen::VectorXd lower_, upper_;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd reference_;
};

Metrics measure(const KinematicModel& model, const RoadmapTask& task, const Eigen::VectorXd& q,
                const Eigen::Vector3d& target);

/// Statistics of one growth, for logs and the README.
struct GrowStats {
  std::int64_t evaluations = 0;
  int searches = 0;
  double seconds = 0.0;
};

/// Grows the roadmap (no cache). Throws std::runtime_error for a chain with no joints, or (strict)
/// when a node stays outside tolerance.
Roadmap grow(const KinematicModel& model, const Config& cfg, std::uint64_t seed,
             GrowStats* stats = nullptr);

/// The cache key's full text (chain id, joints, home posture, task, config, seed, versions).
std::string cache_key_text(const KinematicModel& model, const Config& cfg, std::uint64_t seed);

/// Serialises a roadmap with its key and a checksum.
std::string serialise(const Roadmap& roadmap, const std::string& key);
/// Parses and validates a cache file's content for `model`; throws std::runtime_error saying what
/// is wrong.
Roadmap deserialise(const std::string& content, const std::string& key,
                    const KinematicModel& model);

/// The builder's work: load the cache entry if valid (warn and rebuild otherwise), else grow and
/// write it.
Roadmap build_cached(const KinematicModel& model, const Config& cfg, std::uint64_t seed,
                     const std::filesystem::path& cache_dir);

}  // namespace skillab::nes_trm
