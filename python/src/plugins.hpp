// Encoder, clusterer and learner plugins as Python objects (used by plugins.cpp and store.cpp).
#pragma once

#include <memory>
#include <string>

#include "common.hpp"
#include "skillab/clusterer.hpp"
#include "skillab/encoder.hpp"
#include "skillab/learner.hpp"

namespace skillab::python {

/// An encoder plugin: update / train / encode on numpy arrays (float32 C-contiguous rows are used
/// in place; anything else is converted once).
class PyEncoder {
 public:
  PyEncoder(std::shared_ptr<Encoder> encoder, std::string plugin, bool initialized = false);

  /// One online step on a 1-D sample; `continues` defaults to "follows the previous update".
  py::array_t<double> update(py::handle x, std::optional<bool> continues);
  /// One update per row of a 2-D array (one stream: the first row continues the previous update
  /// only with `continues`); returns each row's output during training, (rows, J).
  py::array_t<double> train(py::handle x, bool continues);
  /// The current abstraction applied without learning: 1-D → (J,), 2-D → (rows, J).
  py::array_t<double> encode(py::handle x) const;

  int input_dim() const { return initialized_ ? encoder_->input_dim() : 0; }
  int output_dim() const { return encoder_->output_dim(); }
  double progress() const { return encoder_->progress(); }
  const std::string& plugin() const { return plugin_; }
  py::bytes save() const;
  void load(const py::bytes& state);
  Encoder& encoder() const { return *encoder_; }

 private:
  void ensure(int dim);
  /// Throws UsageError unless samples of `dim` values fit the encoder.
  void check_dim(Eigen::Index dim) const;
  std::shared_ptr<Encoder> encoder_;
  std::string plugin_;
  bool initialized_ = false;
  bool started_ = false;
};

/// A clusterer plugin.
class PyClusterer {
 public:
  PyClusterer(std::shared_ptr<Clusterer> clusterer, std::string plugin, int dim = 0);
  py::tuple update(py::handle y);
  py::array_t<double> train(py::handle y);
  py::object assign(py::handle y) const;
  py::object distance(py::handle y) const;
  py::array_t<double> centers() const;
  double total_error() const { return clusterer_->total_error(); }
  const std::string& plugin() const { return plugin_; }
  int dim() const { return dim_; }
  py::bytes save() const;
  void load(const py::bytes& state, int dim);
  Clusterer& clusterer() const { return *clusterer_; }

 private:
  void ensure(int dim);
  std::shared_ptr<Clusterer> clusterer_;
  std::string plugin_;
  int dim_ = 0;
};

/// A states x actions matrix as a new row-major array.
py::array_t<double> matrix_to_array(const Eigen::MatrixXd& m);

}  // namespace skillab::python
