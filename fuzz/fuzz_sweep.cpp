// Fuzz target: the sweep spec reader and the Hydra-style grid expansion of `skillab sweep`:
// spec_from_args on a YAML spec written to a scratch directory (its `base:` resolves against a
// link to the source tree's configs/experiment/), with command-line arguments such as
// `a=1,2 'seed=range(0,10)'`, then the expansion into jobs (make_sweep) and the manifest round
// trip. Input: the spec, optionally "\n@@\n" and one argument per line. Every bad spec must be a
// ConfigError (or another std::exception with a message), never a crash, hang or huge allocation.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "skillab/sweep/spec.hpp"

#ifndef FUZZ_CONFIG_DIR
#error "FUZZ_CONFIG_DIR (the source tree's configs/) must be defined"
#endif

extern "C" int FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  namespace fz = skillab::fuzz;
  namespace sw = skillab::sweep;
  const std::vector<std::string> parts = fz::split_parts(data, size);
  std::vector<std::string> args;
  if (parts.size() > 1) args = fz::split_lines(parts[1]);

  const fs::path root = fz::scratch_dir() / "sweep";
  fs::create_directories(root);
  std::error_code ec;
  if (!fs::exists(root / "experiment", ec))
    fs::create_directory_symlink(fs::path(FUZZ_CONFIG_DIR) / "experiment", root / "experiment");
  const fs::path spec_file = root / "sweeps" / "fuzz.yaml";
  fz::write_file(spec_file, parts[0]);

  for (const auto& a : args) {
    bool is_sweep = false;
    const auto eq = a.find('=');
    try {
      if (eq != std::string::npos) (void)sw::sweep_values(a.substr(eq + 1), a, &is_sweep);
    } catch (const std::exception&) {
    }
  }
  try {
    const sw::SweepSpec spec = sw::spec_from_args(spec_file, args);
    const sw::Sweep sweep = sw::make_sweep(spec, root / "out", "/bin/true");
    (void)sw::describe(sweep);
    (void)sw::Sweep::from_json(sweep.to_json(), sweep.root);
  } catch (const std::exception&) {
  }
  return 0;
}
