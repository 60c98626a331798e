#include "omniplan/core/map_io.hpp"

#include <fmt/core.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

#include "map_grid.hpp"
#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/constraints/keep_in.hpp"
#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/constraints/voltage_box.hpp"
#include "omniplan/constraints/voltage_polytope.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

namespace omniplan {

using Eigen::Vector2d;
using nlohmann::json;
namespace jf = json_fields;
namespace ranges = input_ranges;
namespace fs = std::filesystem;

namespace {

using jf::requireKnownKeys;  // a typo ("frction") is refused, not silently ignored

// The keys of each map object (other keys are refused); a new map key is added here, in
// maps/schema/map.schema.json and in docs/formats.md.
const jf::KeyList kMapKeys = {"name",    "description", "vehicle",        "bounds", "obstacles",
                              "start",   "waypoints",   "goal",           "limits", "heading",
                              "keep_in", "uncertainty", "occupancy_grid", "unknown"};
const jf::KeyList kMapBoundsKeys = {"x", "y"};
const jf::KeyList kMapLimitsKeys =
    ranges::limitsKeys({"voltage", "reaction_margin", "friction"});  // and the motion caps
const jf::KeyList kMapStartKeys = {"x", "y", "theta", "v"};
const jf::KeyList kMapGoalKeys = {
    "x", "y", "theta", "position_tolerance", "theta_tolerance", "stop", "heading", "keep_in"};
const jf::KeyList kCircleObstacleKeys = {"type", "center", "radius"};
const jf::KeyList kBoxObstacleKeys = {"type", "min", "max"};
const jf::KeyList kPolygonObstacleKeys = {"type", "vertices"};

// θ of a pose, within the accepted angles (1e300 rad has no digits left below 2π).
double heading(const json& pose, const std::string& path) {
  return ranges::inRange(jf::memberNumber(pose, path, "theta"), -ranges::kMaxAngle,
                         ranges::kMaxAngle, jf::join(path, "theta"), "rad");
}

// A point within the accepted coordinates (OMPL refuses bounds of ±1e308).
Vector2d point(const json& value, const std::string& path) {
  jf::requireArray(value, path, 2);
  Vector2d p;
  for (int k = 0; k < 2; ++k)
    p(k) = ranges::inRange(jf::number(value[k], jf::index(path, k)), -ranges::kMaxCoordinate,
                           ranges::kMaxCoordinate, jf::index(path, k), "m");
  return p;
}

// An interval [lo, hi] with lo < hi.
Vector2d interval(const json& value, const std::string& path) {
  const Vector2d r = point(value, path);
  if (!(r(0) < r(1))) throw InputError(path, "must be [min, max] with min < max");
  return r;
}

// 2D cross product of (b − a) and (c − b): > 0 for a left (counterclockwise) turn at b.
double turn(const Vector2d& a, const Vector2d& b, const Vector2d& c) {
  const Vector2d u = b - a, w = c - b;
  return u(0) * w(1) - u(1) * w(0);
}

PolygonObstacle parsePolygon(const json& o, const std::string& path) {
  const std::string vpath = jf::join(path, "vertices");
  const json& vertices = jf::member(o, path, "vertices");
  jf::requireArray(vertices, vpath, 0);
  if (vertices.size() < 3)
    throw InputError(vpath,
                     "a polygon needs at least 3 vertices, has " + std::to_string(vertices.size()));
  PolygonObstacle polygon;
  for (std::size_t k = 0; k < vertices.size(); ++k)
    polygon.vertices.push_back(point(vertices[k], jf::index(vpath, k)));
  // Convex and counterclockwise: every turn is strictly left and the turns add up to one full
  // revolution (a pentagram also turns left everywhere, but twice round).
  const std::size_t n = polygon.vertices.size();
  double total_turn = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vector2d& a = polygon.vertices[k];
    const Vector2d& b = polygon.vertices[(k + 1) % n];
    const Vector2d& c = polygon.vertices[(k + 2) % n];
    if ((b - a).norm() == 0) throw InputError(vpath, "repeated vertex " + std::to_string(k));
    if (!(turn(a, b, c) > 0))
      throw InputError(vpath, "polygon must be convex and counterclockwise");
    const Vector2d u = b - a, w = c - b;
    total_turn += std::atan2(turn(a, b, c), u.dot(w));
  }
  if (std::abs(total_turn - 2 * kPi) > 1e-6)
    throw InputError(vpath, "polygon must be convex and counterclockwise");
  return polygon;
}

// Adds obstacle `o` to the map, and checks the start and goal footprints against it.
void parseObstacle(const json& o, const std::string& path, Map& map) {
  jf::requireObject(o, path);
  const std::string type = jf::string(jf::member(o, path, "type"), jf::join(path, "type"));
  if (type == "circle") {
    requireKnownKeys(o, path, kCircleObstacleKeys);
    CircleObstacle c;
    c.center = point(jf::member(o, path, "center"), jf::join(path, "center"));
    c.radius = jf::positive(jf::member(o, path, "radius"), jf::join(path, "radius"));
    map.circles.push_back(c);
  } else if (type == "box") {
    requireKnownKeys(o, path, kBoxObstacleKeys);
    BoxObstacle b;
    b.min = point(jf::member(o, path, "min"), jf::join(path, "min"));
    b.max = point(jf::member(o, path, "max"), jf::join(path, "max"));
    if (!(b.min.array() < b.max.array()).all())
      throw InputError(jf::join(path, "max"), "must exceed min in both coordinates");
    map.boxes.push_back(b);
  } else if (type == "polygon") {
    requireKnownKeys(o, path, kPolygonObstacleKeys);
    map.polygons.push_back(parsePolygon(o, path));
  } else {
    throw InputError(jf::join(path, "type"),
                     "unknown obstacle type '" + type + "' (circle, box, polygon)");
  }
}

// A heading rule: "free", {"fixed": θ, "tolerance": r}, {"tangent": true, "tolerance": r} or
// {"point_at": [x, y], "tolerance": r}.
HeadingRule parseHeadingRule(const json& h, const std::string& path) {
  HeadingRule rule;
  if (h.is_string()) {
    if (h.get<std::string>() != "free")
      throw InputError(path, "unknown heading rule '" + h.get<std::string>() +
                                 "' (\"free\", or an object with fixed, tangent or point_at)");
    return rule;
  }
  if (!h.is_object())
    throw InputError(path, "must be \"free\" or an object with fixed, tangent or point_at");
  requireKnownKeys(h, path, {"fixed", "tangent", "point_at", "tolerance"});
  const int kinds =
      int(jf::has(h, "fixed")) + int(jf::has(h, "tangent")) + int(jf::has(h, "point_at"));
  if (kinds != 1) throw InputError(path, "needs exactly one of fixed, tangent and point_at");
  rule.tolerance = jf::positive(jf::member(h, path, "tolerance"), jf::join(path, "tolerance"));
  if (jf::has(h, "fixed")) {
    rule.kind = HeadingRuleKind::kFixed;
    rule.theta = jf::number(h["fixed"], jf::join(path, "fixed"));
  } else if (jf::has(h, "tangent")) {
    rule.kind = HeadingRuleKind::kTangent;
    if (!jf::boolean(h["tangent"], jf::join(path, "tangent")))
      throw InputError(jf::join(path, "tangent"), "must be true (leave the rule out for free)");
    // The velocity cone |angle| ≤ r is convex only below π/2 (heading_rule.hpp).
    if (!(rule.tolerance < kPi / 2))
      throw InputError(jf::join(path, "tolerance"),
                       "a tangent rule's tolerance must be below pi/2");
  } else {
    rule.kind = HeadingRuleKind::kPointAt;
    rule.target = point(h["point_at"], jf::join(path, "point_at"));
  }
  return rule;
}

json headingRuleToJson(const HeadingRule& rule) {
  switch (rule.kind) {
    case HeadingRuleKind::kFree:
      return "free";
    case HeadingRuleKind::kFixed:
      return {{"fixed", rule.theta}, {"tolerance", rule.tolerance}};
    case HeadingRuleKind::kTangent:
      return {{"tangent", true}, {"tolerance", rule.tolerance}};
    case HeadingRuleKind::kPointAt:
      return {{"point_at", {rule.target(0), rule.target(1)}}, {"tolerance", rule.tolerance}};
  }
  return "free";
}

// keep_in: an array of {"vertices": [...]} convex counterclockwise polygons.
std::vector<PolygonObstacle> parseKeepIn(const json& k, const std::string& path) {
  jf::requireArray(k, path, 0);
  std::vector<PolygonObstacle> polygons;
  for (std::size_t i = 0; i < k.size(); ++i) {
    const std::string ipath = jf::index(path, i);
    jf::requireObject(k[i], ipath);
    requireKnownKeys(k[i], ipath, {"vertices"});
    polygons.push_back(parsePolygon(k[i], ipath));
  }
  return polygons;
}

json keepInToJson(const std::vector<PolygonObstacle>& polygons) {
  json out = json::array();
  for (const PolygonObstacle& p : polygons) {
    json vertices = json::array();
    for (const Vector2d& v : p.vertices) vertices.push_back({v(0), v(1)});
    out.push_back({{"vertices", vertices}});
  }
  return out;
}

MapWaypoint parseWaypoint(const json& w, const std::string& path) {
  jf::requireObject(w, path);
  requireKnownKeys(
      w, path,
      {"x", "y", "theta", "position_tolerance", "theta_tolerance", "stop", "heading", "keep_in"});
  MapWaypoint waypoint;
  waypoint.x = jf::memberNumber(w, path, "x");
  waypoint.y = jf::memberNumber(w, path, "y");
  if (jf::has(w, "theta")) waypoint.theta = jf::number(w["theta"], jf::join(path, "theta"));
  if (jf::has(w, "position_tolerance"))
    waypoint.position_tolerance =
        jf::positive(w["position_tolerance"], jf::join(path, "position_tolerance"));
  if (jf::has(w, "theta_tolerance"))
    waypoint.theta_tolerance =
        jf::positive(w["theta_tolerance"], jf::join(path, "theta_tolerance"));
  if (jf::has(w, "stop")) waypoint.stop = jf::boolean(w["stop"], jf::join(path, "stop"));
  if (jf::has(w, "heading"))
    waypoint.heading = parseHeadingRule(w["heading"], jf::join(path, "heading"));
  if (jf::has(w, "keep_in"))
    waypoint.keep_in = parseKeepIn(w["keep_in"], jf::join(path, "keep_in"));
  return waypoint;
}

json waypointToJson(const MapWaypoint& w) {
  json j = {{"x", w.x},
            {"y", w.y},
            {"position_tolerance", w.position_tolerance},
            {"theta_tolerance", w.theta_tolerance},
            {"stop", w.stop}};
  if (w.theta) j["theta"] = *w.theta;
  if (w.heading) j["heading"] = headingRuleToJson(*w.heading);
  if (!w.keep_in.empty()) j["keep_in"] = keepInToJson(w.keep_in);
  return j;
}

// The footprint at p must lie inside every keep-in polygon of `segment`.
void checkKeepIn(const std::string& path, const Vector2d& p, const Map& map, std::size_t segment) {
  const KeepInCondition keep_in(map.vehicle->params().footprint_radius,
                                segmentKeepIn(map, segment));
  const double margin = keep_in.value(p).value;
  if (margin < 0)
    throw InputError(path, "footprint leaves the keep_in polygons of segment " +
                               std::to_string(segment) + " by " + fmt::format("{:.6g}", -margin) +
                               " m");
}

// The footprint of a map pose (start or goal) must lie inside the bounds and clear of every
// obstacle; `obstacles` is in file order so that the message can name the obstacle.
void checkPose(const std::string& path, const Vector2d& p, const Map& map,
               const std::vector<std::pair<int, int>>& order) {
  if (!((p.array() >= map.bounds_min.array()).all() && (p.array() <= map.bounds_max.array()).all()))
    throw InputError(path, "outside the bounds");
  const double radius = map.vehicle->params().footprint_radius;
  const ClearanceCondition walls(radius, {}, {}, {}, map.bounds_min, map.bounds_max);
  const double wall_clearance = walls.boundsValue(p).value;
  if (wall_clearance < 0)
    throw InputError(path, "footprint (radius " + fmt::format("{:.6g}", radius) +
                               " m) crosses the bounds by " +
                               fmt::format("{:.6g}", -wall_clearance) + " m");
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto [kind, i] = order[k];
    const ClearanceValue d = kind == 0   ? signedDistance(map.circles[i], p)
                             : kind == 1 ? signedDistance(map.boxes[i], p)
                                         : signedDistance(map.polygons[i], p);
    const std::string which =
        "obstacle " + std::to_string(k) + " (map.obstacles[" + std::to_string(k) + "])";
    if (d.value <= 0) throw InputError(path, "inside " + which);
    if (d.value < radius)
      throw InputError(path, "footprint (radius " + fmt::format("{:.6g}", radius) +
                                 " m) overlaps " + which + " by " +
                                 fmt::format("{:.6g}", radius - d.value) + " m");
  }
  checkGridPose(path, p, map);
}

// The start state is infeasible when no voltage in the box gives N_i ≥ ε (and, with friction,
// no slip) at its velocity: the best worst-wheel margin is found by an exact small LP.
void checkStartDynamics(const Map& map) {
  const Vehicle& vehicle = *map.vehicle;
  const Vec3& v = map.start.v;
  const ReactionCondition reaction(vehicle, map.limits.reaction_margin);
  const VoltageBox box(map.limits.voltage);
  const double best = voltagePolytope(reaction, nullptr, box, v).bestWorstMargin();
  if (best < 0)
    throw InputError("map.start",
                     "reactions violate N_i >= epsilon for every voltage within the limit (best "
                     "min N_i - epsilon = " +
                         fmt::format("{:.6g}", best) + " N)");
  if (!map.limits.friction) return;
  const double mu = *map.limits.friction;
  const NoSlipCondition no_slip(vehicle, mu);
  const double joint = voltagePolytope(reaction, &no_slip, box, v).bestWorstMargin();
  if (joint < 0)
    throw InputError("map.start",
                     "no voltage within the limit gives both N_i >= epsilon and no slip "
                     "(|F_i| <= mu N_i, mu = " +
                         fmt::format("{:.6g}", mu) + ")");
}

// Every vehicle of the box must be a valid vehicle whose centre of mass stays above the plane,
// and the reserve must leave some voltage.
void checkUncertainty(const Map& map, const InputField& field_path) {
  const ParameterUncertainty& u = map.uncertainty;
  const VehicleParams& nominal = map.vehicle->params();
  if (!(u.com_height < nominal.com_height))
    throw InputError(field_path.join("com_height"), "must be below the vehicle's com_height (" +
                                                        fmt::format("{:.6g}", nominal.com_height) +
                                                        " m)");
  if (u.voltage_reserve && !(*u.voltage_reserve < map.limits.voltage))
    throw InputError(
        field_path.join("voltage_reserve"),
        "must be below map.limits.voltage (" + fmt::format("{:.6g}", map.limits.voltage) + " V)");
  if (map.limits.friction && !(u.friction_reserve < *map.limits.friction))
    throw InputError(field_path.join("friction_reserve"),
                     "must be below map.limits.friction (mu = " +
                         fmt::format("{:.6g}", *map.limits.friction) + ")");
  const std::vector<ParameterDeviation> vertices = boxVertices(u);
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    std::string reason;
    try {
      const Vehicle vertex(perturbedParams(nominal, vertices[k]));
      if (vertex.staticMargin() < map.limits.reaction_margin)
        reason = "some wheel carries less than the reaction margin at rest (min N_i = " +
                 fmt::format("{:.6g}", vertex.staticMargin()) + " N)";
    } catch (const InputError& e) {
      reason = e.what();
    }
    if (!reason.empty())
      throw InputError(field_path,
                       "the vehicle at box vertex " + std::to_string(k) + " is invalid: " + reason);
  }
}

// Vehicle: a path relative to the map's folder, or an inline vehicle object.
void parseMapVehicle(const json& j, const std::string& base_dir, Map& map) {
  const json& vehicle = jf::member(j, "map", "vehicle");
  if (vehicle.is_string()) {
    fs::path file = vehicle.get<std::string>();
    if (file.is_relative()) file = fs::path(base_dir) / file;
    map.vehicle_file = file.lexically_normal().string();
    try {
      map.vehicle = std::make_shared<const Vehicle>(loadVehicle(map.vehicle_file));
    } catch (const InputError& e) {
      // loadVehicle names fields "vehicle.<x>"; put them under map.vehicle, and name the file
      // (a file that cannot be read or parsed is already named in the reason).
      const std::string what = e.what();
      const std::string reason = what.substr(e.field().empty() ? 0 : e.field().size() + 2);
      const std::string sub = e.field().size() > 7 ? e.field().substr(7) : "";
      throw InputError(
          "map.vehicle" + sub,
          sub.empty() ? reason : reason + " (vehicle file '" + map.vehicle_file + "')");
    }
  } else if (vehicle.is_object()) {
    map.vehicle = std::make_shared<const Vehicle>(vehicleFromJson(vehicle, "map.vehicle"));
  } else {
    throw InputError("map.vehicle", "must be a vehicle file path or a vehicle object");
  }
}

// With an occupancy grid the bounds default to its rectangle.
void parseBounds(const json& j, Map& map) {
  if (map.grid && !jf::has(j, "bounds"))
    return gridExtent(*map.grid, map.bounds_min, map.bounds_max);
  const json& bounds = jf::member(j, "map", "bounds");
  jf::requireObject(bounds, "map.bounds");
  requireKnownKeys(bounds, "map.bounds", kMapBoundsKeys);
  const Vector2d bx = interval(jf::member(bounds, "map.bounds", "x"), "map.bounds.x");
  const Vector2d by = interval(jf::member(bounds, "map.bounds", "y"), "map.bounds.y");
  map.bounds_min = Vector2d(bx(0), by(0));
  map.bounds_max = Vector2d(bx(1), by(1));
}

// Obstacles in file order; returns (kind, index) of each in that order, for messages naming
// them.
std::vector<std::pair<int, int>> parseObstacles(const json& j, Map& map) {
  std::vector<std::pair<int, int>> order;
  if (!jf::has(j, "obstacles")) return order;
  const json& obstacles = j["obstacles"];
  jf::requireArray(obstacles, "map.obstacles", 0);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const std::size_t before[3] = {map.circles.size(), map.boxes.size(), map.polygons.size()};
    parseObstacle(obstacles[k], jf::index("map.obstacles", k), map);
    for (int kind = 0; kind < 3; ++kind) {
      const std::size_t now = kind == 0   ? map.circles.size()
                              : kind == 1 ? map.boxes.size()
                                          : map.polygons.size();
      if (now > before[kind]) order.emplace_back(kind, static_cast<int>(before[kind]));
    }
  }
  return order;
}

void parseLimits(const json& j, Map& map) {
  const json& limits = jf::member(j, "map", "limits");
  jf::requireObject(limits, "map.limits");
  requireKnownKeys(limits, "map.limits", kMapLimitsKeys);
  map.limits.voltage = ranges::voltageLimit(jf::memberNumber(limits, "map.limits", "voltage"),
                                            "map.limits.voltage", false);
  map.limits.reaction_margin =
      ranges::reactionMargin(jf::memberNumber(limits, "map.limits", "reaction_margin"),
                             *map.vehicle, "map.limits.reaction_margin");
  if (jf::has(limits, "friction") && !limits["friction"].is_null())
    map.limits.friction = ranges::friction(jf::number(limits["friction"], "map.limits.friction"),
                                           "map.limits.friction");

  ranges::readMotionCaps(limits, "map.limits", map.limits.motion);
}

void parseStart(const json& j, Map& map) {
  const json& start = jf::member(j, "map", "start");
  jf::requireObject(start, "map.start");
  if (jf::has(start, "heading"))
    throw InputError("map.start.heading",
                     "no segment ends at the start: a heading rule belongs to the map, a waypoint "
                     "(the segment ending there) or the goal (the last segment)");
  requireKnownKeys(start, "map.start", kMapStartKeys);
  map.start.x = jf::memberNumber(start, "map.start", "x");
  map.start.y = jf::memberNumber(start, "map.start", "y");
  map.start.theta = heading(start, "map.start");
  map.start.v = jf::has(start, "v") ? jf::vec3(start["v"], "map.start.v") : Vec3::Zero();
  for (int k = 0; k < 3; ++k)
    ranges::inRange(map.start.v(k), -ranges::kMaxSpeed, ranges::kMaxSpeed,
                    jf::index("map.start.v", k), "m/s");
}

void parseGoal(const json& j, Map& map) {
  const json& goal = jf::member(j, "map", "goal");
  jf::requireObject(goal, "map.goal");
  requireKnownKeys(goal, "map.goal", kMapGoalKeys);
  map.goal.x = jf::memberNumber(goal, "map.goal", "x");
  map.goal.y = jf::memberNumber(goal, "map.goal", "y");
  map.goal.theta = heading(goal, "map.goal");
  if (jf::has(goal, "position_tolerance"))
    map.goal.position_tolerance =
        jf::positive(goal["position_tolerance"], "map.goal.position_tolerance");
  if (jf::has(goal, "theta_tolerance"))
    map.goal.theta_tolerance = jf::positive(goal["theta_tolerance"], "map.goal.theta_tolerance");
  if (jf::has(goal, "stop")) map.goal.stop = jf::boolean(goal["stop"], "map.goal.stop");
  if (jf::has(goal, "heading"))
    map.goal.heading = parseHeadingRule(goal["heading"], "map.goal.heading");
  if (jf::has(goal, "keep_in")) map.goal.keep_in = parseKeepIn(goal["keep_in"], "map.goal.keep_in");
}

// Every pose inside the bounds, clear of the obstacles, and inside the keep-in polygons of the
// segments it bounds.
void checkPoses(const Map& map, const std::vector<std::pair<int, int>>& order) {
  checkPose("map.start", Vector2d(map.start.x, map.start.y), map, order);
  for (std::size_t k = 0; k < map.waypoints.size(); ++k)
    checkPose(jf::index("map.waypoints", k), Vector2d(map.waypoints[k].x, map.waypoints[k].y), map,
              order);
  checkPose("map.goal", Vector2d(map.goal.x, map.goal.y), map, order);
  const std::size_t last = map.waypoints.size();
  checkKeepIn("map.start", Vector2d(map.start.x, map.start.y), map, 0);
  for (std::size_t k = 0; k < map.waypoints.size(); ++k) {
    const Vector2d p(map.waypoints[k].x, map.waypoints[k].y);
    checkKeepIn(jf::index("map.waypoints", k), p, map, k);
    checkKeepIn(jf::index("map.waypoints", k), p, map, k + 1);
  }
  checkKeepIn("map.goal", Vector2d(map.goal.x, map.goal.y), map, last);
}

}  // namespace

Map mapFromJson(const json& j, const std::string& base_dir) {
  const std::string root = "map";
  jf::requireObject(j, root);
  requireKnownKeys(j, root, kMapKeys);
  Map map;
  map.name = jf::string(jf::member(j, root, "name"), "map.name");
  if (map.name.empty()) throw InputError("map.name", "must not be empty");
  if (jf::has(j, "description")) map.description = jf::string(j["description"], "map.description");
  parseMapVehicle(j, base_dir, map);
  parseMapGrid(j, base_dir, map);
  parseBounds(j, map);
  const std::vector<std::pair<int, int>> order = parseObstacles(j, map);
  parseLimits(j, map);
  if (jf::has(j, "uncertainty")) {
    map.uncertainty = parseUncertainty(j["uncertainty"], "map.uncertainty");
    checkUncertainty(map, "map.uncertainty");
  }
  parseStart(j, map);
  parseGoal(j, map);
  if (jf::has(j, "waypoints")) {
    const json& waypoints = j["waypoints"];
    jf::requireArray(waypoints, "map.waypoints", 0);
    for (std::size_t k = 0; k < waypoints.size(); ++k)
      map.waypoints.push_back(parseWaypoint(waypoints[k], jf::index("map.waypoints", k)));
  }
  if (jf::has(j, "heading")) map.heading = parseHeadingRule(j["heading"], "map.heading");
  if (jf::has(j, "keep_in")) map.keep_in = parseKeepIn(j["keep_in"], "map.keep_in");
  checkPoses(map, order);
  checkStartDynamics(map);
  return map;
}

Map loadMap(const std::string& file) {
  Map map = mapFromJson(jf::readFile(file, "map"), fs::path(file).parent_path().string());
  map.source = file;
  return map;
}

json mapToJson(const Map& map) {
  json obstacles = json::array();
  for (const CircleObstacle& c : map.circles)
    obstacles.push_back(
        {{"type", "circle"}, {"center", {c.center(0), c.center(1)}}, {"radius", c.radius}});
  for (const BoxObstacle& b : map.boxes)
    obstacles.push_back(
        {{"type", "box"}, {"min", {b.min(0), b.min(1)}}, {"max", {b.max(0), b.max(1)}}});
  for (const PolygonObstacle& p : map.polygons) {
    json vertices = json::array();
    for (const Vector2d& v : p.vertices) vertices.push_back({v(0), v(1)});
    obstacles.push_back({{"type", "polygon"}, {"vertices", vertices}});
  }
  json j = {{"name", map.name},
            {"vehicle", vehicleParamsToJson(map.vehicle->params())},
            {"bounds",
             {{"x", {map.bounds_min(0), map.bounds_max(0)}},
              {"y", {map.bounds_min(1), map.bounds_max(1)}}}},
            {"obstacles", obstacles},
            {"start",
             {{"x", map.start.x},
              {"y", map.start.y},
              {"theta", map.start.theta},
              {"v", jf::toJson(map.start.v)}}},
            {"goal",
             {{"x", map.goal.x},
              {"y", map.goal.y},
              {"theta", map.goal.theta},
              {"position_tolerance", map.goal.position_tolerance},
              {"theta_tolerance", map.goal.theta_tolerance},
              {"stop", map.goal.stop}}},
            {"limits",
             {{"voltage", map.limits.voltage},
              {"reaction_margin", map.limits.reaction_margin},
              {"friction", map.limits.friction ? json(*map.limits.friction) : json(nullptr)}}}};
  if (!map.description.empty()) j["description"] = map.description;
  // The task keys only when used, so that a map without them writes as before.
  const MotionLimits& m = map.limits.motion;
  for (int k = 0; k < kMotionLimitKinds; ++k) {
    const auto kind = static_cast<MotionLimitKind>(k);
    if (const std::optional<double> value = motionLimitValue(m, kind))
      j["limits"][motionLimitName(kind)] = *value;
  }
  if (!map.waypoints.empty()) {
    json waypoints = json::array();
    for (const MapWaypoint& w : map.waypoints) waypoints.push_back(waypointToJson(w));
    j["waypoints"] = waypoints;
  }
  if (map.heading.kind != HeadingRuleKind::kFree) j["heading"] = headingRuleToJson(map.heading);
  if (!map.keep_in.empty()) j["keep_in"] = keepInToJson(map.keep_in);
  if (map.goal.heading) j["goal"]["heading"] = headingRuleToJson(*map.goal.heading);
  if (!map.goal.keep_in.empty()) j["goal"]["keep_in"] = keepInToJson(map.goal.keep_in);
  if (!map.uncertainty.empty() || map.uncertainty.voltage_reserve)
    j["uncertainty"] = toJson(map.uncertainty);
  gridToJson(map, j);
  return j;
}

Map withUncertainty(const Map& map, const ParameterUncertainty& uncertainty,
                    const InputField& field_path) {
  Map out = map;
  out.uncertainty = uncertainty;
  checkUncertainty(out, field_path);
  return out;
}

ClearanceCondition clearanceCondition(const Map& map) {
  return ClearanceCondition(map.vehicle->params().footprint_radius, map.circles, map.boxes,
                            map.polygons, map.bounds_min, map.bounds_max,
                            map.grid ? map.grid->field : nullptr);
}

namespace {
// Set once by a host that is not the omniplan program (the Python module, at import).
std::string& hostMapDir() {
  static std::string dir;
  return dir;
}
}  // namespace

void setDefaultMapDir(std::string dir) {
  hostMapDir() = std::move(dir);
}

std::string defaultMapDir() {
  if (const char* dir = std::getenv("OMNIPLAN_MAP_DIR")) return dir;
  if (!hostMapDir().empty()) return hostMapDir();
  // The program's own data: <prefix>/bin/omniplan finds <prefix>/share/omniplan/maps, and a
  // program in the build tree, build/<folder>/<program>, the copy in build/share/omniplan/maps.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "share/omniplan/maps";
  return (exe.parent_path().parent_path() / "share" / "omniplan" / "maps").string();
}

std::string resolveMapFile(const std::string& file_or_name) {
  std::error_code ec;
  if (fs::is_regular_file(file_or_name, ec)) return file_or_name;
  const fs::path shipped = fs::path(defaultMapDir()) / (file_or_name + ".json");
  if (file_or_name.find('/') == std::string::npos && fs::is_regular_file(shipped, ec))
    return shipped.string();
  throw InputError("map", "no map file '" + file_or_name +
                              "' and no shipped map of that name in '" + defaultMapDir() + "'");
}

}  // namespace omniplan
