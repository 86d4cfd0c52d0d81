// A world (simulator + renderer + roadmap from a config) as a Python object with Gymnasium-style
// reset() / step().
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "skillab/components.hpp"
#include "skillab/pipeline/world.hpp"
#include "skillab/rng.hpp"

namespace skillab::python {

/// An action given from Python: an int 0..5 or a name ("north", ..., "hand_open").
Action parse_action(py::handle a);

class PyWorld {
 public:
  /// Builds the config's simulator, renderer and roadmap (streams "main", as a run's world).
  PyWorld(const std::filesystem::path& config, const std::vector<std::string>& overrides,
          std::optional<std::int64_t> seed);
  PyWorld(const PyWorld&) = delete;
  PyWorld& operator=(const PyWorld&) = delete;

  /// Starts an episode. `seed` rebuilds the simulator and renderer with that run seed (as
  /// World(config, seed=seed) would); `cell` is the start cell, else one drawn uniformly from the
  /// world's seeded reset stream. Returns the observation.
  py::array_t<float> reset(std::optional<std::int64_t> seed,
                           std::optional<std::pair<int, int>> cell, bool hand_closed);
  /// One control step and the observation after it: (obs, info).
  py::tuple step(py::handle action);
  /// Steps through `actions` in C++ (no Python per step); returns (obs, info) after the last.
  py::tuple step_many(const std::vector<int>& actions);

  /// The latest observation (no new render) as (cameras, height, width) float32.
  py::array_t<float> observation() const;
  py::dict info() const;

  pipeline::World& world();
  const pipeline::World& world() const;
  /// The world's observation vector (the renderer's layout).
  const Eigen::VectorXf& x() const { return world_->x(); }
  /// Steps and renders without touching Python objects (the GIL may be released).
  void step_raw(Action a);

  std::int64_t steps() const { return t_; }
  std::uint64_t seed() const { return seed_; }
  const ResolvedConfig& config() const { return cfg_; }
  const Roadmap& roadmap() const { return roadmap_; }
  py::tuple shape() const;

 private:
  void build(std::uint64_t seed);
  void require_reset() const;

  ResolvedConfig cfg_;
  std::uint64_t seed_ = 0;
  std::unique_ptr<Components> comps_;
  Roadmap roadmap_;
  std::unique_ptr<pipeline::World> world_;
  Rng reset_rng_;
  bool was_reset_ = false;
  std::int64_t t_ = 0;
};

}  // namespace skillab::python
