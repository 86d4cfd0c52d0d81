// `skillab roadmap CONFIG [overrides] [--rebuild]`: builds (or loads from the cache) the roadmap of
// the config's simulator and prints its coverage: per node the hand error, the palm tilt and
// whether every joint is inside its limits.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "command.hpp"
#include "config_args.hpp"
#include "skillab/components.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/simulator.hpp"

namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

struct RoadmapOptions {
  skillab::cli::ConfigArgs config;
  bool rebuild = false;
  double tolerance_mm = 10.0;
  double tolerance_deg = 10.0;
};

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (na == 0.0 || nb == 0.0) return 0.0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) * 180.0 / kPi;
}

// Builds with the cache, or (rebuild) into a fresh directory inside the cache whose files then
// replace the cache's entries of the same name, so the plugin's own file naming needs no knowledge
// here.
skillab::Roadmap build(skillab::RoadmapBuilder& builder, const skillab::KinematicModel& model,
                       const fs::path& dir, bool rebuild) {
  if (!rebuild) return builder.build(model, dir);
  const fs::path fresh = dir / fmt::format(".rebuild-{}", static_cast<long>(::getpid()));
  fs::remove_all(fresh);
  fs::create_directories(fresh);
  skillab::Roadmap map;
  try {
    map = builder.build(model, fresh);
    for (const auto& e : fs::directory_iterator(fresh))
      if (e.is_regular_file()) fs::rename(e.path(), dir / e.path().filename());
  } catch (...) {
    std::error_code ec;
    fs::remove_all(fresh, ec);
    throw;
  }
  fs::remove_all(fresh);
  return map;
}

int run_roadmap(const RoadmapOptions& opt) {
  const auto resolved = opt.config.resolve();
  const fs::path dir = skillab::default_cache_dir();
  skillab::Components comps(resolved.root, skillab::config_seed(resolved.root), dir);
  const std::string sim_name = comps.plugin_name(skillab::PluginKind::Simulator);
  const std::string map_name = comps.plugin_name(skillab::PluginKind::Roadmap);
  auto sim = comps.make<skillab::Simulator>("main");
  auto builder = comps.make<skillab::RoadmapBuilder>("main");
  const skillab::KinematicModel& model = sim->kinematics();

  const auto t0 = std::chrono::steady_clock::now();
  const skillab::Roadmap map = build(*builder, model, dir, opt.rebuild);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (map.size() != static_cast<int>(map.nodes.size()) || map.size() == 0)
    throw std::runtime_error(fmt::format("roadmap '{}' returned {} nodes for a {} x {} grid",
                                         map_name, map.nodes.size(), map.cols, map.rows));

  const auto& joints = model.joints();
  const skillab::RoadmapTask task = model.task();
  std::vector<bool> in_limits(map.nodes.size(), true);
  int ok = 0, limits_ok = 0, left_ok = 0;
  double worst_err = 0.0, worst_tilt = 0.0, worst_gaze = 0.0, max_step = 0.0;
  skillab::GridCell worst_err_cell{}, worst_tilt_cell{};
  for (std::size_t i = 0; i < map.nodes.size(); ++i) {
    const auto& n = map.nodes[i];
    bool inside = n.posture.size() == static_cast<Eigen::Index>(joints.size());
    for (Eigen::Index j = 0; inside && j < n.posture.size(); ++j)
      inside = n.posture[j] >= joints[static_cast<std::size_t>(j)].lower &&
               n.posture[j] <= joints[static_cast<std::size_t>(j)].upper;
    in_limits[i] = inside;
    limits_ok += inside;
    if (n.task_error * 1e3 <= opt.tolerance_mm && n.palm_tilt_deg <= opt.tolerance_deg && inside)
      ++ok;
    if (n.task_error >= worst_err) {
      worst_err = n.task_error;
      worst_err_cell = n.cell;
    }
    if (n.palm_tilt_deg >= worst_tilt) {
      worst_tilt = n.palm_tilt_deg;
      worst_tilt_cell = n.cell;
    }
    if (!joints.empty() && n.posture.size() == static_cast<Eigen::Index>(joints.size())) {
      const skillab::PostureFeatures f = model.forward(n.posture);
      worst_gaze =
          std::max(worst_gaze, angle_deg(f.gaze_direction, task.gaze_target - f.head_position));
      left_ok +=
          (f.left_hand_position - task.left_hand_center).norm() <= task.left_hand_radius + 1e-9;
      // The largest joint-space move to the east and north neighbours (what one action
      // interpolates).
      for (const skillab::GridCell nb :
           {skillab::GridCell{n.cell.x + 1, n.cell.y}, skillab::GridCell{n.cell.x, n.cell.y + 1}})
        if (map.contains(nb) && map.node(nb).posture.size() == n.posture.size())
          max_step = std::max(max_step, (map.node(nb).posture - n.posture).cwiseAbs().maxCoeff());
    } else {
      ++left_ok;
    }
  }

  std::cout << fmt::format(
      "roadmap '{}' for simulator '{}', chain '{}': {} x {} nodes, {} joints, {} in {:.2f} s\n",
      map_name, sim_name, map.chain_id, map.cols, map.rows, joints.size(),
      map.from_cache ? "loaded from the cache" : "built", seconds);
  std::cout << fmt::format("cache dir: {}\n", dir.string());
  std::cout << "\nper node: hand error (mm) / palm tilt (deg); '!' outside tolerance, '*' a joint "
               "outside "
               "its limits. North (last row) on top.\n\n";
  std::cout << "  y\\x";
  for (int x = 0; x < map.cols; ++x) std::cout << fmt::format(" {:>11}", x);
  std::cout << "\n";
  for (int y = map.rows - 1; y >= 0; --y) {
    std::cout << fmt::format("{:>5}", y);
    for (int x = 0; x < map.cols; ++x) {
      const auto& n = map.node({x, y});
      const bool inside = in_limits[static_cast<std::size_t>(map.index({x, y}))];
      const bool good =
          n.task_error * 1e3 <= opt.tolerance_mm && n.palm_tilt_deg <= opt.tolerance_deg;
      const std::string cell = fmt::format("{:.2f}/{:.1f}{}{}", n.task_error * 1e3, n.palm_tilt_deg,
                                           good ? "" : "!", inside ? "" : "*");
      std::cout << fmt::format(" {:>11}", cell);
    }
    std::cout << "\n";
  }
  std::cout << "\n";
  std::cout << fmt::format(
      "summary: {}/{} nodes within {:g} mm and {:g} deg with all joints in limits ({} in limits, "
      "{} with the left "
      "hand in its region); worst error {:.3f} mm at ({},{}), worst palm tilt {:.2f} deg at "
      "({},{}), worst gaze "
      "error {:.2f} deg, largest joint step between neighbours {:.3f} rad\n",
      ok, map.size(), opt.tolerance_mm, opt.tolerance_deg, limits_ok, left_ok, worst_err * 1e3,
      worst_err_cell.x, worst_err_cell.y, worst_tilt, worst_tilt_cell.x, worst_tilt_cell.y,
      worst_gaze, max_step);
  return ok == map.size() ? 0 : 1;
}

skillab::cli::Command reg("roadmap", 35, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub =
      app.add_subcommand("roadmap",
                         "Build (or load from the cache: $SKILLAB_CACHE_DIR, else "
                         "$XDG_CACHE_HOME/skillab or ~/.cache/skillab) the pose roadmap of "
                         "the config's simulator and print its coverage table. Exit 0 if "
                         "every node is within tolerance with its joints in limits, 1 if not");
  auto opt = std::make_shared<RoadmapOptions>();
  opt->config.add_to(sub);
  sub->add_flag("--rebuild", opt->rebuild, "Grow the roadmap anew and replace its cache entry");
  sub->add_option("--tolerance-mm", opt->tolerance_mm, "Largest acceptable hand error, mm")
      ->check(CLI::PositiveNumber);
  sub->add_option("--tolerance-deg", opt->tolerance_deg, "Largest acceptable palm tilt, degrees")
      ->check(CLI::PositiveNumber);
  return [opt] { return run_roadmap(*opt); };
});

}  // namespace
