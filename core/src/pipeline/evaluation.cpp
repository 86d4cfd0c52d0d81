// Label matching and baselines.
#include "skillab/pipeline/evaluation.hpp"

#include <algorithm>
#include <map>
#include <utility>

namespace skillab::pipeline {

bool LabelExpr::value(const std::array<bool, kLabelNames.size()>& labels) const {
  if (a < 0) return false;
  const bool va = labels[static_cast<std::size_t>(a)];
  if (op == Op::One || b < 0) return va;
  const bool vb = labels[static_cast<std::size_t>(b)];
  return op == Op::Or ? (va || vb) : (va && vb);
}

bool LabelExpr::value(const GroundTruth& gt) const {
  std::array<bool, kLabelNames.size()> labels{};
  for (std::size_t l = 0; l < labels.size(); ++l) labels[l] = label_value(gt, l);
  return value(labels);
}

std::string LabelExpr::key() const {
  if (a < 0) return "none";
  std::string k(kLabelNames[static_cast<std::size_t>(a)]);
  if (op == Op::One || b < 0) return k;
  return k + (op == Op::Or ? "|" : "&") + std::string(kLabelNames[static_cast<std::size_t>(b)]);
}

std::string LabelExpr::words() const {
  if (a < 0) return "nothing the labels name";
  auto word = [](int i) {
    std::string w(kLabelNames[static_cast<std::size_t>(i)]);
    std::replace(w.begin(), w.end(), '_', ' ');
    return w;
  };
  if (op == Op::One || b < 0) return word(a);
  // The cup's states that the eyes cannot tell apart, by the names a person uses for them.
  static const std::map<std::pair<std::string, std::string>, std::string> named = {
      {{"cup_toppled", "cup_grasped"}, "cup away from home"},
      {{"cup_toppled", "cup_on_tray"}, "cup lying or on the tray"},
      {{"cup_grasped", "cup_on_tray"}, "cup held or on the tray"},
      {{"cup_toppled", "cup_displaced"}, "cup lying or pushed off its spot"},
      {{"cup_grasped", "cup_displaced"}, "cup held or off its spot"},
  };
  if (op == Op::Or) {
    const std::string x(kLabelNames[static_cast<std::size_t>(std::min(a, b))]),
        y(kLabelNames[static_cast<std::size_t>(std::max(a, b))]);
    if (const auto it = named.find({x, y}); it != named.end()) return it->second;
  }
  return word(a) + (op == Op::Or ? " or " : " and ") + word(b);
}

LabelScore score_expr(const std::vector<EvalStep>& steps, int cells, const LabelExpr& expr) {
  LabelScore s;
  if (steps.empty() || !expr.valid()) return s;
  const double n = static_cast<double>(steps.size());
  std::int64_t agree = 0, ones = 0;
  const std::size_t nc = static_cast<std::size_t>(std::max(cells, 1));
  // Counts per cell (first nc entries) and per (cell, hand command) (2 nc entries).
  std::vector<std::int64_t> cell_true(nc, 0), cell_all(nc, 0), ch_true(2 * nc, 0),
      ch_all(2 * nc, 0);
  for (const auto& st : steps) {
    const bool v = expr.value(st.labels);
    agree += (st.feature_state == 1) == v;
    ones += v;
    const std::size_t c = static_cast<std::size_t>(std::clamp(st.cell, 0, std::max(cells, 1) - 1));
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
  return s;
}

LabelMatch match_label(const std::vector<EvalStep>& steps, int cells, double min_minority) {
  LabelMatch m;
  auto eligible = [&](const LabelScore& s) {
    return !steps.empty() && s.minority >= min_minority && s.minority > 0.0;
  };
  double best_lift = -1e300;
  for (std::size_t l = 0; l < kLabelNames.size(); ++l) {
    LabelExpr e;
    e.a = static_cast<int>(l);
    const LabelScore s = score_expr(steps, cells, e);
    m.all.push_back(s);
    if (!eligible(s)) continue;
    const double lift = (s.agreement - s.chance) / (1.0 - s.chance);
    if (lift > best_lift) {
      best_lift = lift;
      m.label = static_cast<int>(l);
      m.score = s;
      m.expr = e;
    }
  }
  if (m.label < 0) return m;
  // A compound names the feature only where it agrees clearly better than the single label: the
  // topple feature of a stream with grasps is "cup away from home", not "cup toppled".
  LabelExpr best = m.expr;
  LabelScore best_score = m.score;
  for (int a = 0; a < static_cast<int>(kLabelNames.size()); ++a)
    for (int b = a + 1; b < static_cast<int>(kLabelNames.size()); ++b)
      for (const auto op : {LabelExpr::Op::Or, LabelExpr::Op::And}) {
        LabelExpr e;
        e.a = a;
        e.b = b;
        e.op = op;
        // Both labels must vary on their own (an OR with a label that never holds is the other
        // label), and the compound must beat each of them, not only the single match.
        if (!eligible(m.all[static_cast<std::size_t>(a)]) ||
            !eligible(m.all[static_cast<std::size_t>(b)]))
          continue;
        const LabelScore s = score_expr(steps, cells, e);
        if (!eligible(s)) continue;
        const double alone =
            std::max({m.score.agreement, m.all[static_cast<std::size_t>(a)].agreement,
                      m.all[static_cast<std::size_t>(b)].agreement});
        if (s.agreement >= alone + kCompoundMargin && s.agreement > best_score.agreement) {
          best = e;
          best_score = s;
        }
      }
  m.expr = best;
  m.score = best_score;
  return m;
}

}  // namespace skillab::pipeline
