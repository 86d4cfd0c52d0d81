// `skillab apply CONFIG [overrides] --input X.npy --output Y.npy [--online] [--stages DIR]`: runs
// the config's encoder (and its clusterer, if it names one) over the rows of a 2-D NPY file, rows
// being time steps. With --stages, every stage's output of an encoder chain is written to DIR.
#include <filesystem>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "apply_rows.hpp"
#include "command.hpp"
#include "config_args.hpp"
#include "skillab/components.hpp"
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
  std::size_t cols = 0;
  auto read = [&] {
    try {
      skillab::NpyArray x = skillab::read_npy(a.input, {2});
      cols = x.shape[1];
      return x;
    } catch (const skillab::NpyError& e) {
      throw UsageError(e.what());
    }
  };
  const skillab::cli::ApplyOutput r = skillab::cli::apply_rows(
      comps, resolved.root, read, {a.input, a.config.config, a.online, !a.stages.empty()});

  skillab::write_npy(a.output, {r.rows, r.width}, r.out.data());
  if (!r.stage_out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.stages, ec);
    if (ec) throw UsageError("--stages: cannot create " + a.stages + ": " + ec.message());
    for (std::size_t s = 0; s < r.stage_out.size(); ++s) {
      const auto f = std::filesystem::path(a.stages) /
                     ("stage" + std::to_string(s + 1) + "_" + r.stage_names[s] + ".npy");
      skillab::write_npy(f.string(), {r.rows, r.stage_dim[s]}, r.stage_out[s].data());
      spdlog::info("stage {} ({}): {} outputs per row -> {}", s + 1, r.stage_names[s],
                   r.stage_dim[s], f.string());
    }
  }
  spdlog::info(
      "{}: {} rows x {} columns ({} output{}{}) -> {}", a.input, r.rows, cols, r.out_dim,
      r.out_dim == 1 ? "" : "s",
      r.clusterer ? (a.online ? " + winner, error, total error" : " + cluster, distance") : "",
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
