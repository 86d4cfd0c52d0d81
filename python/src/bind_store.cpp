// Saved abstractions and skills as Python objects: the abstraction's encoder and quantizer, the
// skill's policy (act) and its execution in a World (run).
#include <filesystem>
#include <sstream>

#include "bind_world.hpp"
#include "plugins.hpp"
#include "skillab/components.hpp"
#include "skillab/pipeline/skill.hpp"
#include "skillab/pipeline/store.hpp"
#include "skillab/residual_encoder.hpp"

namespace fs = std::filesystem;

namespace skillab::python {

namespace {

using pipeline::Quantizer;

py::dict quantizer_dict(const Quantizer& q) {
  py::dict d;
  d["kind"] = q.kind_name();
  d["low"] = to_array(q.low);
  d["high"] = to_array(q.high);
  d["hysteresis"] = q.hysteresis;
  return d;
}

/// The robot's hand state as a skill sees it: open, closed, or closed with the arm moved since.
struct HandArg {
  bool closed = false;
  bool moved = false;
};

HandArg parse_hand(py::handle h) {
  if (py::isinstance<py::str>(h)) {
    const std::string s = h.cast<std::string>();
    if (s == "closed") return {true, false};
    if (s == "moved") return {true, true};
    if (s == "open") return {false, false};
    throw_usage("hand is 'open', 'closed', 'moved' (closed, the arm moved since) or a bool, got '" +
                s + "'");
  }
  return {h.cast<bool>(), false};
}

class PyAbstraction {
 public:
  PyAbstraction(const pipeline::StoredAbstraction& st, const ResolvedConfig& cfg)
      : meta_(st.meta), dir_(st.dir) {
    Components comps(cfg.root, config_seed(cfg.root), default_cache_dir());
    const SourceLoc where{st.dir.string(), 0, 0, {}};
    const std::string what = st.dir.string() + ": ";
    const std::string enc = comps.plugin_name(PluginKind::Encoder);
    const std::string clu = comps.plugin_name(PluginKind::Clusterer);
    if (meta_.encoder_plugin != enc)
      throw ConfigError(where, what + "made by encoder '" + meta_.encoder_plugin + "', but " +
                                   cfg.source.string() + " names encoder '" + enc + "'");
    if (meta_.clusterer_plugin != clu)
      throw ConfigError(where, what + "made by clusterer '" + meta_.clusterer_plugin + "', but " +
                                   cfg.source.string() + " names clusterer '" + clu + "'");
    const std::string stream = "loaded" + std::to_string(meta_.id);
    clusterer_ = std::make_shared<PyClusterer>(comps.make<Clusterer>(stream), clu);
    try {
      std::istringstream es(st.encoder_state);
      // A residual module's state brings its earlier modules along (residual_encoder.hpp).
      encoder_ = std::make_shared<PyEncoder>(
          load_module_encoder(
              [&](bool residual) {
                return residual ? comps.make_residual_encoder(stream) : comps.make<Encoder>(stream);
              },
              es),
          enc, true);
      clusterer_->load(py::bytes(st.clusterer_state), meta_.output_dim);
    } catch (const std::exception& e) {
      throw ConfigError(where, what + "cannot be loaded under the configuration of " +
                                   cfg.source.string() + ": " + e.what());
    }
    if (encoder_->input_dim() != meta_.input_dim || encoder_->output_dim() != meta_.output_dim)
      throw ConfigError(where,
                        what + "corrupted: the encoder's dimensions differ from its metadata");
  }

  const pipeline::AbstractionMeta& meta() const { return meta_; }
  const fs::path& dir() const { return dir_; }
  PyEncoder& encoder() const { return *encoder_; }
  std::shared_ptr<PyEncoder> encoder_ptr() const { return encoder_; }
  std::shared_ptr<PyClusterer> clusterer_ptr() const { return clusterer_; }

  /// The feature state of one output (previous: the state before, for the hysteresis band), or of
  /// each row of a stream of outputs (chained).
  py::object feature_state(py::handle y, int previous) const {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(y);
    if (!a) throw py::error_already_set();
    if (a.ndim() == 1)
      return py::int_(meta_.quantizer.state(
          Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0)).eval(), previous));
    if (a.ndim() != 2) throw_usage("feature_state: expected y (J,) or rows of y (n, J)");
    const Eigen::Index n = a.shape(0), d = a.shape(1);
    py::array_t<std::int64_t> out(n);
    int prev = previous;
    for (Eigen::Index i = 0; i < n; ++i) {
      prev = meta_.quantizer.state(Eigen::Map<const Eigen::VectorXd>(a.data() + i * d, d).eval(),
                                   prev);
      out.mutable_data()[i] = prev;
    }
    return out;
  }

 private:
  pipeline::AbstractionMeta meta_;
  fs::path dir_;
  std::shared_ptr<PyEncoder> encoder_;
  std::shared_ptr<PyClusterer> clusterer_;
};

class PySkill {
 public:
  PySkill(const pipeline::StoredSkill& st, const ResolvedConfig& cfg)
      : skill_(st.skill),
        dir_(st.dir),
        abstraction_(std::make_shared<PyAbstraction>(st.abstraction, cfg)) {}

  const pipeline::Skill& skill() const { return skill_; }
  const fs::path& dir() const { return dir_; }
  std::shared_ptr<PyAbstraction> abstraction() const { return abstraction_; }

  int feature_state_of(py::handle y) const {
    if (PyLong_Check(y.ptr()) && !PyBool_Check(y.ptr())) {
      const long fs = y.cast<long>();
      if (fs != 0 && fs != 1) throw_usage("a feature state is 0 or 1, got " + std::to_string(fs));
      return static_cast<int>(fs);
    }
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(y);
    if (!a) throw py::error_already_set();
    if (a.ndim() == 0) {
      const double v = *a.data();
      if (v != 0.0 && v != 1.0) throw_usage("a feature state is 0 or 1");
      return static_cast<int>(v);
    }
    if (a.ndim() != 1 || a.shape(0) != abstraction_->meta().output_dim)
      throw_usage("y must be the abstraction's output (" +
                  std::to_string(abstraction_->meta().output_dim) +
                  " values) or a feature state 0 / 1");
    return skill_.quantizer.state(Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0)).eval());
  }

  int act(std::pair<int, int> cell, py::handle hand, py::handle y) const {
    const GridCell c{cell.first, cell.second};
    if (c.x < 0 || c.y < 0 || c.x >= skill_.space.cols || c.y >= skill_.space.rows)
      throw_usage("cell (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ") is off the " +
                  std::to_string(skill_.space.cols) + " x " + std::to_string(skill_.space.rows) +
                  " grid of the skill");
    const HandArg ha = parse_hand(hand);
    return static_cast<int>(skill_.act(c, ha.closed, feature_state_of(y), ha.moved));
  }

  /// One execution of the option from the world's current state, as the run's evaluation runs a
  /// skill: the feature state from the abstraction's output (FeatureTracker with the skill's
  /// persistence), the policy's action, until the feature state changes or max_steps.
  py::dict run(PyWorld& w, std::optional<int> max_steps) const {
    if (w.world().cols() != skill_.space.cols || w.world().rows() != skill_.space.rows)
      throw_usage("the skill was made for a " + std::to_string(skill_.space.cols) + " x " +
                  std::to_string(skill_.space.rows) + " grid, the world has " +
                  std::to_string(w.world().cols()) + " x " + std::to_string(w.world().rows()));
    if (w.x().size() != abstraction_->meta().input_dim)
      throw_usage("the skill's abstraction takes observations of " +
                  std::to_string(abstraction_->meta().input_dim) + " values, the world makes " +
                  std::to_string(w.x().size()));
    const int horizon = max_steps.value_or(skill_.timeout);
    if (horizon < 0) throw_usage("max_steps must be >= 0");
    Encoder& enc = abstraction_->encoder().encoder();
    std::vector<int> actions, cells_x, cells_y, states, hands, moved;
    std::vector<double> y0;
    std::vector<std::array<bool, kLabelNames.size()>> labels;
    bool terminated = false;
    int fs0 = 0;
    {
      py::gil_scoped_release nogil;
      pipeline::FeatureTracker tracker(skill_.quantizer, skill_.persistence);
      Eigen::VectorXd y = enc.encode(w.x());
      fs0 = tracker.reset(y);
      int fs = fs0;
      auto record = [&](int action) {
        const GroundTruth gt = w.world().truth();
        actions.push_back(action);
        cells_x.push_back(w.world().cell().x);
        cells_y.push_back(w.world().cell().y);
        hands.push_back(w.world().hand().closed ? 1 : 0);
        moved.push_back(w.world().hand().moved ? 1 : 0);
        states.push_back(fs);
        y0.push_back(y.size() ? y(0) : 0.0);
        std::array<bool, kLabelNames.size()> l{};
        for (std::size_t i = 0; i < l.size(); ++i) l[i] = label_value(gt, i);
        labels.push_back(l);
      };
      record(-1);
      for (int t = 1; t <= horizon; ++t) {
        const Action a =
            skill_.act(w.world().cell(), w.world().hand().closed, fs, w.world().hand().moved);
        w.step_raw(a);
        y = enc.encode(w.x());
        fs = tracker.update(y);
        record(static_cast<int>(a));
        if (fs != fs0) {
          terminated = true;
          break;
        }
      }
    }
    const auto n = static_cast<py::ssize_t>(actions.size());
    auto ints = [&](const std::vector<int>& v) {
      py::array_t<std::int64_t> a(n);
      std::copy(v.begin(), v.end(), a.mutable_data());
      return a;
    };
    py::array_t<double> ys(n);
    std::copy(y0.begin(), y0.end(), ys.mutable_data());
    py::dict lab;
    for (std::size_t l = 0; l < kLabelNames.size(); ++l) {
      py::array_t<bool> a(n);
      for (py::ssize_t i = 0; i < n; ++i)
        a.mutable_data()[i] = labels[static_cast<std::size_t>(i)][l];
      lab[py::str(std::string(kLabelNames[l]))] = a;
    }
    py::dict out;
    out["steps"] = n - 1;
    out["terminated"] = terminated;
    out["feature_state_start"] = fs0;
    out["feature_state_end"] = states.back();
    out["action"] = ints(actions);
    out["cell_x"] = ints(cells_x);
    out["cell_y"] = ints(cells_y);
    out["hand_closed"] = ints(hands);
    out["hand_moved"] = ints(moved);
    out["feature_state"] = ints(states);
    out["y0"] = ys;
    out["labels"] = lab;
    return out;
  }

 private:
  pipeline::Skill skill_;
  fs::path dir_;
  std::shared_ptr<PyAbstraction> abstraction_;
};

template <class T>
py::array_t<T> vec_array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

ResolvedConfig config_of(const std::filesystem::path& config,
                         const std::vector<std::string>& overrides) {
  return resolve(config, overrides, std::nullopt);
}

}  // namespace

void bind_store(py::module_& m) {
  py::class_<PyAbstraction, std::shared_ptr<PyAbstraction>>(
      m, "Abstraction",
      "A saved abstraction: its encoder and clusterer (loaded), quantizer and metadata.")
      .def_property_readonly("id", [](const PyAbstraction& a) { return a.meta().id; })
      .def_property_readonly("option", [](const PyAbstraction& a) { return a.meta().option; })
      .def_property_readonly("dir", [](const PyAbstraction& a) { return a.dir().string(); })
      .def_property_readonly("encoder_plugin",
                             [](const PyAbstraction& a) { return a.meta().encoder_plugin; })
      .def_property_readonly("clusterer_plugin",
                             [](const PyAbstraction& a) { return a.meta().clusterer_plugin; })
      .def_property_readonly("input_dim", [](const PyAbstraction& a) { return a.meta().input_dim; })
      .def_property_readonly("output_dim",
                             [](const PyAbstraction& a) { return a.meta().output_dim; })
      .def_property_readonly("image_shape",
                             [](const PyAbstraction& a) {
                               const ImageSpec& s = a.meta().image;
                               return py::make_tuple(s.cameras, s.height, s.width);
                             })
      .def_property_readonly(
          "quantizer", [](const PyAbstraction& a) { return quantizer_dict(a.meta().quantizer); })
      .def_property_readonly("centers",
                             [](const PyAbstraction& a) {
                               const auto& c = a.meta().centers;
                               const Eigen::Index d = c.empty() ? 0 : c.front().size();
                               py::array_t<double> out({static_cast<Eigen::Index>(c.size()), d});
                               for (std::size_t i = 0; i < c.size(); ++i)
                                 std::copy(c[i].data(), c[i].data() + d,
                                           out.mutable_data() + static_cast<Eigen::Index>(i) * d);
                               return out;
                             })
      .def_property_readonly("samples_until_frozen",
                             [](const PyAbstraction& a) { return a.meta().samples_until_frozen; })
      .def_property_readonly("trained_samples",
                             [](const PyAbstraction& a) { return a.meta().trained_samples; })
      .def_property_readonly("iteration_frozen",
                             [](const PyAbstraction& a) { return a.meta().iteration_frozen; })
      .def_property_readonly("smoothed_error",
                             [](const PyAbstraction& a) { return a.meta().smoothed_error; })
      .def_property_readonly("encoder", &PyAbstraction::encoder_ptr)
      .def_property_readonly("clusterer", &PyAbstraction::clusterer_ptr)
      .def(
          "encode", [](const PyAbstraction& a, py::handle x) { return a.encoder().encode(x); },
          py::arg("x"),
          "The abstraction's output y for an observation (any shape holding input_dim values per "
          "row: (cameras, height, width) is one row) or rows of them.")
      .def("feature_state", &PyAbstraction::feature_state, py::arg("y"), py::arg("previous") = -1,
           "The quantized feature state (0 / 1) of y, or of each row of a stream of y (with the "
           "hysteresis band, each row after the one before).")
      .def("__repr__", [](const PyAbstraction& a) {
        return "<skillab.Abstraction " + std::to_string(a.meta().id) + " of option '" +
               a.meta().option + "', " + a.meta().encoder_plugin + " -> " +
               std::to_string(a.meta().output_dim) + " outputs>";
      });

  py::class_<PySkill, std::shared_ptr<PySkill>>(
      m, "Skill", "A saved skill: its policy over (cell, hand, feature state) and its abstraction.")
      .def_property_readonly("id", [](const PySkill& s) { return s.skill().id; })
      .def_property_readonly("option", [](const PySkill& s) { return s.skill().option; })
      .def_property_readonly("dir", [](const PySkill& s) { return s.dir().string(); })
      .def_property_readonly("abstraction", &PySkill::abstraction)
      .def_property_readonly("abstraction_id",
                             [](const PySkill& s) { return s.skill().abstraction; })
      .def_property_readonly("timeout", [](const PySkill& s) { return s.skill().timeout; })
      .def_property_readonly("persistence", [](const PySkill& s) { return s.skill().persistence; })
      .def_property_readonly("model_samples",
                             [](const PySkill& s) { return s.skill().model_samples; })
      .def_property_readonly("space",
                             [](const PySkill& s) {
                               py::dict d;
                               d["cols"] = s.skill().space.cols;
                               d["rows"] = s.skill().space.rows;
                               d["hands"] = s.skill().space.hands;
                               d["states"] = s.skill().space.states();
                               return d;
                             })
      .def_property_readonly("quantizer",
                             [](const PySkill& s) { return quantizer_dict(s.skill().quantizer); })
      .def_property_readonly("policy", [](const PySkill& s) { return vec_array(s.skill().policy); })
      .def_property_readonly(
          "initiation",
          [](const PySkill& s) {
            py::array_t<bool> a(static_cast<py::ssize_t>(s.skill().initiation.size()));
            for (std::size_t i = 0; i < s.skill().initiation.size(); ++i)
              a.mutable_data()[i] = s.skill().initiation[i] != 0;
            return a;
          })
      .def_property_readonly("rewards",
                             [](const PySkill& s) { return vec_array(s.skill().rewards); })
      .def_property_readonly("visits", [](const PySkill& s) { return vec_array(s.skill().visits); })
      .def_property_readonly("q", [](const PySkill& s) { return matrix_to_array(s.skill().q); })
      .def(
          "state_index",
          [](const PySkill& s, std::pair<int, int> cell, py::handle hand, int fs) {
            const HandArg ha = parse_hand(hand);
            return s.skill().space.index({cell.first, cell.second}, ha.closed, fs, ha.moved);
          },
          py::arg("cell"), py::arg("hand"), py::arg("feature_state"),
          "The augmented state's index (into policy, q): feature_state * poses + hand * cells + "
          "y * cols + x.")
      .def("act", &PySkill::act, py::arg("cell"), py::arg("hand"), py::arg("y"),
           "The policy's action (0-5, names in skillab.ACTIONS) in cell (x, y) with the hand "
           "state (bool, or 'open' / 'closed' / 'moved': closed and the arm moved since it "
           "closed) and y: the feature state (0 / 1) or the "
           "abstraction's output (quantized by the skill's quantizer).")
      .def("run", &PySkill::run, py::arg("world"), py::arg("max_steps") = py::none(),
           "Executes the skill in `world` from its current state (reset it first), as the run's "
           "evaluation does, until the feature state changes or max_steps (default: the "
           "skill's timeout). Returns a dict of per-step arrays (row 0 is the start): action "
           "(-1 at the start), cell_x, cell_y, hand_closed, feature_state, y0, labels; and "
           "steps, terminated, feature_state_start, feature_state_end.")
      .def("__repr__", [](const PySkill& s) {
        return "<skillab.Skill " + std::to_string(s.skill().id) + " on abstraction " +
               std::to_string(s.skill().abstraction) + " (option '" + s.skill().option + "')>";
      });

  m.def(
      "_load_set",
      [](const std::filesystem::path& path, const std::filesystem::path& config,
         const std::vector<std::string>& overrides) {
        const ResolvedConfig cfg = config_of(config, overrides);
        const pipeline::LoadedSet set =
            pipeline::load_path(path, SourceLoc{path.string(), 0, 0, {}});
        py::list abstractions, skills;
        for (const auto& a : set.abstractions)
          abstractions.append(std::make_shared<PyAbstraction>(a, cfg));
        for (const auto& k : set.skills) skills.append(std::make_shared<PySkill>(k, cfg));
        return py::make_tuple(abstractions, skills);
      },
      py::arg("path"), py::arg("config"), py::arg("overrides") = std::vector<std::string>{},
      "(abstractions, skills) saved at `path` (a run directory, an abstraction or a skill), their "
      "encoders and clusterers made from `config` (the run's config.yaml).");
}

}  // namespace skillab::python
