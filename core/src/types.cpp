// Names and helpers for the small shared types.
#include "skillab/types.hpp"
#include "skillab/plugin.hpp"

namespace skillab {

std::string_view action_name(Action a) {
  switch (a) {
    case Action::North:
      return "north";
    case Action::East:
      return "east";
    case Action::South:
      return "south";
    case Action::West:
      return "west";
    case Action::HandClose:
      return "hand_close";
    case Action::HandOpen:
      return "hand_open";
  }
  return "?";
}

GridCell neighbour(GridCell c, Action a) {
  switch (a) {
    case Action::North:
      return {c.x, c.y + 1};
    case Action::East:
      return {c.x + 1, c.y};
    case Action::South:
      return {c.x, c.y - 1};
    case Action::West:
      return {c.x - 1, c.y};
    default:
      return c;
  }
}

bool label_value(const GroundTruth& gt, std::size_t i) {
  switch (i) {
    case 0:
      return gt.cup_toppled;
    case 1:
      return gt.cup_grasped;
    case 2:
      return gt.hand_closed;
    case 3:
      return gt.interactor_active;
    case 4:
      return gt.cup_occluded;
    case 5:
      return gt.cup_on_tray;
    case 6:
      return gt.cup_displaced;
  }
  return false;
}

std::string_view kind_name(PluginKind k) {
  switch (k) {
    case PluginKind::Simulator:
      return "simulator";
    case PluginKind::Renderer:
      return "renderer";
    case PluginKind::Encoder:
      return "encoder";
    case PluginKind::Clusterer:
      return "clusterer";
    case PluginKind::Learner:
      return "learner";
    case PluginKind::Roadmap:
      return "roadmap";
  }
  return "unknown";
}

bool parse_kind(std::string_view word, PluginKind& out) {
  for (auto k : {PluginKind::Simulator, PluginKind::Renderer, PluginKind::Encoder,
                 PluginKind::Clusterer, PluginKind::Learner, PluginKind::Roadmap})
    if (kind_name(k) == word) {
      out = k;
      return true;
    }
  return false;
}

}  // namespace skillab
