// The `nes_trm` roadmap plugin: reads its section and grows (or loads) the xNES task-relevant
// roadmap.
#include "skillab/config.hpp"
#include "skillab/plugin.hpp"
#include "skillab/roadmap.hpp"
#include "trm.hpp"

namespace skillab {
namespace {

nes_trm::Config read_config(const PluginArgs& args) {
  ConfigReader r(args.config, args.section);
  nes_trm::Config c;
  const std::string opt = r.text("optimizer", "xnes", {"xnes", "snes"});
  c.optimizer = opt == "snes" ? nes::Variant::Snes : nes::Variant::Xnes;
  c.population = static_cast<int>(r.integer("population", c.population, Bounds::range(0, 10000)));
  c.seed_generations =
      static_cast<int>(r.integer("seed_generations", c.seed_generations, Bounds::range(1, 1e7)));
  c.node_generations =
      static_cast<int>(r.integer("node_generations", c.node_generations, Bounds::range(1, 1e7)));
  c.seed_sigma = r.number("seed_sigma", c.seed_sigma, Bounds::positive());
  c.node_sigma = r.number("node_sigma", c.node_sigma, Bounds::positive());
  c.warm_shape = r.number("warm_shape", c.warm_shape, Bounds::range(0.0, 1.0));
  c.seed_restarts =
      static_cast<int>(r.integer("seed_restarts", c.seed_restarts, Bounds::range(0, 1000)));
  c.retries = static_cast<int>(r.integer("retries", c.retries, Bounds::range(0, 1000)));
  c.x_tol = r.number("x_tol", c.x_tol, Bounds::positive());
  c.task_weight = r.number("task_weight", c.task_weight, Bounds::positive());
  c.palm_weight = r.number("palm_weight", c.palm_weight, Bounds::at_least(0.0));
  c.gaze_weight = r.number("gaze_weight", c.gaze_weight, Bounds::at_least(0.0));
  c.left_hand_weight = r.number("left_hand_weight", c.left_hand_weight, Bounds::at_least(0.0));
  c.limit_weight = r.number("limit_weight", c.limit_weight, Bounds::at_least(0.0));
  c.smooth_weight = r.number("smooth_weight", c.smooth_weight, Bounds::at_least(0.0));
  c.refine_steps =
      static_cast<int>(r.integer("refine_steps", c.refine_steps, Bounds::range(0, 10000)));
  c.refine_damping = r.number("refine_damping", c.refine_damping, Bounds::positive());
  const auto cell = r.integers("seed_cell", {c.seed_x, c.seed_y}, 2, Bounds::at_least(-1));
  c.seed_x = static_cast<int>(cell[0]);
  c.seed_y = static_cast<int>(cell[1]);
  c.max_task_error = r.number("max_task_error", c.max_task_error, Bounds::positive());
  c.max_palm_tilt_deg =
      r.number("max_palm_tilt_deg", c.max_palm_tilt_deg, Bounds::range(0.0, 180.0));
  c.strict = r.flag("strict", c.strict);
  r.finish();
  return c;
}

class NesTrm final : public RoadmapBuilder {
 public:
  explicit NesTrm(const PluginArgs& args) : cfg_(read_config(args)), seed_(args.seed) {}

  Roadmap build(const KinematicModel& model, const std::filesystem::path& cache_dir) override {
    return nes_trm::build_cached(model, cfg_, seed_, cache_dir);
  }

 private:
  const nes_trm::Config cfg_;
  const std::uint64_t seed_;
};

}  // namespace
}  // namespace skillab

SKILLAB_PLUGIN(skillab::RoadmapBuilder, "nes_trm", skillab::nes_trm::kVersion, skillab::NesTrm)
