// The freezing decision and the active-option set (see curiosity_rules.hpp).
#include "skillab/pipeline/curiosity_rules.hpp"

#include <algorithm>

namespace skillab::pipeline {

MainOption main_option(const std::deque<int>& recent_option, std::size_t options) {
  MainOption m;
  if (options == 0) return m;
  std::vector<std::int64_t> cnt(options, 0);
  for (int o : recent_option) ++cnt[static_cast<std::size_t>(o)];
  const auto top = std::max_element(cnt.begin(), cnt.end());  // the first of equal counts
  m.option = static_cast<int>(top - cnt.begin());
  if (!recent_option.empty())
    m.share = static_cast<double>(*top) / static_cast<double>(recent_option.size());
  return m;
}

FreezeCheck freeze_decision(const Module& adaptive, const std::deque<int>& recent_option,
                            std::size_t options, const CuriositySettings& cs, bool gated,
                            bool stopping, const InformationProbe& information) {
  FreezeCheck c;
  auto no = [&c](const char* reason) {
    c.ok = false;
    c.reason = reason;
    return c;
  };
  // No decision is taken on a window the module did not train on, nor while the run counts down
  // its extra iterations after reaching its target.
  if (gated) return no("the window was gated: the module did not train");
  if (stopping) return no("the target is reached: no further module is frozen");

  // The paper's rule: the module's smoothed estimation error is below δ.
  if (!adaptive.smoothed_started || !(adaptive.smoothed_error < cs.delta))
    return no("smoothed error not below delta");

  // The guards, each for a way the error alone misleads.
  // 1. A young module's error is low before it has learned anything: it must have trained on
  //    min_samples samples.
  if (adaptive.trained < cs.min_samples) return no("fewer than min_samples trained samples");
  // 2. A module whose output is constant has a low error and encodes nothing: its recent outputs
  //    must show two levels (the clusterer's two main centres, or the best two-group split).
  Eigen::VectorXd low, high;
  const FreezeCheck levels = feature_levels(adaptive, cs.levels, low, high);
  if (!levels.ok) return levels;
  c = levels;
  c.ok = false;
  // 3. Each level must hold min_share of the recent outputs: a rare excursion is not a state.
  if (std::min(c.low_share, c.high_share) < cs.min_share)
    return no("the second cluster holds too few recent outputs");
  // 4. The levels must lie apart in feature units: two ends of one blob are not two states.
  if (c.separation < cs.min_separation) return no("the two main cluster centres are too close");
  // 5. A slow feature stays at a level: one that switches on more than max_flip_rate of the steps
  //    follows something fast (an image detail, the noise).
  if (c.flip_rate > cs.max_flip_rate)
    return no("the output switches between the two clusters too often to be a slow feature");
  // 6. The levels must lie apart against the outputs' spread around them (min_contrast).
  if (c.contrast < cs.min_contrast)
    return no("the two main clusters are not separated well enough for their spread");
  // 7. On a mix of streams the slowest feature can be "which stream" (each visit lasts a whole
  //    window, so it is slow): min_option_share of the recent outputs must come from one option,
  //    and, once every recent output has its option, that option's own outputs must show the same
  //    two levels.
  if (!recent_option.empty()) {
    const MainOption top = main_option(recent_option, options);
    if (top.share < cs.min_option_share)
      return no("no option gave min_option_share of the recent outputs: a mix of streams");
    if (recent_option.size() == adaptive.recent.size()) {
      std::deque<Eigen::VectorXd> own;
      for (std::size_t t = 0; t < recent_option.size(); ++t)
        if (recent_option[t] == top.option) own.push_back(adaptive.recent[t]);
      const FreezeCheck oc = cs.levels == LevelSource::Clusters
                                 ? two_cluster_structure(*adaptive.clusterer, own)
                                 : level_structure(own, low, high);
      if (!oc.ok || oc.low != levels.low || oc.high != levels.high ||
          std::min(oc.low_share, oc.high_share) < cs.min_share || oc.flip_rate > cs.max_flip_rate)
        return no(
            "the main option's own outputs do not show the same two levels: one level per "
            "stream, a stream-identity feature");
    }
  }
  // 8. Last, as it costs fresh steps of the option: the feature must add information to what the
  //    robot knows (its own cell and hand command; self_information). A feature of the robot's
  //    own state passes every test above; it is refused, and the candidate is replaced.
  if (information && cs.min_information > 0.0) {
    c.information = information();
    if (c.information < cs.min_information) {
      c.refuse = true;
      return no("the feature adds too little information to what the robot knows");
    }
  }
  c.ok = true;
  c.reason.clear();
  return c;
}

bool option_assigned(int option, const std::vector<int>& frozen_options, bool assign_options) {
  return assign_options &&
         std::find(frozen_options.begin(), frozen_options.end(), option) != frozen_options.end();
}

std::vector<int> wanted_options(const std::vector<OptionSpec>& options,
                                const std::vector<int>& frozen_options, bool assign_options,
                                std::size_t skills) {
  std::vector<int> w;
  for (std::size_t i = 0; i < options.size(); ++i)
    if (options[i].after_modules <= static_cast<int>(frozen_options.size()) &&
        static_cast<std::size_t>(options[i].skill) <= skills && options[i].bound &&
        !option_assigned(static_cast<int>(i), frozen_options, assign_options))
      w.push_back(static_cast<int>(i));
  return w;
}

ActiveChange change_active_options(const std::vector<int>& active, const std::vector<int>& wanted) {
  auto has = [](const std::vector<int>& v, int i) {
    return std::find(v.begin(), v.end(), i) != v.end();
  };
  ActiveChange c;
  for (int i : wanted)
    if (!has(active, i)) c.joined.push_back(i);
  for (int i : active)
    if (!has(wanted, i)) c.left.push_back(i);
  if (c.restart()) {
    c.active = wanted;
  } else {
    c.active = active;
    c.active.insert(c.active.end(), c.joined.begin(), c.joined.end());
  }
  return c;
}

}  // namespace skillab::pipeline
