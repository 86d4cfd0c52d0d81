// Roadmap `grid_trm`: the task-relevant roadmap of a world whose hand has no joints to solve for
// (the `grid` world). Every cell of the task's grid becomes a node whose target is the cell's hand
// target, with an empty posture and zero error. Nothing is optimised, so nothing is cached.
#include <stdexcept>
#include <string>

#include "skillab/config.hpp"
#include "skillab/plugin.hpp"
#include "skillab/roadmap.hpp"

namespace skillab {
namespace {

class GridTrm final : public RoadmapBuilder {
 public:
  explicit GridTrm(const PluginArgs& args) {
    ConfigReader r(args.config, args.section.empty() ? std::string("roadmap") : args.section);
    r.finish();  // no parameters
  }

  Roadmap build(const KinematicModel& model, const std::filesystem::path& /*cache_dir*/) override {
    if (!model.joints().empty())
      throw std::runtime_error(
          "grid_trm: the chain '" + model.chain_id() + "' has " +
          std::to_string(model.joints().size()) +
          " joints; grid_trm only makes roadmaps for a world with no joints (such as the grid "
          "world). Use a roadmap that solves postures (e.g. roadmap: nes_trm)");
    const RoadmapTask task = model.task();
    if (task.cols < 1 || task.rows < 1)
      throw std::runtime_error("grid_trm: the task's grid is " + std::to_string(task.cols) + " x " +
                               std::to_string(task.rows));
    Roadmap out;
    out.cols = task.cols;
    out.rows = task.rows;
    out.chain_id = model.chain_id();
    out.nodes.reserve(static_cast<std::size_t>(out.size()));
    for (int i = 0; i < out.size(); ++i) {
      RoadmapNode n;
      n.cell = out.cell(i);
      n.target = task.target(n.cell);
      n.posture = Eigen::VectorXd();
      n.task_error = 0.0;
      n.palm_tilt_deg = 0.0;
      n.cost = 0.0;
      out.nodes.push_back(std::move(n));
    }
    out.from_cache = false;
    return out;
  }
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::RoadmapBuilder, "grid_trm", "0.1.0", skillab::GridTrm)
