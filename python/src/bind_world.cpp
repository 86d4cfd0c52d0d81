// skillab.World: a simulator, renderer and roadmap from a config, stepped from Python.
#include "bind_world.hpp"

#include <spdlog/spdlog.h>

#include <string_view>

#include "skillab/renderer.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/simulator.hpp"

namespace skillab::python {

Action parse_action(py::handle a) {
  if (py::isinstance<py::str>(a)) {
    const std::string s = a.cast<std::string>();
    std::string names;
    for (int i = 0; i < kNumActions; ++i) {
      const std::string_view n = action_name(static_cast<Action>(i));
      if (s == n) return static_cast<Action>(i);
      names += (i ? ", " : "") + std::string(n);
    }
    throw_usage("unknown action '" + s + "' (the actions: " + names + ", or 0 to 5)");
  }
  if (PyBool_Check(a.ptr())) throw_usage("an action is an int 0 to 5 or a name, not a bool");
  py::int_ i;
  try {
    i = py::reinterpret_steal<py::int_>(PyNumber_Index(a.ptr()));
    if (!i) throw py::error_already_set();
  } catch (const py::error_already_set&) {
    throw_usage("an action is an int 0 to 5 or a name, got " + py::repr(a).cast<std::string>());
  }
  const long v = i.cast<long>();
  if (v < 0 || v >= kNumActions)
    throw_usage("action " + std::to_string(v) + " is out of range: the actions are 0 to 5");
  return static_cast<Action>(v);
}

namespace {
py::tuple cell_tuple(GridCell c) { return py::make_tuple(c.x, c.y); }
}  // namespace

PyWorld::PyWorld(const std::filesystem::path& config, const std::vector<std::string>& overrides,
                 std::optional<std::int64_t> seed)
    : cfg_(resolve(config, overrides, seed)) {
  for (const PluginKind k : {PluginKind::Simulator, PluginKind::Renderer, PluginKind::Roadmap}) {
    const ConfigNode* s = cfg_.root.find(kind_name(k));
    if (!s || s->is_null())
      throw ConfigError(cfg_.root.loc(), "a World needs a '" + std::string(kind_name(k)) +
                                             "' section (e.g. '" + std::string(kind_name(k)) +
                                             ": <name>' or the override " +
                                             std::string(kind_name(k)) + "=<name>)");
  }
  build(config_seed(cfg_.root));
}

void PyWorld::build(std::uint64_t seed) {
  world_.reset();
  comps_ = std::make_unique<Components>(cfg_.root, seed, default_cache_dir());
  auto sim = comps_->make<Simulator>("main");
  auto ren = comps_->make<Renderer>("main");
  auto builder = comps_->make<RoadmapBuilder>("main");
  roadmap_ = builder->build(sim->kinematics(), comps_->cache_dir());
  if (roadmap_.cols < 1 || roadmap_.rows < 1) throw std::runtime_error("the roadmap has no nodes");
  sim->set_roadmap(roadmap_);
  world_ = std::make_unique<pipeline::World>(sim, ren, roadmap_.cols, roadmap_.rows);
  seed_ = seed;
  reset_rng_.reseed(derive_seed(seed, "python/reset"));
  was_reset_ = false;
  t_ = 0;
}

void PyWorld::require_reset() const {
  if (!was_reset_) throw_usage("call reset() before step(): the world has no episode yet");
}

pipeline::World& PyWorld::world() { return *world_; }
const pipeline::World& PyWorld::world() const { return *world_; }

py::tuple PyWorld::shape() const {
  const ImageSpec s = world_->spec();
  return py::make_tuple(s.cameras, s.height, s.width);
}

py::array_t<float> PyWorld::observation() const {
  const ImageSpec s = world_->spec();
  py::array_t<float> out({s.cameras, s.height, s.width});
  const Eigen::VectorXf& x = world_->x();
  std::copy(x.data(), x.data() + x.size(), out.mutable_data());
  return out;
}

py::dict PyWorld::info() const {
  const GroundTruth gt = world_->truth();
  const pipeline::HandCommand& h = world_->hand();
  py::dict labels;
  for (std::size_t i = 0; i < kLabelNames.size(); ++i)
    labels[py::str(std::string(kLabelNames[i]))] = py::bool_(label_value(gt, i));
  py::dict hand;
  hand["closed"] = h.closed;
  hand["closed_at"] = h.closed_at.x >= 0 ? py::object(cell_tuple(h.closed_at)) : py::none();
  hand["moved"] = h.moved;  // closed, and the arm moved to another cell since
  py::dict info;
  info["cell"] = cell_tuple(world_->cell());
  info["hand"] = hand;
  info["labels"] = labels;
  info["truth_cell"] = cell_tuple(gt.hand);
  info["cup_position"] =
      py::make_tuple(gt.cup_position.x(), gt.cup_position.y(), gt.cup_position.z());
  info["cup_tilt_deg"] = gt.cup_tilt_deg;
  info["t"] = t_;
  return info;
}

py::array_t<float> PyWorld::reset(std::optional<std::int64_t> seed,
                                  std::optional<std::pair<int, int>> cell, bool hand_closed) {
  if (seed) {
    if (*seed < 0) throw_usage("seed " + std::to_string(*seed) + " is negative");
    build(static_cast<std::uint64_t>(*seed));
  }
  GridCell start;
  if (cell) {
    start = {cell->first, cell->second};
    if (!world_->contains(start))
      throw_usage("cell (" + std::to_string(start.x) + ", " + std::to_string(start.y) +
                  ") is off the " + std::to_string(world_->cols()) + " x " +
                  std::to_string(world_->rows()) + " grid");
  } else {
    const auto k = static_cast<int>(
        reset_rng_.below(static_cast<std::uint64_t>(world_->cols() * world_->rows())));
    start = {k % world_->cols(), k / world_->cols()};
  }
  {
    py::gil_scoped_release nogil;
    world_->reset(start, hand_closed);
    world_->observe();
  }
  was_reset_ = true;
  t_ = 0;
  return observation();
}

void PyWorld::step_raw(Action a) {
  world_->step(a);
  world_->observe();
  ++t_;
}

py::tuple PyWorld::step(py::handle action) {
  require_reset();
  const Action a = parse_action(action);
  {
    py::gil_scoped_release nogil;
    step_raw(a);
  }
  return py::make_tuple(observation(), info());
}

py::tuple PyWorld::step_many(const std::vector<int>& actions) {
  require_reset();
  for (std::size_t i = 0; i < actions.size(); ++i)
    if (actions[i] < 0 || actions[i] >= kNumActions)
      throw_usage("actions[" + std::to_string(i) + "] = " + std::to_string(actions[i]) +
                  " is out of range: the actions are 0 to 5");
  {
    py::gil_scoped_release nogil;
    for (const int a : actions) step_raw(static_cast<Action>(a));
  }
  return py::make_tuple(observation(), info());
}

void bind_world(py::module_& m) {
  py::list names;
  for (int i = 0; i < kNumActions; ++i)
    names.append(std::string(action_name(static_cast<Action>(i))));
  m.attr("ACTIONS") = py::tuple(names);
  py::list labels;
  for (auto n : kLabelNames) labels.append(std::string(n));
  m.attr("LABELS") = py::tuple(labels);

  py::class_<PyWorld>(m, "World",
                      "The robot's world from a config: its simulator, renderer and roadmap (the "
                      "run's world, streams 'main'). reset() and step() as in Gymnasium; obs is "
                      "the eye images, (cameras, height, width) float32 in [0, 1].")
      .def(py::init<const std::filesystem::path&, const std::vector<std::string>&,
                    std::optional<std::int64_t>>(),
           py::arg("config"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("seed") = py::none())
      .def("reset", &PyWorld::reset, py::arg("seed") = py::none(), py::kw_only(),
           py::arg("cell") = py::none(), py::arg("hand_closed") = false,
           "Starts an episode; returns obs. seed: rebuild the world's random streams from this "
           "run seed. cell: the start cell (x, y), else drawn from the world's seeded stream.")
      .def("step", &PyWorld::step, py::arg("action"),
           "One control step (an int 0-5 or a name from skillab.ACTIONS); returns (obs, info) "
           "with info: cell, hand {closed, closed_at, moved}, labels {cup_toppled, ...}, "
           "truth_cell, "
           "cup_position, cup_tilt_deg, t.")
      .def("step_many", &PyWorld::step_many, py::arg("actions"),
           "Steps through a list of actions in C++; returns (obs, info) after the last.")
      .def_property_readonly("observation", &PyWorld::observation,
                             "The latest observation (a copy; nothing is rendered).")
      .def_property_readonly("info", &PyWorld::info)
      .def_property_readonly("cell", [](const PyWorld& w) { return cell_tuple(w.world().cell()); })
      .def_property_readonly("hand_closed",
                             [](const PyWorld& w) { return w.world().hand().closed; })
      .def_property_readonly("cols", [](const PyWorld& w) { return w.world().cols(); })
      .def_property_readonly("rows", [](const PyWorld& w) { return w.world().rows(); })
      .def_property_readonly("shape", &PyWorld::shape, "(cameras, height, width)")
      .def_property_readonly("seed", &PyWorld::seed)
      .def_property_readonly("steps", &PyWorld::steps, "Steps since the last reset.")
      .def_property_readonly("config", [](const PyWorld& w) { return to_python(w.config().root); })
      .def_property_readonly(
          "roadmap",
          [](const PyWorld& w) {
            py::list nodes;
            for (const auto& n : w.roadmap().nodes) {
              py::dict d;
              d["cell"] = cell_tuple(n.cell);
              d["target"] = py::make_tuple(n.target.x(), n.target.y(), n.target.z());
              d["posture"] = to_array(n.posture);
              d["task_error"] = n.task_error;
              d["palm_tilt_deg"] = n.palm_tilt_deg;
              nodes.append(d);
            }
            return nodes;
          },
          "The roadmap's nodes (cell, hand target, posture, task error, palm tilt).")
      .def("__repr__", [](const PyWorld& w) {
        const ImageSpec s = w.world().spec();
        return "<skillab.World " + std::to_string(w.world().cols()) + " x " +
               std::to_string(w.world().rows()) + " cells, " + std::to_string(s.cameras) + " x " +
               std::to_string(s.height) + " x " + std::to_string(s.width) + " images, seed " +
               std::to_string(w.seed()) + ">";
      });
}

}  // namespace skillab::python
