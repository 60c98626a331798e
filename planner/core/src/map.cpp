#include "omniplan/core/map.hpp"

#include "omniplan/core/trajectory.hpp"

namespace omniplan {

std::size_t segmentCount(const Map& map) {
  return map.waypoints.size() + 1;
}

MapWaypoint segmentEnd(const Map& map, std::size_t segment) {
  if (segment < map.waypoints.size()) return map.waypoints[segment];
  MapWaypoint end;
  end.x = map.goal.x;
  end.y = map.goal.y;
  end.theta = map.goal.theta;
  end.position_tolerance = map.goal.position_tolerance;
  end.theta_tolerance = map.goal.theta_tolerance;
  end.stop = map.goal.stop;
  end.heading = map.goal.heading;
  end.keep_in = map.goal.keep_in;
  return end;
}

const HeadingRule& segmentHeading(const Map& map, std::size_t segment) {
  const std::optional<HeadingRule>& own =
      segment < map.waypoints.size() ? map.waypoints[segment].heading : map.goal.heading;
  return own ? *own : map.heading;
}

std::vector<PolygonObstacle> segmentKeepIn(const Map& map, std::size_t segment) {
  std::vector<PolygonObstacle> polygons = map.keep_in;
  const std::vector<PolygonObstacle>& own =
      segment < map.waypoints.size() ? map.waypoints[segment].keep_in : map.goal.keep_in;
  polygons.insert(polygons.end(), own.begin(), own.end());
  return polygons;
}

bool isSingleMove(const Map& map) {
  if (!map.waypoints.empty() || map.limits.motion.any() || !map.keep_in.empty() ||
      !map.goal.keep_in.empty())
    return false;
  return segmentHeading(map, 0).kind == HeadingRuleKind::kFree;
}

Trajectory trajectoryHeader(const Map& map, const std::string& stage,
                            ControlInterpolation interpolation) {
  Trajectory trajectory;
  trajectory.map = map.name;
  trajectory.vehicle = map.vehicle->params();
  trajectory.stage = stage;
  trajectory.control_interpolation = interpolation;
  trajectory.reaction_margin = map.limits.reaction_margin;
  trajectory.voltage_limit = map.limits.voltage;
  return trajectory;
}

}  // namespace omniplan
