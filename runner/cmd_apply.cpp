// `skillab apply CONFIG [overrides] --input X.npy --output Y.npy [--online] [--stages DIR]`: runs
// the config's encoder (and its clusterer, if it names one) over the rows of a 2-D NPY file, rows
// being time steps. With --stages, every stage's output of an encoder chain is written to DIR.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "command.hpp"
#include "config_args.hpp"
#include "skillab/clusterer.hpp"
#include "skillab/components.hpp"
#include "skillab/encoder.hpp"
#include "skillab/encoder_chain.hpp"
#include "skillab/npy.hpp"

namespace {

using skillab::cli::UsageError;

struct ApplyArgs {
  skillab::cli::ConfigArgs config;
  std::string input;
  std::string output;
  bool online = false;
  std::string stages;  // directory for each chain stage's output; empty: none
};

int apply(const ApplyArgs& a) {
  const auto resolved = a.config.resolve();
  skillab::Components comps(resolved.root, skillab::config_seed(resolved.root),
                            std::filesystem::temp_directory_path() / "skillab-cache");
  const bool has_encoder = comps.has(skillab::PluginKind::Encoder);
  const bool has_clusterer = comps.has(skillab::PluginKind::Clusterer);
  if (!has_encoder && !has_clusterer)
    throw UsageError(a.config.config + " names neither an encoder nor a clusterer");
  std::shared_ptr<skillab::Encoder> encoder;
  std::shared_ptr<skillab::Clusterer> clusterer;
  if (has_encoder) encoder = comps.make<skillab::Encoder>("apply");
  if (has_clusterer) clusterer = comps.make<skillab::Clusterer>("apply");

  skillab::NpyArray x;
  try {
    x = skillab::read_npy(a.input, {2});
  } catch (const skillab::NpyError& e) {
    throw UsageError(e.what());
  }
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
      const skillab::ConfigNode* n = resolved.root.at_path("encoder.output_dim");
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

  // --stages: each stage's output per row (as during training with --online, else the final pass).
  // A plain encoder is a chain of one.
  auto* chain = dynamic_cast<skillab::EncoderChain*>(encoder.get());
  std::vector<std::vector<double>> stage_out;
  std::vector<std::size_t> stage_dim;
  std::vector<Eigen::VectorXd> outs;
  if (!a.stages.empty()) {
    if (!encoder) throw UsageError("--stages needs an encoder in " + a.config.config);
    if (chain)
      for (std::size_t s = 0; s < chain->size(); ++s)
        stage_dim.push_back(static_cast<std::size_t>(chain->stage(s).encoder->output_dim()));
    else
      stage_dim.push_back(static_cast<std::size_t>(out_dim));
    for (std::size_t d : stage_dim) stage_out.emplace_back(rows * d);
  }
  auto put_stages = [&](std::size_t i, const Eigen::VectorXd& y) {
    if (stage_out.empty()) return;
    for (std::size_t s = 0; s < stage_out.size(); ++s) {
      const Eigen::VectorXd& v = chain ? outs[s] : y;
      std::copy(v.data(), v.data() + v.size(), stage_out[s].data() + i * stage_dim[s]);
    }
  };
  auto train = [&](std::size_t i) {
    if (chain && !stage_out.empty()) return chain->update_stages(row_f(i), i > 0, outs);
    return encoder->update(row_f(i), i > 0);
  };
  auto apply_row = [&](std::size_t i) {
    if (chain && !stage_out.empty()) return chain->encode_stages(row_f(i), outs);
    return encoder->encode(row_f(i));
  };

  const std::size_t extra = clusterer ? (a.online ? 3 : 2) : 0;
  const std::size_t width = static_cast<std::size_t>(out_dim) + extra;
  std::vector<double> out(rows * width);
  auto put = [&](std::size_t i, const Eigen::VectorXd& y, std::initializer_list<double> more) {
    double* dst = out.data() + i * width;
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
      const skillab::ClusterStep s = clusterer->update(y);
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

  skillab::write_npy(a.output, {rows, width}, out.data());
  if (!stage_out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.stages, ec);
    if (ec) throw UsageError("--stages: cannot create " + a.stages + ": " + ec.message());
    for (std::size_t s = 0; s < stage_out.size(); ++s) {
      const std::string plugin =
          chain ? chain->stage(s).name : comps.plugin_name(skillab::PluginKind::Encoder);
      const auto f = std::filesystem::path(a.stages) /
                     ("stage" + std::to_string(s + 1) + "_" + plugin + ".npy");
      skillab::write_npy(f.string(), {rows, stage_dim[s]}, stage_out[s].data());
      spdlog::info("stage {} ({}): {} outputs per row -> {}", s + 1, plugin, stage_dim[s],
                   f.string());
    }
  }
  spdlog::info(
      "{}: {} rows x {} columns ({} output{}{}) -> {}", a.input, rows, cols, out_dim,
      out_dim == 1 ? "" : "s",
      clusterer ? (a.online ? " + winner, error, total error" : " + cluster, distance") : "",
      a.output);
  return 0;
}

skillab::cli::Command reg("apply", 40, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub = app.add_subcommand(
      "apply",
      "Run the config's encoder (and clusterer, if named) over the rows of a 2-D float32/float64 "
      "NPY file (rows = time): train online, then write the final abstraction's output for every "
      "row. Output columns: the encoder's J outputs (the input itself without an encoder), then "
      "with "
      "a clusterer the nearest cluster's index and its distance. With --online: each row's output "
      "as it was during training, then the winner, its error and the total error. Bad input exits "
      "2 naming the file and row");
  auto args = std::make_shared<ApplyArgs>();
  args->config.add_to(sub);
  sub->add_option("--input", args->input, "Input NPY file, shape (rows, dims)")->required();
  sub->add_option("--output", args->output, "Output NPY file (float64)")->required();
  sub->add_flag(
      "--online", args->online,
      "Write the outputs as they were during training, with the clusterer's winner, error "
      "and total error per row");
  sub->add_option("--stages", args->stages,
                  "Also write each encoder stage's output to DIR/stage<i>_<name>.npy (a chain's "
                  "stages in order; a plain encoder is one stage); rows as in --output");
  return [args] { return apply(*args); };
});

}  // namespace
