// Label matching and baselines.
#include "skillab/pipeline/evaluation.hpp"

#include <algorithm>

namespace skillab::pipeline {

LabelMatch match_label(const std::vector<EvalStep>& steps, int cells, double min_minority) {
  LabelMatch m;
  const double n = static_cast<double>(steps.size());
  double best_lift = -1e300;
  for (std::size_t l = 0; l < kLabelNames.size(); ++l) {
    LabelScore s;
    if (!steps.empty()) {
      std::int64_t agree = 0, ones = 0;
      const std::size_t nc = static_cast<std::size_t>(std::max(cells, 1));
      // Counts per cell (first nc entries) and per (cell, hand command) (2 nc entries).
      std::vector<std::int64_t> cell_true(nc, 0), cell_all(nc, 0), ch_true(2 * nc, 0),
          ch_all(2 * nc, 0);
      for (const auto& st : steps) {
        const bool v = st.labels[l];
        agree += (st.feature_state == 1) == v;
        ones += v;
        const std::size_t c =
            static_cast<std::size_t>(std::clamp(st.cell, 0, std::max(cells, 1) - 1));
        cell_true[c] += v;
        ++cell_all[c];
        const std::size_t ch = c + (st.hand_closed ? nc : 0);
        ch_true[ch] += v;
        ++ch_all[ch];
      }
      const double a = static_cast<double>(agree) / n;
      s.agreement = std::max(a, 1.0 - a);
      s.inverted = a < 0.5;
      const double p = static_cast<double>(ones) / n;
      s.chance = std::max(p, 1.0 - p);
      s.minority = 1.0 - s.chance;
      std::int64_t pose = 0;
      for (std::size_t c = 0; c < cell_all.size(); ++c)
        pose += std::max(cell_true[c], cell_all[c] - cell_true[c]);
      s.pose_only = static_cast<double>(pose) / n;
      std::int64_t pose_hand = 0;
      for (std::size_t c = 0; c < ch_all.size(); ++c)
        pose_hand += std::max(ch_true[c], ch_all[c] - ch_true[c]);
      s.pose_hand = static_cast<double>(pose_hand) / n;
    }
    m.all.push_back(s);
    if (steps.empty() || s.minority < min_minority || s.minority <= 0.0) continue;
    const double lift = (s.agreement - s.chance) / (1.0 - s.chance);
    if (lift > best_lift) {
      best_lift = lift;
      m.label = static_cast<int>(l);
      m.score = s;
    }
  }
  return m;
}

}  // namespace skillab::pipeline
