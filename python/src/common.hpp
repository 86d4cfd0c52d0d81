// Shared pieces of the Python module `skillab._skillab`: config conversion between ConfigNode and
// Python objects, the exception types, array helpers, and the binding functions of each file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <Eigen/Core>

#include "skillab/compose.hpp"
#include "skillab/config.hpp"
#include "skillab/plugin.hpp"

namespace skillab::python {

namespace py = pybind11;

/// A ConfigNode as plain Python: maps → dict, sequences → list, scalars → bool, int, float, None
/// or str (quoted scalars are always str), the way a YAML 1.2 reader types them.
py::object to_python(const ConfigNode& node);

/// A Python value as a ConfigNode: dict (string keys), list / tuple / 1-D array, bool, int, float,
/// str (a string stays a string, even "3"), None. Every node gets `loc`. Throws ConfigError at
/// `loc` for anything else.
ConfigNode from_python(py::handle value, const SourceLoc& loc);

/// A plugin section given from Python: None (all defaults), a dict, or YAML text. `what` names it
/// in messages and locations ("skillab.encoder('incsfa')").
ConfigNode section_from_python(py::handle value, const std::string& what);

/// Resolves a config file with overrides (and a seed, which wins over a seed= override), as
/// `skillab run CONFIG overrides --seed N` does.
ResolvedConfig resolve(const std::filesystem::path& config,
                       const std::vector<std::string>& overrides, std::optional<std::int64_t> seed);

/// A float32 view of a 1-D or 2-D array: the array itself when it is float32 and C-contiguous (no
/// copy), else a converted copy (as the command converts NPY rows: static_cast<float>).
py::array_t<float, py::array::c_style> as_float32(py::handle a);

/// A vector as a new 1-D float64 array.
py::array_t<double> to_array(const Eigen::VectorXd& v);

/// Registers skillab.Error, ConfigError, PluginError, UsageError and their translation from C++.
void register_errors(py::module_& m);
/// A Python skillab.UsageError (bad arguments to a binding, like the command's exit 2).
[[noreturn]] void throw_usage(const std::string& message);

void bind_config(py::module_& m);
void bind_plugins(py::module_& m);
void bind_world(py::module_& m);
void bind_store(py::module_& m);
void bind_run(py::module_& m);

}  // namespace skillab::python
