// Map loading: a good map's fields, every reference bad map refused with its exact field path,
// the round trip through JSON, and the start-feasibility LP against a brute-force grid.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"

using namespace omniplan;
using nlohmann::json;

namespace {
const std::string kData = OMNIPLAN_TEST_DATA_DIR;

std::string loadError(const std::string& file) {
  try {
    loadMap(file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST_CASE("the reference map loads with every field", "[map]") {
  const Map map = loadMap(kData + "/good_map.json");
  REQUIRE(map.name == "test_base");
  REQUIRE(map.vehicle->params().name == "paper_symmetric");
  REQUIRE(map.vehicle_file.find("maps/vehicles/paper_symmetric.json") != std::string::npos);
  REQUIRE(map.bounds_min == Eigen::Vector2d(0, -3));
  REQUIRE(map.bounds_max == Eigen::Vector2d(12, 3));
  REQUIRE(map.circles.size() == 2);
  REQUIRE(map.boxes.size() == 1);
  REQUIRE(map.polygons.size() == 1);
  REQUIRE(map.circles[1].center == Eigen::Vector2d(10, -1.5));
  REQUIRE(map.polygons[0].vertices.size() == 3);
  REQUIRE(map.start.x == 0.5);
  REQUIRE(map.start.v == Vec3::Zero());
  REQUIRE(map.goal.x == 11);
  REQUIRE(map.goal.position_tolerance == 0.1);
  REQUIRE(map.goal.theta_tolerance == 0.2);
  REQUIRE(map.goal.stop);
  REQUIRE(map.limits.voltage == 40);
  REQUIRE(map.limits.reaction_margin == 1.0);
  REQUIRE(!map.limits.friction);
  REQUIRE(map.source == kData + "/good_map.json");

  const ClearanceCondition clearance = clearanceCondition(map);
  REQUIRE(clearance.footprintRadius() == 0.2);
  // Between the pillar and the wall at x = 5: the box face is nearest.
  REQUIRE(clearance.value(Eigen::Vector2d(4.5, -1)).value == Approx(0.5 - 0.2));
}

TEST_CASE("every reference bad map is refused with one line naming its field", "[map]") {
  const json expected = json_fields::readFile(kData + "/bad_maps/expected.json", "expected");
  REQUIRE(expected.size() >= 30);
  // No bad map goes untested: every file of the folder has its expected message.
  for (const auto& entry : std::filesystem::directory_iterator(kData + "/bad_maps")) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || entry.path().extension() != ".json" || name == "expected.json")
      continue;
    INFO(name);
    CHECK(expected.contains(name));
  }
  for (auto it = expected.begin(); it != expected.end(); ++it) {
    const std::string message = loadError(kData + "/bad_maps/" + it.key());
    const std::string want = it.value().get<std::string>();
    INFO(it.key() << ": got \"" << message << "\", want prefix \"" << want << "\"");
    CHECK(message.rfind(want, 0) == 0);
    CHECK(message.find('\n') == std::string::npos);
  }
}

TEST_CASE("optional map keys take their documented defaults", "[map]") {
  json j = json_fields::readFile(kData + "/good_map.json", "map");
  j["goal"].erase("position_tolerance");
  j["goal"].erase("theta_tolerance");
  j["goal"].erase("stop");
  j["start"].erase("v");
  j["limits"].erase("friction");
  j.erase("obstacles");
  const Map map = mapFromJson(j, kData);
  REQUIRE(map.goal.position_tolerance == 0.1);
  REQUIRE(map.goal.theta_tolerance == 0.2);
  REQUIRE(map.goal.stop);
  REQUIRE(map.start.v == Vec3::Zero());
  REQUIRE(!map.limits.friction);
  REQUIRE(map.circles.empty());
  j["limits"]["friction"] = 0.8;
  REQUIRE(*mapFromJson(j, kData).limits.friction == 0.8);
}

TEST_CASE("map to JSON and back gives the same map", "[map]") {
  json j = json_fields::readFile(kData + "/good_map.json", "map");
  j["limits"]["friction"] = 1.0;
  j["description"] = "round trip";
  j["start"]["v"] = {0.1, -0.2, 0.05};
  const Map a = mapFromJson(j, kData);
  const json written = mapToJson(a);
  REQUIRE(written["vehicle"].is_object());  // self-contained
  const Map b = mapFromJson(written, "/nonexistent");
  REQUIRE(mapToJson(b) == written);
  REQUIRE(b.description == "round trip");
  REQUIRE(*b.limits.friction == 1.0);
  REQUIRE(b.start.v == a.start.v);
  REQUIRE(b.polygons[0].vertices == a.polygons[0].vertices);
}

TEST_CASE("best worst-row margin in the voltage box: LP vs brute-force grid", "[map]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0, 1);
  const double limit = 2.0;
  for (int trial = 0; trial < 30; ++trial) {
    const int m = 3 + trial % 4;
    Eigen::Matrix<double, Eigen::Dynamic, 3> rows(m, 3);
    Eigen::VectorXd offsets(m);
    for (int i = 0; i < m; ++i) {
      rows.row(i) << normal(rng), normal(rng), normal(rng);
      offsets(i) = normal(rng);
    }
    const double lp = bestWorstMarginInVoltageBox(rows, offsets, limit);
    double grid = -INFINITY;
    const int n = 40;
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= n; ++b)
        for (int c = 0; c <= n; ++c) {
          const Vec3 U = Vec3(a, b, c) * (2 * limit / n) - Vec3::Constant(limit);
          grid = std::max(grid, (rows * U + offsets).minCoeff());
        }
    // The grid is never better than the optimum, and within one cell of it.
    const double cell = 2 * limit / n * rows.cwiseAbs().rowwise().sum().maxCoeff();
    INFO("trial " << trial << ": lp " << lp << ", grid " << grid);
    REQUIRE(lp >= grid - 1e-9);
    REQUIRE(lp <= grid + cell);
  }
}

TEST_CASE("a shipped map is found by its name", "[map]") {
  REQUIRE(resolveMapFile(kData + "/good_map.json") == kData + "/good_map.json");
  try {
    resolveMapFile("no_such_map_name");
    FAIL("no error");
  } catch (const InputError& e) {
    REQUIRE(e.field() == "map");
  }
}

TEST_CASE("the shipped maps load and exercise the constraints", "[map][maps]") {
  const std::string dir = std::string(OMNIPLAN_SOURCE_DIR) + "/maps";
  const std::vector<std::string> names = {"open_field", "pillar",    "slalom",
                                          "corridor",   "cluttered", "hairpin"};
  int with_friction = 0;
  for (const std::string& name : names) {
    INFO(name);
    const Map map = loadMap(resolveMapFile(name));
    REQUIRE(map.name == name);
    REQUIRE(!map.description.empty());
    REQUIRE(map.limits.voltage >= 36);
    REQUIRE(map.limits.voltage <= 48);
    with_friction += map.limits.friction.has_value();
    // At rest, some admissible voltage breaks N_i ≥ ε: the minimum of the concave min_i N_i over
    // the voltage box is at one of its 8 vertices. So the reaction condition, not the voltage
    // bound, is what limits a hard acceleration.
    const ReactionCondition reaction(*map.vehicle, map.limits.reaction_margin);
    double worst = INFINITY;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 U =
          map.limits.voltage * Vec3(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
      worst = std::min(worst, reaction.minValue(Vec3::Zero(), U));
    }
    REQUIRE(worst < 0);
    // Every map's start and goal are clear (loadMap checks), and the goal differs from the start.
    REQUIRE(std::hypot(map.goal.x - map.start.x, map.goal.y - map.start.y) > 2);
  }
  REQUIRE(with_friction >= 2);
  REQUIRE(loadMap(resolveMapFile("cluttered")).circles.size() +
              loadMap(resolveMapFile("cluttered")).boxes.size() +
              loadMap(resolveMapFile("cluttered")).polygons.size() >=
          10);
}

TEST_CASE("waypoints, motion limits, heading rules and keep-in load and round-trip", "[map]") {
  json j = json_fields::readFile(kData + "/good_map.json", "map");
  // Without the task keys a map is a single move, and writes no task key.
  const Map plain = mapFromJson(j, kData);
  REQUIRE(isSingleMove(plain));
  REQUIRE(segmentCount(plain) == 1);
  const json plain_json = mapToJson(plain);
  for (const char* key : {"waypoints", "heading", "keep_in"}) REQUIRE(!plain_json.contains(key));
  REQUIRE(!plain_json["limits"].contains("max_speed"));

  j["waypoints"] = json::array({{{"x", 2}, {"y", -1.5}, {"stop", true}},
                                {{"x", 6.5},
                                 {"y", 1.5},
                                 {"theta", 1.0},
                                 {"theta_tolerance", 0.3},
                                 {"heading", {{"point_at", {7.5, 1.4}}, {"tolerance", 0.4}}}}});
  j["heading"] = {{"tangent", true}, {"tolerance", 0.5}};
  j["goal"]["heading"] = {{"fixed", 0.0}, {"tolerance", 0.25}};
  j["goal"]["keep_in"] = json::array({{{"vertices", {{0, -3}, {12, -3}, {12, 3}, {0, 3}}}}});
  j["keep_in"] = json::array({{{"vertices", {{0, -2.9}, {12, -2.9}, {12, 2.9}, {0, 2.9}}}}});
  j["limits"]["max_speed"] = 1.5;
  j["limits"]["max_yaw_rate"] = 3.0;
  j["limits"]["max_acceleration"] = 2.0;
  j["limits"]["max_yaw_acceleration"] = 10.0;
  const Map map = mapFromJson(j, kData);
  REQUIRE(!isSingleMove(map));
  REQUIRE(segmentCount(map) == 3);
  REQUIRE(map.waypoints[0].stop);
  REQUIRE(!map.waypoints[0].theta);
  REQUIRE(map.waypoints[0].position_tolerance == 0.1);
  REQUIRE(*map.waypoints[1].theta == 1.0);
  REQUIRE(segmentHeading(map, 0).kind == HeadingRuleKind::kTangent);
  REQUIRE(segmentHeading(map, 1).kind == HeadingRuleKind::kPointAt);
  REQUIRE(segmentHeading(map, 1).target == Eigen::Vector2d(7.5, 1.4));
  REQUIRE(segmentHeading(map, 2).kind == HeadingRuleKind::kFixed);
  REQUIRE(segmentHeading(map, 2).tolerance == 0.25);
  REQUIRE(segmentKeepIn(map, 0).size() == 1);
  REQUIRE(segmentKeepIn(map, 2).size() == 2);
  REQUIRE(segmentEnd(map, 2).x == map.goal.x);
  REQUIRE(segmentEnd(map, 2).stop);
  REQUIRE(*map.limits.motion.max_speed == 1.5);
  REQUIRE(*map.limits.motion.max_yaw_acceleration == 10.0);
  // The round trip keeps every task key.
  const Map again = mapFromJson(mapToJson(map), kData);
  REQUIRE(mapToJson(again) == mapToJson(map));
  REQUIRE(again.waypoints.size() == 2);
  REQUIRE(segmentHeading(again, 1).tolerance == 0.4);
}
