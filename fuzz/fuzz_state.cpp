// Fuzz target: the plugins' state readers, Encoder::load and Clusterer::load, which read a saved
// abstraction's encoder.bin and clusterer.bin (a user file, through `abstractions.load`). Input:
// a first line naming the group file whose plugin reads the state ("encoder/incsfa", ...,
// "encoder/histogram_incsfa" for an encoder chain, "clusterer/roc"; fuzz_plugins.hpp), then the
// state's bytes. A state the reader accepts must work: it is saved and loaded again, and the
// restored plugin is used once. A bad state must be an exception with a message, never a crash,
// a hang or an allocation its bytes cannot fill.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "fuzz_plugins.hpp"
#include "fuzz_support.hpp"
#include "skillab/clusterer.hpp"
#include "skillab/encoder.hpp"

namespace {

// The largest input a restored encoder is run on (a state's size bounds it anyway).
constexpr int kMaxExercisedDim = 1 << 16;

template <class Plugin>
void check_round_trip(skillab::Components& comps, const Plugin& loaded) {
  std::ostringstream out(std::ios::binary);
  loaded.save(out);
  auto again = comps.make<Plugin>("again");
  std::istringstream in(out.str(), std::ios::binary);
  // A state it accepted and wrote again must load: anything else is a bug in save or load.
  try {
    again->load(in);
  } catch (const std::exception&) {
    __builtin_trap();
  }
}

void exercise(skillab::Components& comps, skillab::Encoder& e) {
  check_round_trip(comps, e);
  const int in = e.input_dim();
  if (in < 1 || in > kMaxExercisedDim) return;
  const Eigen::VectorXf x = Eigen::VectorXf::LinSpaced(in, 0.0f, 1.0f);
  try {
    (void)e.encode(x);
    (void)e.update(x, true);
    (void)e.update(x, true);
    (void)e.progress();
  } catch (const std::exception&) {
  }
}

void exercise(skillab::Components& comps, skillab::Clusterer& c) {
  check_round_trip(comps, c);
  const auto centres = c.centers();
  if (centres.empty()) return;
  const Eigen::VectorXd y = Eigen::VectorXd::Constant(centres.front().size(), 0.25);
  try {
    (void)c.assign(y);
    (void)c.distance(y);
    (void)c.update(y);
    (void)c.total_error();
  } catch (const std::exception&) {
  }
}

template <class Plugin>
void load_and_use(skillab::Components& comps, const std::string& state) {
  auto p = comps.make<Plugin>("fuzz");
  std::istringstream in(state, std::ios::binary);
  try {
    p->load(in);
  } catch (const std::exception& e) {
    skillab::fuzz::refused(e);
    return;  // refused, with a message: what a bad state must give
  }
  exercise(comps, *p);
}

}  // namespace

extern "C" int FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  const std::size_t eol = all.find('\n');
  if (eol == std::string::npos) return 0;
  const std::string group = all.substr(0, eol);
  if (!skillab::fuzz::known_group(group)) return 0;
  const std::string state = all.substr(eol + 1);
  skillab::Components& comps = skillab::fuzz::components_for(group, {group});
  if (group.rfind("encoder/", 0) == 0)
    load_and_use<skillab::Encoder>(comps, state);
  else
    load_and_use<skillab::Clusterer>(comps, state);
  return 0;
}
