// WorldKnobReader: the knobs every simulated world shares, read once for all worlds.
#include "skillab/world_knobs.hpp"

#include <string>
#include <utility>
#include <vector>

namespace skillab {

namespace {

std::string cell_text(int x, int y) {
  return "(" + std::to_string(x) + ", " + std::to_string(y) + ")";
}

std::string grid_text(int cols, int rows) {
  return std::to_string(cols) + " x " + std::to_string(rows) + " grid";
}

// Positions in metres: finite and within a kilometre of the origin.
const Bounds kCoord = Bounds::range(-1000, 1000);

float shade(ConfigReader& r, std::string_view key, double fallback) {
  return static_cast<float>(r.number(key, fallback, Bounds::range(0, 1)));
}

// A [min, max] range of control steps (`delay`), each at least 0 and min <= max.
void step_range(ConfigReader& r, std::string_view key, int fallback_min, int fallback_max, int& min,
                int& max) {
  const auto v = r.int_values(key, {fallback_min, fallback_max}, 2, Bounds::at_least(0));
  if (v[1] < v[0]) r.fail(key, "needs [min, max] with min <= max");
  min = v[0];
  max = v[1];
}

}  // namespace

WorldKnobReader::WorldKnobReader(const PluginArgs& args, std::string world)
    : path_(args.section.empty() ? std::string("simulator") : args.section),
      owner_("the " + std::move(world) + " world"),
      top_(args.config, path_),
      cup_(top_.child("cup"), path_ + ".cup"),
      interactor_(top_.child("interactor"), path_ + ".interactor"),
      tray_(top_.child("tray"), path_ + ".tray"),
      table_(top_.child("table"), path_ + ".table"),
      eyes_(top_.child("eyes"), path_ + ".eyes"),
      left_hand_(top_.child("left_hand"), path_ + ".left_hand") {}

WorldKnobs WorldKnobReader::read(const WorldKnobDefaults& d, int cols, int rows) {
  WorldKnobs k;
  k.background = shade(top_, "background", d.background);

  const auto home = cup_.int_values("home", {d.cup_home.x, d.cup_home.y}, 2, Bounds::at_least(0));
  k.cup_home = {home[0], home[1]};
  if (k.cup_home.x >= cols || k.cup_home.y >= rows)
    cup_.fail("home", "cell " + cell_text(k.cup_home.x, k.cup_home.y) + " is off the " +
                          grid_text(cols, rows));
  k.cup_radius = cup_.number("radius", d.cup_radius.value, d.cup_radius.bounds);
  k.cup_height = cup_.number("height", d.cup_height.value, d.cup_height.bounds);
  k.cup_lift = cup_.number("lift", d.cup_lift.value, d.cup_lift.bounds);
  k.cup_shade = shade(cup_, "shade", d.cup_shade);

  step_range(interactor_, "delay", d.delay_min, d.delay_max, k.delay_min, k.delay_max);
  // By default the interactor acts while the hand is in the half of the grid away from the cup's
  // home (the eastern half for a home in the western half), so its arm and the robot's do not meet.
  const bool home_west = 2 * k.cup_home.x < cols;
  const std::vector<int> away_half = home_west
                                         ? std::vector<int>{cols / 2, 0, cols - 1, rows - 1}
                                         : std::vector<int>{0, 0, (cols + 1) / 2 - 1, rows - 1};
  const ConfigNode* cells =
      interactor_.section() ? interactor_.section()->find("hand_cells") : nullptr;
  std::vector<int> region = away_half;
  if (cells && !cells->is_null())
    region = interactor_.int_values("hand_cells", away_half, 4, Bounds::at_least(0));
  else
    interactor_.allow("hand_cells");
  if (region[2] < region[0] || region[3] < region[1])
    interactor_.fail("hand_cells", "needs [x_min, y_min, x_max, y_max] with min <= max");
  if (region[2] >= cols || region[3] >= rows)
    interactor_.fail("hand_cells", "cell " + cell_text(region[2], region[3]) + " is off the " +
                                       grid_text(cols, rows));
  for (std::size_t i = 0; i < 4; ++i) k.hand_cells[i] = region[i];
  k.returns_displaced = interactor_.text("returns", d.returns_displaced ? "displaced" : "toppled",
                                         {"toppled", "displaced"}) == "displaced";
  k.interactor_shade = shade(interactor_, "shade", d.interactor_shade);

  const ConfigNode* tray_cell = tray_.section() ? tray_.section()->find("cell") : nullptr;
  if (tray_cell && !tray_cell->is_null()) {
    const auto t = tray_.int_values("cell", {}, 2, Bounds::at_least(0));
    const GridCell c{t[0], t[1]};
    if (c.x >= cols || c.y >= rows)
      tray_.fail("cell", "cell " + cell_text(c.x, c.y) + " is off the " + grid_text(cols, rows));
    if (c == k.cup_home)
      tray_.fail("cell", "the tray cannot lie in the cup's home cell " +
                             cell_text(k.cup_home.x, k.cup_home.y));
    k.tray_cell = c;
  } else {
    tray_.allow("cell");
  }
  const auto size = tray_.numbers("size", {d.tray_size[0], d.tray_size[1], d.tray_size[2]}, 3,
                                  Bounds::positive());
  k.tray_size = Eigen::Vector3d(size[0], size[1], size[2]);
  k.tray_shade = shade(tray_, "shade", d.tray_shade);
  step_range(tray_, "delay", d.tray_delay_min, d.tray_delay_max, k.tray_delay_min,
             k.tray_delay_max);

  k.table_shade = shade(table_, "shade", d.table_shade);

  k.gaze_follows_pose = eyes_.text("gaze", "fixed", {"fixed", "follow_pose"}) == "follow_pose";
  const ConfigNode* gp = eyes_.section() ? eyes_.section()->find("gaze_point") : nullptr;
  if (gp && !gp->is_null()) {
    const std::vector<double> fallback =
        d.gaze_point ? std::vector<double>{d.gaze_point->x(), d.gaze_point->y(), d.gaze_point->z()}
                     : std::vector<double>{};
    const auto p = eyes_.numbers("gaze_point", fallback, 3, kCoord);
    k.gaze_point = Eigen::Vector3d(p[0], p[1], p[2]);
  } else {  // null or absent: the world's default (which may be to derive it)
    eyes_.allow("gaze_point");
    k.gaze_point = d.gaze_point;
  }
  k.baseline = eyes_.number("baseline", d.baseline.value, d.baseline.bounds);
  k.fov_y_deg = eyes_.number("fov_y_deg", d.fov_y_deg.value, d.fov_y_deg.bounds);

  k.left_hand_radius = left_hand_.number("radius", d.left_hand_radius, Bounds::positive());
  return k;
}

void WorldKnobReader::finish() const {
  try {
    for (const ConfigReader* r : {&cup_, &interactor_, &tray_, &table_, &eyes_, &left_hand_})
      r->finish();
    top_.finish();
  } catch (const ConfigError& e) {
    // "unknown key 'k' in section 's' (did you mean ...)": say whose knobs these are, so a key of
    // another world reads as such.
    const std::string prefix = e.where().describe() + ": ";
    std::string message = e.what();
    if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
    const std::string note = ": " + owner_ + " has no such knob";
    const std::size_t hint = message.find(" (did you mean");
    message.insert(hint == std::string::npos ? message.size() : hint, note);
    throw ConfigError(e.where(), message);
  }
}

}  // namespace skillab
