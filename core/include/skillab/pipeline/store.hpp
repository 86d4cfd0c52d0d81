// Saving and loading abstractions and skills.
//
// Layout of a saved abstraction (a directory):  abstraction.json  encoder.bin  clusterer.bin
// Layout of a saved skill (a directory):        skill.json        abstraction/ (the abstraction,
// whole). A run directory holds abstractions/abstraction_<id>/ and skills/skill_<id>/. The JSON
// files are written and read with json.hpp (nlohmann-json), so syntax errors carry line and
// column. Any number field holding NaN or an infinity (a value not measured or not defined)
// is written as null, JSON having neither, and null reads back as NaN.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "skillab/config.hpp"
#include "skillab/json.hpp"
#include "skillab/pipeline/pipeline_export.hpp"
#include "skillab/pipeline/skill.hpp"
#include "skillab/renderer.hpp"

namespace skillab::pipeline {

/// Eigen vector as a JSON array of numbers (NaN as null).
json json_vector(const Eigen::VectorXd& v);

/// What describes an abstraction besides its encoder and clusterer states.
struct AbstractionMeta {
  int id = 0;
  std::string option;  ///< the option whose stream it encoded
  std::string encoder_plugin;
  std::string clusterer_plugin;
  int input_dim = 0;
  int output_dim = 0;
  ImageSpec image;
  Quantizer quantizer;
  std::vector<Eigen::VectorXd> centers;
  std::int64_t samples_until_frozen = 0;  ///< curiosity samples of the run when it froze
  std::int64_t trained_samples = 0;       ///< samples it trained on
  std::int64_t iteration_frozen = 0;
  double smoothed_error = 0.0;
  std::string source;  ///< where it was loaded from (empty when learned in this run)
};

/// An abstraction read from disk (states verified against the hashes in its metadata).
struct StoredAbstraction {
  AbstractionMeta meta;
  std::filesystem::path dir;
  std::string encoder_state;
  std::string clusterer_state;
};

/// Writes an abstraction directory whole (each file atomically).
void save_abstraction(const std::filesystem::path& dir, const AbstractionMeta& meta,
                      const std::string& encoder_state, const std::string& clusterer_state);
/// Reads one abstraction directory. Throws ConfigError (located at `where`) when it is missing, a
/// file is unreadable, the metadata is malformed, or a state does not match its recorded hash.
StoredAbstraction read_abstraction(const std::filesystem::path& dir, const SourceLoc& where);

/// A skill read from disk.
struct StoredSkill {
  Skill skill;
  StoredAbstraction abstraction;
  std::filesystem::path dir;
};
void save_skill(const std::filesystem::path& dir, const Skill& skill, const AbstractionMeta& meta,
                const std::string& encoder_state, const std::string& clusterer_state);
StoredSkill read_skill(const std::filesystem::path& dir, const SourceLoc& where);

/// What `abstractions.load` found at a path: a run directory (its abstractions/ and skills/), a
/// directory of abstraction_* folders, one abstraction, or one skill. Throws ConfigError.
struct LoadedSet {
  std::vector<StoredAbstraction> abstractions;
  std::vector<StoredSkill> skills;
};
SKILLAB_PIPELINE_EXPORT LoadedSet load_path(const std::filesystem::path& path,
                                            const SourceLoc& where);

}  // namespace skillab::pipeline
