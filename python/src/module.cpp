// The Python module `skillab._skillab`: errors, config conversion, compose/validate, and the module
// definition. The pure-Python package `skillab` (python/skillab/) re-exports it.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "common.hpp"
#include "skillab/loader.hpp"
#include "skillab/pipeline/experiment.hpp"

namespace skillab::python {

namespace {

PyObject* g_error = nullptr;
PyObject* g_config_error = nullptr;
PyObject* g_plugin_error = nullptr;
PyObject* g_usage_error = nullptr;

// The C++ side of skillab.UsageError.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

py::object optional_int(int v) { return v > 0 ? py::object(py::int_(v)) : py::object(py::none()); }
py::object optional_str(const std::string& s) {
  return s.empty() ? py::object(py::none()) : py::object(py::str(s));
}

void raise(PyObject* type, const py::object& instance) { PyErr_SetObject(type, instance.ptr()); }

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_int_text(const std::string& t) {
  std::size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
  if (i >= t.size()) return false;
  for (; i < t.size(); ++i)
    if (t[i] < '0' || t[i] > '9') return false;
  return true;
}

// [-+]? ( digits [. digits*]? | . digits ) ([eE] [-+]? digits)?
bool is_float_text(const std::string& t) {
  std::size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
  std::size_t digits = 0;
  while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
  if (i < t.size() && t[i] == '.') {
    ++i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '-' || t[i] == '+')) ++i;
    std::size_t exp = 0;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++exp;
    if (exp == 0) return false;
  }
  return i == t.size();
}

py::object scalar_to_python(const ConfigNode& n) {
  const std::string& t = n.text();
  if (n.quoted()) return py::str(t);
  const std::string l = lower(t);
  if (l == "true") return py::bool_(true);
  if (l == "false") return py::bool_(false);
  if (l == "null" || t == "~" || t.empty()) return py::none();
  if (is_int_text(t))
    return py::reinterpret_steal<py::object>(PyLong_FromString(t.c_str(), nullptr, 10));
  if (is_float_text(t)) return py::float_(std::strtod(t.c_str(), nullptr));
  if (l == ".inf" || l == "+.inf") return py::float_(INFINITY);
  if (l == "-.inf") return py::float_(-INFINITY);
  if (l == ".nan") return py::float_(NAN);
  return py::str(t);
}

}  // namespace

[[noreturn]] void throw_usage(const std::string& message) { throw UsageError(message); }

py::object to_python(const ConfigNode& node) {
  switch (node.type()) {
    case ConfigNode::Type::Null:
      return py::none();
    case ConfigNode::Type::Scalar:
      return scalar_to_python(node);
    case ConfigNode::Type::Sequence: {
      py::list out;
      for (const auto& item : node.items()) out.append(to_python(item));
      return out;
    }
    case ConfigNode::Type::Map: {
      py::dict out;
      for (const auto& e : node.entries()) out[py::str(e.key)] = to_python(e.value);
      return out;
    }
  }
  return py::none();
}

ConfigNode from_python(py::handle value, const SourceLoc& loc) {
  // Leaked on purpose: a static py::object would be released after the interpreter ends.
  static const py::handle np_generic =
      py::object(py::module_::import("numpy").attr("generic")).release();
  if (value.is_none()) {
    ConfigNode n;
    n.set_loc(loc);
    return n;
  }
  if (py::isinstance(value, np_generic)) return from_python(value.attr("item")(), loc);
  if (PyBool_Check(value.ptr()))
    return ConfigNode::scalar(value.ptr() == Py_True ? "true" : "false", loc);
  if (PyLong_Check(value.ptr())) return ConfigNode::scalar(py::str(value).cast<std::string>(), loc);
  if (PyFloat_Check(value.ptr()))
    return ConfigNode::scalar(py::repr(value).cast<std::string>(), loc);
  if (py::isinstance<py::str>(value))
    return ConfigNode::scalar(value.cast<std::string>(), loc, /*quoted=*/true);
  if (py::isinstance<py::dict>(value)) {
    ConfigNode m = ConfigNode::map(loc);
    for (auto item : py::reinterpret_borrow<py::dict>(value)) {
      if (!py::isinstance<py::str>(item.first))
        throw ConfigError(
            loc, "a config key must be a string, got " + py::repr(item.first).cast<std::string>());
      const std::string key = item.first.cast<std::string>();
      m.set(key, from_python(item.second, loc), loc);
    }
    return m;
  }
  if (py::isinstance<py::array>(value)) return from_python(value.attr("tolist")(), loc);
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    ConfigNode s = ConfigNode::sequence(loc);
    for (auto item : value) s.push_back(from_python(item, loc));
    return s;
  }
  throw ConfigError(loc, "cannot put a Python " +
                             py::str(value.get_type().attr("__name__")).cast<std::string>() +
                             " into a config (use dict, list, str, int, float, bool or None)");
}

ConfigNode section_from_python(py::handle value, const std::string& what) {
  SourceLoc loc;
  loc.file = what;
  static const py::handle path_like =
      py::object(py::module_::import("os").attr("PathLike")).release();
  ConfigNode n;
  if (value.is_none()) {
    n = ConfigNode::map(loc);
  } else if (py::isinstance(value, path_like)) {
    n = ConfigNode::load_file(py::str(value.attr("__fspath__")()).cast<std::string>());
  } else if (py::isinstance<py::str>(value)) {
    n = ConfigNode::parse(value.cast<std::string>(), what);
  } else {
    n = from_python(value, loc);
  }
  if (n.is_null()) n = ConfigNode::map(n.loc());
  if (!n.is_map())
    throw ConfigError(n.loc(), "a plugin section must be a map, got " + n.type_name());
  return n;
}

ResolvedConfig resolve(const std::filesystem::path& config,
                       const std::vector<std::string>& overrides,
                       std::optional<std::int64_t> seed) {
  std::vector<std::string> all = overrides;
  if (seed) {
    if (*seed < 0)
      throw_usage("seed " + std::to_string(*seed) + " is negative: a seed is 0 to 2^63 - 1");
    all.push_back("seed=" + std::to_string(*seed));
  }
  return resolve_config(config, all);
}

py::array_t<float, py::array::c_style> as_float32(py::handle a) {
  auto out = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!out) throw py::error_already_set();
  return out;
}

py::array_t<double> to_array(const Eigen::VectorXd& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

void register_errors(py::module_& m) {
  g_error = PyErr_NewExceptionWithDoc("skillab.Error", "Base class of skillab's errors.",
                                      PyExc_Exception, nullptr);
  py::tuple config_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_config_error = PyErr_NewExceptionWithDoc(
      "skillab.ConfigError",
      "A bad config: the message the command prints (it starts with the location), and the "
      "location as attributes: file, line, column (None when unknown), override (the override "
      "that set the value, or None) and location (\"file:line:column\").",
      config_bases.ptr(), nullptr);
  py::tuple plugin_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_RuntimeError));
  g_plugin_error = PyErr_NewExceptionWithDoc(
      "skillab.PluginError",
      "A plugin could not be loaded or created: the command's message (reason, requested plugin, "
      "resolved path, paths searched, plugins found) and `kind`, the reason as the command names "
      "it (\"not found\", \"build mismatch\", ...).",
      plugin_bases.ptr(), nullptr);
  py::tuple usage_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_usage_error = PyErr_NewExceptionWithDoc(
      "skillab.UsageError",
      "Bad arguments (what the command reports with exit code 2 that is not a config error).",
      usage_bases.ptr(), nullptr);
  m.attr("Error") = py::handle(g_error);
  m.attr("ConfigError") = py::handle(g_config_error);
  m.attr("PluginError") = py::handle(g_plugin_error);
  m.attr("UsageError") = py::handle(g_usage_error);

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      py::object inst = py::reinterpret_borrow<py::object>(g_config_error)(e.what());
      const SourceLoc& w = e.where();
      inst.attr("message") = py::str(e.what());
      inst.attr("file") = optional_str(w.file);
      inst.attr("line") = optional_int(w.line);
      inst.attr("column") = optional_int(w.column);
      inst.attr("override") = optional_str(w.override);
      inst.attr("location") = py::str(w.describe());
      raise(g_config_error, inst);
    } catch (const PluginError& e) {
      py::object inst = py::reinterpret_borrow<py::object>(g_plugin_error)(e.what());
      inst.attr("message") = py::str(e.what());
      inst.attr("kind") = py::str(std::string(plugin_error_name(e.kind())));
      raise(g_plugin_error, inst);
    } catch (const UsageError& e) {
      py::object inst = py::reinterpret_borrow<py::object>(g_usage_error)(e.what());
      inst.attr("message") = py::str(e.what());
      raise(g_usage_error, inst);
    }
  });
}

void bind_config(py::module_& m) {
  m.def(
      "compose",
      [](const std::filesystem::path& config, const std::vector<std::string>& overrides,
         std::optional<std::int64_t> seed, bool validate) {
        const ResolvedConfig r = resolve(config, overrides, seed);
        if (validate) validate_experiment(r, /*complete=*/false);
        return to_python(r.root);
      },
      py::arg("config"), py::arg("overrides") = std::vector<std::string>{},
      py::arg("seed") = py::none(), py::arg("validate") = true,
      "The resolved config (groups composed, overrides applied) as a dict: what `skillab config "
      "CONFIG overrides` prints. With validate (the default), checked as `skillab validate` does; "
      "raises ConfigError or PluginError with the command's message.");
  m.def(
      "config_yaml",
      [](const std::filesystem::path& config, const std::vector<std::string>& overrides,
         std::optional<std::int64_t> seed) {
        return resolve(config, overrides, seed).root.to_yaml();
      },
      py::arg("config"), py::arg("overrides") = std::vector<std::string>{},
      py::arg("seed") = py::none(),
      "The resolved YAML text, exactly as `skillab config` prints it.");
  m.def(
      "validate",
      [](const std::filesystem::path& config, const std::vector<std::string>& overrides,
         std::optional<std::int64_t> seed, bool complete) {
        const ResolvedConfig r = resolve(config, overrides, seed);
        validate_experiment(r, complete);
        return missing_sections(r);
      },
      py::arg("config"), py::arg("overrides") = std::vector<std::string>{},
      py::arg("seed") = py::none(), py::arg("complete") = false,
      "Checks a config as `skillab validate` does (complete=True: as `skillab run` does, every "
      "plugin section required). Returns the plugin sections it lacks for a run.");
  m.def(
      "load_yaml",
      [](const std::filesystem::path& path) {
        return to_python(ConfigNode::load_file(path.string()));
      },
      py::arg("path"), "A YAML (or JSON) file as Python values, typed as compose() types them.");
  m.def(
      "parse_yaml",
      [](const std::string& text, const std::string& name) {
        return to_python(ConfigNode::parse(text, name));
      },
      py::arg("text"), py::arg("name") = "<text>", "YAML text as Python values.");
  m.def(
      "plugin_search_paths",
      [] {
        PluginLoader l;
        std::vector<std::string> out;
        for (const auto& p : l.search_paths()) out.push_back(p.string());
        return out;
      },
      "The directories plugins are searched in, in order.");
  m.def(
      "plugins",
      [] {
        PluginLoader l;
        l.scan();
        py::list out;
        for (const auto& f : l.found()) {
          py::dict d;
          d["kind"] = std::string(kind_name(f.kind));
          d["name"] = f.name;
          d["version"] = f.version;
          d["path"] = f.path.string();
          out.append(d);
        }
        return out;
      },
      "Every plugin found (kind, name, version, path), as `skillab plugins` lists them.");
}

}  // namespace skillab::python

PYBIND11_MODULE(_skillab, m) {
  using namespace skillab::python;
  m.doc() = "skillab's C++ core for Python (use the package `skillab`).";
  m.attr("__version__") = SKILLAB_VERSION;
  // Log like the command: to stderr, with its pattern.
  if (!spdlog::get("skillab")) {
    auto logger = spdlog::stderr_color_mt("skillab");
    spdlog::set_default_logger(logger);
    spdlog::set_pattern("[%H:%M:%S] [%^%l%$] %v");
  }
  m.def(
      "set_log_level",
      [](const std::string& level) {
        const auto l = spdlog::level::from_str(level);
        if (l == spdlog::level::off && level != "off")
          throw_usage("unknown log level '" + level +
                      "' (trace, debug, info, warn, error, critical, off)");
        spdlog::set_level(l);
      },
      py::arg("level"), "Sets the log level: trace, debug, info (the default), warn, error, off.");
  register_errors(m);
  bind_config(m);
  bind_plugins(m);
  bind_store(m);
  bind_world(m);
  bind_run(m);
}
