// The freezing decision and the active-option set (see curiosity_rules.hpp).
#include "skillab/pipeline/curiosity_rules.hpp"

#include <algorithm>

namespace skillab::pipeline {

// The freezing rule's settings (misfa.hpp) of the curiosity section.
static FreezeRule freeze_rule(const CuriositySettings& cs) {
  return FreezeRule{cs.delta,        cs.min_samples,   cs.min_share, cs.min_separation,
                    cs.min_contrast, cs.max_flip_rate, cs.levels};
}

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
                            bool stopping) {
  if (gated || stopping) {
    FreezeCheck c;
    c.reason = gated ? "the window was gated: the module did not train"
                     : "the target is reached: no further module is frozen";
    return c;
  }
  FreezeCheck fc = may_freeze(adaptive, freeze_rule(cs));
  if (!fc.ok || recent_option.empty()) return fc;
  const MainOption top = main_option(recent_option, options);
  if (top.share < cs.min_option_share) {
    fc.ok = false;
    fc.reason = "no option gave min_option_share of the recent outputs: a mix of streams";
    return fc;
  }
  if (recent_option.size() != adaptive.recent.size()) return fc;
  // The same two main levels must also be the two main levels of that option's own outputs, each
  // holding min_share of them: on a mix of a featureless stream (noise) and another, the slowest
  // feature is "which stream", whose two levels are the two streams (each visit lasts a whole
  // window, so it is slow).
  std::deque<Eigen::VectorXd> own;
  for (std::size_t t = 0; t < recent_option.size(); ++t)
    if (recent_option[t] == top.option) own.push_back(adaptive.recent[t]);
  FreezeCheck oc;
  if (cs.levels == LevelSource::Clusters) {
    oc = two_cluster_structure(*adaptive.clusterer, own);
  } else {
    Eigen::VectorXd low, high;
    feature_levels(adaptive, cs.levels, low, high);
    oc = level_structure(own, low, high);
  }
  if (!oc.ok || oc.low != fc.low || oc.high != fc.high ||
      std::min(oc.low_share, oc.high_share) < cs.min_share || oc.flip_rate > cs.max_flip_rate) {
    fc.ok = false;
    fc.reason =
        "the main option's own outputs do not show the same two levels: one level per "
        "stream, a stream-identity feature";
  }
  return fc;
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
