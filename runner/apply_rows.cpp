// The computation of `skillab apply` (apply_rows.hpp).
#include "apply_rows.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <memory>
#include <stdexcept>

#include "skillab/clusterer.hpp"
#include "skillab/encoder.hpp"
#include "skillab/encoder_chain.hpp"
#include "usage_error.hpp"

namespace skillab::cli {

ApplyOutput apply_rows(Components& comps, const ConfigNode& root,
                       const std::function<NpyArray()>& read, const ApplyOptions& a) {
  const bool has_encoder = comps.has(PluginKind::Encoder);
  const bool has_clusterer = comps.has(PluginKind::Clusterer);
  if (!has_encoder && !has_clusterer)
    throw UsageError(a.config + " names neither an encoder nor a clusterer");
  std::shared_ptr<Encoder> encoder;
  std::shared_ptr<Clusterer> clusterer;
  if (has_encoder) encoder = comps.make<Encoder>("apply");
  if (has_clusterer) clusterer = comps.make<Clusterer>("apply");

  const NpyArray x = read();
  if (x.shape.size() != 2) throw UsageError(a.input + ": expected a 2-D array");
  const std::size_t rows = x.rows(), cols = x.shape[1];
  if (rows == 0 || cols == 0)
    throw UsageError(a.input + ": the array is empty (shape " + std::to_string(rows) + " x " +
                     std::to_string(cols) + ")");
  if (cols > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw UsageError(a.input + ": too many columns");
  // The encoder takes float32 rows: values beyond its range are input errors.
  const double fmax = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < x.data.size(); ++i)
    if (std::abs(x.data[i]) > fmax && has_encoder)
      throw UsageError(a.input + ": row " + std::to_string(i / cols) + ", column " +
                       std::to_string(i % cols) + " (counting from 0): value " +
                       std::to_string(x.data[i]) + " does not fit in float32");

  int out_dim = static_cast<int>(cols);
  if (encoder) {
    try {
      encoder->initialize(static_cast<int>(cols));
    } catch (const std::invalid_argument& e) {
      throw UsageError(a.input + ": rows of " + std::to_string(cols) +
                       " values are not accepted by the encoder: " + e.what());
    }
    out_dim = encoder->output_dim();
    // Slow features are directions in the input space: there are at most as many as the input has
    // columns, and an encoder asked for more repeats features.
    if (out_dim > static_cast<int>(cols)) {
      const ConfigNode* n = root.at_path("encoder.output_dim");
      throw UsageError("encoder.output_dim is " + std::to_string(out_dim) +
                       (n ? " (" + n->loc().describe() + ")" : std::string()) + ", more than the " +
                       std::to_string(cols) + " columns of " + a.input +
                       ": an encoder finds at most as many features as its input has columns; "
                       "set encoder.output_dim=" +
                       std::to_string(cols) + " or less");
    }
  }
  if (clusterer) clusterer->initialize(out_dim);

  auto row_f = [&](std::size_t i) {
    Eigen::VectorXf v(static_cast<Eigen::Index>(cols));
    for (std::size_t j = 0; j < cols; ++j)
      v(static_cast<Eigen::Index>(j)) = static_cast<float>(x.data[i * cols + j]);
    return v;
  };
  auto row_d = [&](std::size_t i) {
    return Eigen::Map<const Eigen::VectorXd>(x.data.data() + i * cols,
                                             static_cast<Eigen::Index>(cols))
        .eval();
  };
  auto check_output = [&](const Eigen::VectorXd& y, std::size_t i) {
    if (y.size() != out_dim)
      throw std::runtime_error("the encoder returned " + std::to_string(y.size()) +
                               " values for row " + std::to_string(i) + ", expected " +
                               std::to_string(out_dim));
    if (!y.allFinite())
      throw std::runtime_error("the encoder produced a NaN or infinite output at row " +
                               std::to_string(i) + " of " + a.input);
  };

  ApplyOutput r;
  r.rows = rows;
  r.out_dim = out_dim;
  r.clusterer = clusterer != nullptr;
  // Stages: each stage's output per row (as during training when online, else the final pass).
  // A plain encoder is a chain of one.
  auto* chain = dynamic_cast<EncoderChain*>(encoder.get());
  std::vector<Eigen::VectorXd> outs;
  if (a.stages) {
    if (!encoder) throw UsageError("--stages needs an encoder in " + a.config);
    if (chain) {
      for (std::size_t s = 0; s < chain->size(); ++s) {
        r.stage_names.push_back(chain->stage(s).name);
        r.stage_dim.push_back(static_cast<std::size_t>(chain->stage(s).encoder->output_dim()));
      }
    } else {
      r.stage_names.push_back(comps.plugin_name(PluginKind::Encoder));
      r.stage_dim.push_back(static_cast<std::size_t>(out_dim));
    }
    for (std::size_t d : r.stage_dim) r.stage_out.emplace_back(rows * d);
  }
  auto put_stages = [&](std::size_t i, const Eigen::VectorXd& y) {
    for (std::size_t s = 0; s < r.stage_out.size(); ++s) {
      const Eigen::VectorXd& v = chain ? outs[s] : y;
      std::copy(v.data(), v.data() + v.size(), r.stage_out[s].data() + i * r.stage_dim[s]);
    }
  };
  auto train = [&](std::size_t i) {
    if (chain && a.stages) return chain->update_stages(row_f(i), i > 0, outs);
    return encoder->update(row_f(i), i > 0);
  };
  auto apply_row = [&](std::size_t i) {
    if (chain && a.stages) return chain->encode_stages(row_f(i), outs);
    return encoder->encode(row_f(i));
  };

  const std::size_t extra = clusterer ? (a.online ? 3 : 2) : 0;
  r.width = static_cast<std::size_t>(out_dim) + extra;
  r.out.resize(rows * r.width);
  auto put = [&](std::size_t i, const Eigen::VectorXd& y, std::initializer_list<double> more) {
    double* dst = r.out.data() + i * r.width;
    for (Eigen::Index j = 0; j < y.size(); ++j) dst[j] = y(j);
    std::size_t k = static_cast<std::size_t>(y.size());
    for (double m : more) dst[k++] = m;
  };

  // Training pass: online, one update per row.
  for (std::size_t i = 0; i < rows; ++i) {
    Eigen::VectorXd y = encoder ? train(i) : row_d(i);
    check_output(y, i);
    if (a.online) put_stages(i, y);
    if (clusterer) {
      const ClusterStep s = clusterer->update(y);
      if (a.online) put(i, y, {static_cast<double>(s.winner), s.error, s.total_error});
    } else if (a.online) {
      put(i, y, {});
    }
  }
  // Final pass: the learned abstraction applied to every row, without learning.
  if (!a.online)
    for (std::size_t i = 0; i < rows; ++i) {
      Eigen::VectorXd y = encoder ? apply_row(i) : row_d(i);
      check_output(y, i);
      put_stages(i, y);
      if (clusterer)
        put(i, y, {static_cast<double>(clusterer->assign(y)), clusterer->distance(y)});
      else
        put(i, y, {});
    }
  return r;
}

}  // namespace skillab::cli
