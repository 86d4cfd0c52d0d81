// Options a run can never make available (see option_reach.hpp).
#include "skillab/pipeline/option_reach.hpp"

namespace skillab::pipeline {

namespace {

std::string count(std::size_t n, const std::string& what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

// Where `key` of option `i` was set: the override that gave its value, else the key in its file;
// the option's `kind:` key when `key` is absent (the default applies).
SourceLoc key_where(const ConfigNode& root, std::size_t i, const char* key) {
  const ConfigNode* list = root.find("options");
  if (!list || !list->is_sequence() || i >= list->items().size()) return root.loc();
  const ConfigNode& item = list->items()[i];
  const ConfigNode* v = item.find(key);
  if (!v) return item.find("kind") ? item.key_loc("kind") : item.loc();
  return v->loc().override.empty() ? item.key_loc(key) : v->loc();
}

}  // namespace

void check_options_reachable(const ConfigNode& root, const PipelineSettings& settings,
                             std::size_t loaded_abstractions, std::size_t loaded_skills) {
  const int target = settings.curiosity.target_modules;
  const bool build = settings.skills.build;
  const std::string loaded_text =
      settings.load.paths.empty() ? "abstractions.load loads nothing" : "from abstractions.load";
  for (std::size_t i = 0; i < settings.options.size(); ++i) {
    const OptionSpec& o = settings.options[i];
    const std::string what = "options[" + std::to_string(i) + "] '" + o.name + "': ";
    if (o.skill > 0 && (!build || target > 0)) {
      const std::size_t most = loaded_skills + (build ? static_cast<std::size_t>(target) : 0);
      if (static_cast<std::size_t>(o.skill) > most)
        throw ConfigError(
            key_where(root, i, "skill"),
            what + "skill " + std::to_string(o.skill) + " can never exist: the run starts with " +
                count(loaded_skills, "skill") + " (" + loaded_text + ") and builds " +
                (build ? "at most " + count(static_cast<std::size_t>(target), "more") +
                             " (one per new module, curiosity.target_modules: " +
                             std::to_string(target) + ")"
                       : "none (skills.build: false)") +
                ", so the option would never join; " +
                (most > 0 ? "make it from skill " + std::to_string(most) + " or lower, " : "") +
                (build ? "raise curiosity.target_modules" : "set skills.build: true") +
                " or load a run with more skills");
    }
    if (o.after_modules > 0 && target > 0) {
      const std::size_t most = loaded_abstractions + static_cast<std::size_t>(target);
      if (static_cast<std::size_t>(o.after_modules) > most)
        throw ConfigError(key_where(root, i, "after_modules"),
                          what + "after_modules " + std::to_string(o.after_modules) +
                              " can never be reached: the run starts with " +
                              count(loaded_abstractions, "abstraction") + " (" + loaded_text +
                              ") and freezes at most " +
                              count(static_cast<std::size_t>(target), "more module") +
                              " (curiosity.target_modules: " + std::to_string(target) +
                              "), so the option would never join; set after_modules to " +
                              std::to_string(most) + " or lower or raise curiosity.target_modules");
    }
  }
}

std::vector<UnjoinedOption> unjoined_options(const std::vector<OptionSpec>& options,
                                             std::size_t modules, std::size_t skills) {
  std::vector<UnjoinedOption> out;
  for (const auto& o : options) {
    if (o.unbindable)
      out.push_back(
          {o.name, "it is made from skill " + std::to_string(o.skill) +
                       ", which earned no reward in its model (no cell to explore around)"});
    else if (o.skill > 0 && static_cast<std::size_t>(o.skill) > skills)
      out.push_back({o.name, "it is made from skill " + std::to_string(o.skill) +
                                 " and the run has " + count(skills, "skill")});
    else if (static_cast<std::size_t>(o.after_modules) > modules)
      out.push_back({o.name, "it waits for " +
                                 count(static_cast<std::size_t>(o.after_modules), "module") +
                                 " and the run has " + count(modules, "module")});
  }
  return out;
}

}  // namespace skillab::pipeline
