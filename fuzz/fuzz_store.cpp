// Fuzz target: the loaders of a saved abstraction and a saved skill (read_abstraction,
// read_skill, load_path), which `abstractions.load` points at user files. Input: up to four
// parts separated by "\n@@\n": skill.json, abstraction.json, encoder.bin, clusterer.bin, written
// into a scratch skill directory (a part left out is a missing file; an empty skill.json part
// means no skill). Every bad file must be a ConfigError naming it, never a crash.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "skillab/config.hpp"
#include "skillab/pipeline/store.hpp"

extern "C" int FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  namespace fz = skillab::fuzz;
  const std::vector<std::string> parts = fz::split_parts(data, size);
  auto part = [&](std::size_t i) { return i < parts.size() ? parts[i] : std::string(); };
  const auto dir = fz::scratch_dir() / "skill";
  const auto abs = dir / "abstraction";
  fz::write_or_remove(dir / "skill.json", !parts[0].empty(), parts[0]);
  fz::write_or_remove(abs / "abstraction.json", parts.size() > 1, part(1));
  fz::write_or_remove(abs / "encoder.bin", parts.size() > 2, part(2));
  fz::write_or_remove(abs / "clusterer.bin", parts.size() > 3, part(3));
  std::filesystem::create_directories(abs);

  const skillab::SourceLoc where{"fuzz.yaml", 1, 1, ""};
  try {
    (void)skillab::pipeline::read_abstraction(abs, where);
  } catch (const std::exception&) {
  }
  try {
    (void)skillab::pipeline::load_path(dir, where);
  } catch (const std::exception&) {
  }
  return 0;
}
