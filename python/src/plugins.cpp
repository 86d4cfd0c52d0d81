// Encoder, clusterer and learner plugins from Python: skillab.encoder(name, section), ... and the
// same from a config file's sections.
#include "plugins.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "skillab/components.hpp"

namespace skillab::python {

namespace {

// The array's rows as (rows, cols) of float32, in place when the layout allows.
struct Rows {
  py::array_t<float, py::array::c_style> a;
  Eigen::Index rows = 0, cols = 0;
  bool one = false;  // the input was 1-D
  const float* row(Eigen::Index i) const { return a.data() + i * cols; }
};

Rows rows_of(py::handle x, const char* what) {
  Rows r;
  r.a = as_float32(x);
  if (r.a.ndim() == 1) {
    r.one = true;
    r.rows = 1;
    r.cols = r.a.shape(0);
  } else if (r.a.ndim() == 2) {
    r.rows = r.a.shape(0);
    r.cols = r.a.shape(1);
  } else if (r.a.ndim() == 3) {  // one observation (cameras, height, width)
    r.one = true;
    r.rows = 1;
    r.cols = r.a.shape(0) * r.a.shape(1) * r.a.shape(2);
  } else if (r.a.ndim() == 4) {  // observations (n, cameras, height, width)
    r.rows = r.a.shape(0);
    r.cols = r.a.shape(1) * r.a.shape(2) * r.a.shape(3);
  } else {
    throw_usage(std::string(what) +
                ": expected a 1-D sample, a 2-D array of rows, one observation (cameras, height, "
                "width) or a stack of them, got " +
                std::to_string(r.a.ndim()) + " dimensions");
  }
  if (r.cols == 0) throw_usage(std::string(what) + ": the sample is empty");
  return r;
}

py::array_t<double, py::array::c_style> as_float64(py::handle a) {
  auto out = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!out) throw py::error_already_set();
  return out;
}

std::string g10(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// Makes a plugin of `kind` named `name` with `section`, as Components does for a run config
// {kind: section + plugin: name, seed: seed}: the instance's seed is derive_seed(seed,
// "<kind>/<stream>") (the command's `apply` and `solve` use the stream "apply" / "solve").
std::shared_ptr<void> make_plugin(PluginKind kind, const std::string& name, py::handle section,
                                  std::uint64_t seed, const std::string& stream,
                                  std::string& plugin_name) {
  const std::string k(kind_name(kind));
  const std::string what = "skillab." + k + "('" + name + "')";
  ConfigNode sec = section_from_python(section, what);
  SourceLoc loc;
  loc.file = what;
  if (const ConfigNode* p = sec.find("plugin"); p && !(p->is_scalar() && p->text() == name))
    throw ConfigError(p->loc(), "the section names plugin '" + (p->is_scalar() ? p->text() : "?") +
                                    "', but '" + name + "' was requested");
  sec.set("plugin", ConfigNode::scalar(name, loc), loc);
  ConfigNode root = ConfigNode::map(loc);
  root.set(k, std::move(sec), loc);
  Components comps(root, seed, default_cache_dir());
  plugin_name = comps.plugin_name(kind);
  return comps.make_raw(kind, stream);
}

std::shared_ptr<void> make_from_config(PluginKind kind, const std::filesystem::path& config,
                                       const std::vector<std::string>& overrides,
                                       std::optional<std::int64_t> seed, const std::string& stream,
                                       std::string& plugin_name) {
  const ResolvedConfig r = resolve(config, overrides, seed);
  Components comps(r.root, config_seed(r.root), default_cache_dir());
  plugin_name = comps.plugin_name(kind);
  return comps.make_raw(kind, stream);
}

}  // namespace

py::array_t<double> matrix_to_array(const Eigen::MatrixXd& m) {
  py::array_t<double> out({m.rows(), m.cols()});
  auto w = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) w(i, j) = m(i, j);
  return out;
}

// --- encoder ---------------------------------------------------------------------------------

PyEncoder::PyEncoder(std::shared_ptr<Encoder> encoder, std::string plugin, bool initialized)
    : encoder_(std::move(encoder)), plugin_(std::move(plugin)), initialized_(initialized) {}

void PyEncoder::ensure(int dim) {
  if (!initialized_) {
    encoder_->initialize(dim);
    initialized_ = true;
    return;
  }
  check_dim(dim);
}

void PyEncoder::check_dim(Eigen::Index dim) const {
  if (dim != encoder_->input_dim())
    throw_usage("encoder '" + plugin_ + "' takes samples of " +
                std::to_string(encoder_->input_dim()) + " values, got " + std::to_string(dim));
}

namespace {

// The encoder's outputs for every row of `r` (`f(row, i)` gives one), as a (rows, j) array, or a
// 1-D one for a single sample; the GIL is released while the plugin works.
template <typename F>
py::array_t<double> map_rows(const Rows& r, Eigen::Index j, F f) {
  py::array_t<double> out({r.rows, j});
  double* dst = out.mutable_data();
  {
    py::gil_scoped_release nogil;
    for (Eigen::Index i = 0; i < r.rows; ++i) {
      const Eigen::VectorXd y = f(Eigen::Map<const Eigen::VectorXf>(r.row(i), r.cols), i);
      if (y.size() != j)
        throw std::runtime_error("the encoder returned " + std::to_string(y.size()) +
                                 " values, expected " + std::to_string(j));
      std::copy(y.data(), y.data() + j, dst + i * j);
    }
  }
  if (r.one) return out.attr("reshape")(j).cast<py::array_t<double>>();
  return out;
}

}  // namespace

py::array_t<double> PyEncoder::update(py::handle x, std::optional<bool> continues) {
  const Rows r = rows_of(x, "update");
  if (!r.one) throw_usage("update: expected one 1-D sample (use train() for rows)");
  ensure(static_cast<int>(r.cols));
  const bool c = continues.value_or(started_);
  Eigen::VectorXd y;
  {
    py::gil_scoped_release nogil;
    y = encoder_->update(Eigen::Map<const Eigen::VectorXf>(r.row(0), r.cols), c);
  }
  started_ = true;
  return to_array(y);
}

py::array_t<double> PyEncoder::train(py::handle x, bool continues) {
  const Rows r = rows_of(x, "train");
  ensure(static_cast<int>(r.cols));
  py::array_t<double> out = map_rows(
      r, encoder_->output_dim(),
      [&](const auto& row, Eigen::Index i) { return encoder_->update(row, i > 0 || continues); });
  started_ = true;
  return out;
}

py::array_t<double> PyEncoder::encode(py::handle x) const {
  const Rows r = rows_of(x, "encode");
  if (!initialized_)
    throw_usage("encoder '" + plugin_ + "' has not learned anything yet (call update or train)");
  check_dim(r.cols);
  return map_rows(r, encoder_->output_dim(),
                  [&](const auto& row, Eigen::Index) { return encoder_->encode(row); });
}

py::bytes PyEncoder::save() const {
  std::ostringstream s;
  encoder_->save(s);
  return py::bytes(s.str());
}

void PyEncoder::load(const py::bytes& state) {
  std::istringstream s{std::string(state)};
  encoder_->load(s);
  initialized_ = true;
  started_ = false;
}

// --- clusterer -------------------------------------------------------------------------------

PyClusterer::PyClusterer(std::shared_ptr<Clusterer> clusterer, std::string plugin, int dim)
    : clusterer_(std::move(clusterer)), plugin_(std::move(plugin)), dim_(dim) {}

void PyClusterer::ensure(int dim) {
  if (dim_ == 0) {
    clusterer_->initialize(dim);
    dim_ = dim;
    return;
  }
  if (dim != dim_)
    throw_usage("clusterer '" + plugin_ + "' takes outputs of " + std::to_string(dim_) +
                " values, got " + std::to_string(dim));
}

py::tuple PyClusterer::update(py::handle y) {
  auto a = as_float64(y);
  if (a.ndim() != 1) throw_usage("update: expected one 1-D output (use train() for rows)");
  ensure(static_cast<int>(a.shape(0)));
  const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
  const ClusterStep s = clusterer_->update(v);
  return py::make_tuple(s.winner, s.error, s.total_error);
}

py::array_t<double> PyClusterer::train(py::handle y) {
  auto a = as_float64(y);
  if (a.ndim() != 2) throw_usage("train: expected a 2-D array of outputs (rows, J)");
  const Eigen::Index n = a.shape(0), d = a.shape(1);
  ensure(static_cast<int>(d));
  py::array_t<double> out({n, Eigen::Index{3}});
  auto w = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(a.data() + i * d, d);
    const ClusterStep s = clusterer_->update(v);
    w(i, 0) = s.winner;
    w(i, 1) = s.error;
    w(i, 2) = s.total_error;
  }
  return out;
}

py::object PyClusterer::assign(py::handle y) const {
  auto a = as_float64(y);
  if (a.ndim() == 1)
    return py::int_(clusterer_->assign(Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0))));
  if (a.ndim() != 2) throw_usage("assign: expected a 1-D output or a 2-D array of them");
  const Eigen::Index n = a.shape(0), d = a.shape(1);
  py::array_t<std::int64_t> out(n);
  for (Eigen::Index i = 0; i < n; ++i)
    out.mutable_data()[i] =
        clusterer_->assign(Eigen::Map<const Eigen::VectorXd>(a.data() + i * d, d));
  return out;
}

py::object PyClusterer::distance(py::handle y) const {
  auto a = as_float64(y);
  if (a.ndim() == 1)
    return py::float_(
        clusterer_->distance(Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0))));
  if (a.ndim() != 2) throw_usage("distance: expected a 1-D output or a 2-D array of them");
  const Eigen::Index n = a.shape(0), d = a.shape(1);
  py::array_t<double> out(n);
  for (Eigen::Index i = 0; i < n; ++i)
    out.mutable_data()[i] =
        clusterer_->distance(Eigen::Map<const Eigen::VectorXd>(a.data() + i * d, d));
  return out;
}

py::array_t<double> PyClusterer::centers() const {
  const auto c = clusterer_->centers();
  const Eigen::Index d = c.empty() ? dim_ : c.front().size();
  py::array_t<double> out({static_cast<Eigen::Index>(c.size()), d});
  for (std::size_t i = 0; i < c.size(); ++i)
    std::copy(c[i].data(), c[i].data() + d, out.mutable_data() + i * d);
  return out;
}

py::bytes PyClusterer::save() const {
  std::ostringstream s;
  clusterer_->save(s);
  return py::bytes(s.str());
}

void PyClusterer::load(const py::bytes& state, int dim) {
  std::istringstream s{std::string(state)};
  clusterer_->load(s);
  const auto c = clusterer_->centers();
  dim_ = dim > 0 ? dim : (c.empty() ? 0 : static_cast<int>(c.front().size()));
}

// --- learner ---------------------------------------------------------------------------------

namespace {

class PyLearner {
 public:
  PyLearner(std::shared_ptr<Learner> l, std::string plugin)
      : learner_(std::move(l)), plugin_(std::move(plugin)) {}
  const std::string& plugin() const { return plugin_; }

  // The checks and messages of `skillab solve` (rows of P sum to 1; with allow_no_data, 0 too).
  Solution solve(py::handle p_in, py::handle r_in, double gamma, py::handle features,
                 bool allow_no_data) {
    auto p = as_float64(p_in);
    auto r = as_float64(r_in);
    if (p.ndim() != 3)
      throw_usage("P: expected shape (states, actions, states), got " + std::to_string(p.ndim()) +
                  " dimensions");
    if (r.ndim() != 2)
      throw_usage("R: expected shape (states, actions), got " + std::to_string(r.ndim()) +
                  " dimensions");
    const Eigen::Index S = p.shape(0), A = p.shape(1);
    if (S == 0 || A == 0) throw_usage("P: needs at least one state and one action");
    if (p.shape(2) != S)
      throw_usage("P: shape must be (states, actions, states), got (" + std::to_string(S) + ", " +
                  std::to_string(A) + ", " + std::to_string(p.shape(2)) + ")");
    if (r.shape(0) != S || r.shape(1) != A)
      throw_usage("R: shape must be (states, actions) = (" + std::to_string(S) + ", " +
                  std::to_string(A) + ") to match P, got (" + std::to_string(r.shape(0)) + ", " +
                  std::to_string(r.shape(1)) + ")");
    if (!(gamma >= 0.0 && gamma < 1.0)) throw_usage("gamma must be in [0, 1), got " + g10(gamma));
    const double* pd = p.data();
    for (Eigen::Index s = 0; s < S; ++s)
      for (Eigen::Index a = 0; a < A; ++a) {
        double sum = 0.0;
        for (Eigen::Index s2 = 0; s2 < S; ++s2) {
          const double v = pd[(s * A + a) * S + s2];
          if (v < 0.0)
            throw_usage("P[" + std::to_string(s) + ", " + std::to_string(a) + ", " +
                        std::to_string(s2) + "] = " + g10(v) + " is negative");
          sum += v;
        }
        const bool one = std::abs(sum - 1.0) <= 1e-6;
        const bool empty = std::abs(sum) <= 1e-6;
        if (!one && !(empty && allow_no_data))
          throw_usage("P: row (state " + std::to_string(s) + ", action " + std::to_string(a) +
                      ") sums to " + g10(sum) + ", not 1" +
                      (empty ? " (an all-zero row means no data: pass allow_no_data=True to let "
                               "the learner's rule handle it)"
                             : ""));
      }
    FiniteMdp mdp;
    mdp.states = static_cast<int>(S);
    mdp.actions = static_cast<int>(A);
    mdp.gamma = gamma;
    mdp.transitions.assign(pd, pd + S * A * S);
    mdp.rewards.assign(r.data(), r.data() + S * A);
    if (!features.is_none()) {
      auto f = as_float64(features);
      if (f.ndim() != 2 || f.shape(0) != S * A)
        throw_usage("features: expected shape (states * actions, k) = (" + std::to_string(S * A) +
                    ", k)");
      mdp.features.resize(f.shape(0), f.shape(1));
      for (Eigen::Index i = 0; i < f.shape(0); ++i)
        for (Eigen::Index j = 0; j < f.shape(1); ++j) mdp.features(i, j) = f.at(i, j);
    }
    py::gil_scoped_release nogil;
    return learner_->solve(mdp);
  }

 private:
  std::shared_ptr<Learner> learner_;
  std::string plugin_;
};

}  // namespace

namespace {

// The two factories of one kind of plugin: `name(plugin, section, *, seed, stream)` by plugin name
// and YAML section, and `name_from_config(config, overrides, seed, stream)` as the command makes it
// from a config file. `stream`: the default random stream (the command that uses the kind).
template <class Interface, class Wrapper>
void def_factories(py::module_& m, PluginKind kind, const std::string& name, const char* stream,
                   const char* by_name_doc, const char* from_config_doc) {
  m.def(
      name.c_str(),
      [kind](const std::string& plugin_name, py::object section, std::uint64_t seed,
             const std::string& stream_name) {
        std::string plugin;
        auto p = make_plugin(kind, plugin_name, section, seed, stream_name, plugin);
        return Wrapper(std::static_pointer_cast<Interface>(p), plugin);
      },
      py::arg("name"), py::arg("section") = py::none(), py::kw_only(), py::arg("seed") = 0,
      py::arg("stream") = stream, by_name_doc);
  m.def((name + "_from_config").c_str(),
        [kind](const std::filesystem::path& config, const std::vector<std::string>& overrides,
               std::optional<std::int64_t> seed, const std::string& stream_name) {
          std::string plugin;
          auto p = make_from_config(kind, config, overrides, seed, stream_name, plugin);
          return Wrapper(std::static_pointer_cast<Interface>(p), plugin);
        },
        py::arg("config"), py::arg("overrides") = std::vector<std::string>{},
        py::arg("seed") = py::none(), py::arg("stream") = stream, from_config_doc);
}

}  // namespace

void bind_plugins(py::module_& m) {
  py::class_<PyEncoder, std::shared_ptr<PyEncoder>>(
      m, "Encoder",
      "An encoder plugin (y = φ(x)). update / train learn online; encode (alias "
      "execute) applies the current abstraction. Inputs are float32 rows; a "
      "float32 C-contiguous array is used without copying.")
      .def("update", &PyEncoder::update, py::arg("x"), py::arg("continues") = py::none(),
           "One online step on a 1-D sample; returns y. `continues`: the sample follows the "
           "previous one in time (default: True after the first update).")
      .def("train", &PyEncoder::train, py::arg("x"), py::arg("continues") = false,
           "One update per row (a stream in time); returns the outputs during training, (rows, J).")
      .def("encode", &PyEncoder::encode, py::arg("x"),
           "The abstraction applied without learning: (d,) → (J,), (rows, d) → (rows, J).")
      .def("execute", &PyEncoder::encode, py::arg("x"), "Same as encode (MDP's name).")
      .def("save", &PyEncoder::save, "The learned state as bytes (load() restores it).")
      .def("load", &PyEncoder::load, py::arg("state"))
      .def_property_readonly("plugin", &PyEncoder::plugin)
      .def_property_readonly("input_dim", &PyEncoder::input_dim)
      .def_property_readonly("output_dim", &PyEncoder::output_dim)
      .def_property_readonly("progress", &PyEncoder::progress)
      .def("__repr__", [](const PyEncoder& e) {
        return "<skillab.Encoder '" + e.plugin() + "' " + std::to_string(e.input_dim()) + " -> " +
               std::to_string(e.output_dim()) + ">";
      });

  py::class_<PyClusterer, std::shared_ptr<PyClusterer>>(
      m, "Clusterer",
      "A clusterer plugin: maps outputs y to states and keeps the estimation "
      "error.")
      .def("update", &PyClusterer::update, py::arg("y"),
           "One online step; returns (winner, error, total_error).")
      .def("train", &PyClusterer::train, py::arg("y"),
           "update() per row; returns (rows, 3): winner, error, total error.")
      .def("assign", &PyClusterer::assign, py::arg("y"), "Nearest prototype (no learning).")
      .def("distance", &PyClusterer::distance, py::arg("y"),
           "Distance to the nearest prototype (no learning).")
      .def("save", &PyClusterer::save)
      .def("load", &PyClusterer::load, py::arg("state"), py::arg("dim") = 0)
      .def_property_readonly("centers", &PyClusterer::centers)
      .def_property_readonly("total_error", &PyClusterer::total_error)
      .def_property_readonly("plugin", &PyClusterer::plugin)
      .def("__repr__", [](const PyClusterer& c) {
        return "<skillab.Clusterer '" + c.plugin() + "' " +
               std::to_string(c.clusterer().centers().size()) + " centers>";
      });

  py::class_<Solution>(m, "Solution", "A learner's answer: policy, Q, iterations, converged.")
      .def_property_readonly(
          "policy",
          [](const Solution& s) {
            py::array_t<std::int64_t> out(static_cast<py::ssize_t>(s.policy.size()));
            std::copy(s.policy.begin(), s.policy.end(), out.mutable_data());
            return out;
          })
      .def_property_readonly("q", [](const Solution& s) { return matrix_to_array(s.q); })
      .def_readonly("iterations", &Solution::iterations)
      .def_readonly("converged", &Solution::converged)
      .def("__repr__", [](const Solution& s) {
        return "<skillab.Solution " + std::to_string(s.policy.size()) + " states, " +
               (s.converged ? "converged" : "NOT converged") + " after " +
               std::to_string(s.iterations) + " iterations>";
      });

  py::class_<PyLearner, std::shared_ptr<PyLearner>>(
      m, "Learner", "A learner plugin: solves a finite MDP (P, R, γ).")
      .def("solve", &PyLearner::solve, py::arg("P"), py::arg("R"), py::arg("gamma") = 0.9,
           py::arg("features") = py::none(), py::arg("allow_no_data") = false,
           "Solves P (states, actions, states) and R (states, actions) with discount gamma, with "
           "the checks of `skillab solve`. Returns a Solution.")
      .def_property_readonly("plugin", &PyLearner::plugin)
      .def("__repr__", [](const PyLearner& l) { return "<skillab.Learner '" + l.plugin() + "'>"; });

  def_factories<Encoder, PyEncoder>(
      m, PluginKind::Encoder, "encoder", "apply",
      "An encoder plugin by name with its YAML section (a dict, YAML text or a path). Its random "
      "stream is the one `skillab apply` gives it for a config with this section and `seed`.",
      "The encoder of a config file, as `skillab apply CONFIG overrides` makes it.");
  def_factories<Clusterer, PyClusterer>(
      m, PluginKind::Clusterer, "clusterer", "apply",
      "A clusterer plugin by name with its YAML section.",
      "The clusterer of a config file, as `skillab apply` makes it.");
  def_factories<Learner, PyLearner>(m, PluginKind::Learner, "learner", "solve",
                                    "A learner plugin by name with its YAML section.",
                                    "The learner of a config file, as `skillab solve` makes it.");
}

}  // namespace skillab::python
