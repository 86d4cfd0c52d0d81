// Fuzz target: the YAML config reader and the composition `skillab run` / `validate` do on a
// config file: ConfigNode::parse on the text, then resolve_config (group files, `when:`,
// command-line overrides) and the pipeline's typed settings (read_settings) on the file written
// into a scratch directory. No plugin is loaded. Input: YAML text, optionally "\n@@\n" and one
// override per line. Every bad input must be a ConfigError (or another std::exception with a
// message), never a crash.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "skillab/compose.hpp"
#include "skillab/config.hpp"
#include "skillab/pipeline/settings.hpp"

extern "C" int FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::string> parts = skillab::fuzz::split_parts(data, size);
  const std::string& yaml = parts[0];
  std::vector<std::string> overrides;
  if (parts.size() > 1) overrides = skillab::fuzz::split_lines(parts[1]);

  try {
    const skillab::ConfigNode root = skillab::ConfigNode::parse(yaml, "fuzz.yaml");
    (void)root.to_yaml();
  } catch (const skillab::ConfigError&) {
  }
  for (const auto& o : overrides) {
    try {
      (void)skillab::parse_override(o);
    } catch (const skillab::ConfigError&) {
    }
  }

  // Group files come from the source tree's configs/ (the config search path), as for any
  // experiment file outside it.
  const auto file = skillab::fuzz::scratch_dir() / "config" / "experiment" / "fuzz.yaml";
  skillab::fuzz::write_file(file, yaml);
  try {
    const skillab::ResolvedConfig rc = skillab::resolve_config(file, overrides);
    (void)rc.root.to_yaml();
    (void)skillab::pipeline::read_settings(rc.root);
  } catch (const std::exception&) {
  }
  return 0;
}
