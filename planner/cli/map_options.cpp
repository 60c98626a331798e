// The map options `plan` and `verify` share (docs/grids.md §5): a map file or a bare occupancy
// grid, with the start, goal, vehicle and limits set over it.
#include <cmath>
#include <cstdlib>

#include "commands.hpp"

namespace omniplan::cli {
namespace {

// "X,Y,THETA" [m, m, rad] → the pose.
Eigen::Vector3d parsePose(const std::string& text, const std::string& option) {
  Eigen::Vector3d pose;
  const char* p = text.c_str();
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    pose(k) = std::strtod(p, &end);
    const char expected = k < 2 ? ',' : '\0';
    if (end == p || *end != expected || !std::isfinite(pose(k)))
      throw InputError(option,
                       "must be X,Y,THETA (three finite numbers, m, m, rad), is '" + text + "'");
    p = end + (k < 2 ? 1 : 0);
  }
  return pose;
}

}  // namespace

void addMapOverrideOptions(CLI::App* sub, MapOverrideArguments& a) {
  sub->add_option("--start", a.start,
                  "start pose X,Y,THETA [m, m, rad], at rest, instead of the map's (a bare grid "
                  "needs it)");
  sub->add_option("--goal", a.goal,
                  "goal pose X,Y,THETA [m, m, rad] instead of the map's (a bare grid needs it)");
  sub->add_option("--vehicle", a.overrides.vehicle_file,
                  "vehicle file instead of the map's (a bare grid: the paper vehicle)");
  sub->add_option("--voltage", a.overrides.voltage,
                  "voltage limit U_max [V] instead of the map's (a bare grid: 40)");
  sub->add_option("--margin", a.overrides.reaction_margin,
                  "reaction margin eps [N] of N_i >= eps instead of the map's (a bare grid: 1)");
}

Map loadMapWith(const std::string& file, MapOverrideArguments& a) {
  if (!a.start.empty()) a.overrides.start = parsePose(a.start, "--start");
  if (!a.goal.empty()) a.overrides.goal = parsePose(a.goal, "--goal");
  return loadMapWith(resolveMapFile(file), a.overrides);
}

}  // namespace omniplan::cli
