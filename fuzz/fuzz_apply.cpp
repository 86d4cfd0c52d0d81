// Fuzz target: `skillab apply`'s input, the NPY file of rows (runner/apply_rows.cpp: the checks of
// its shape and values, then the encoder and clusterer trained and applied on its rows). Input: a
// first line of words, each a group file ("encoder/incsfa", "clusterer/roc"; fuzz_plugins.hpp) or
// a flag ("online", "stages"), then the NPY file's bytes. Bad input must be an exception with a
// message, never a crash, a hang or a huge allocation.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <sstream>
#include <string>
#include <string_view>

#include "apply_rows.hpp"
#include "fuzz_plugins.hpp"
#include "fuzz_support.hpp"
#include "skillab/npy.hpp"

extern "C" int FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  namespace fz = skillab::fuzz;
  const std::string all(reinterpret_cast<const char*>(data), size);
  const std::size_t eol = all.find('\n');
  if (eol == std::string::npos) return 0;
  std::string encoder, clusterer;
  skillab::cli::ApplyOptions opts;
  std::istringstream words(all.substr(0, eol));
  for (std::string w; words >> w;) {
    if (w == "online") opts.online = true;
    if (w == "stages") opts.stages = true;
    if (fz::known_group(w)) (w.rfind("encoder/", 0) == 0 ? encoder : clusterer) = w;
  }
  const auto file = fz::scratch_dir() / "input.npy";
  fz::write_file(file, all.substr(eol + 1));
  opts.input = file.string();
  opts.config = "fuzz.yaml";
  skillab::Components& comps = fz::components_for(encoder + " " + clusterer, {encoder, clusterer});
  try {
    (void)skillab::cli::apply_rows(
        comps, comps.root(), [&] { return skillab::read_npy(file, {2}); }, opts);
  } catch (const std::exception& e) {
    fz::refused(e);
  }
  return 0;
}
