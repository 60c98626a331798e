// The uncertainty block (docs/robust.md §1): parsing and its one-line errors, the box's
// vertices (the polygon contains the com_offset disk), random members and perturbed vehicles.
#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/parameter_uncertainty.hpp"

using namespace omniplan;
using nlohmann::json;

namespace {
ParameterUncertainty issueBlock() {
  return parseUncertainty(json::parse(R"({"mass": 0.1, "com_height": 0.02, "com_offset": 0.01,
      "yaw_inertia": 0.1, "motor_c1": 0.05, "motor_c2": 0.1})"),
                          "map.uncertainty");
}

std::string errorOf(const std::string& text) {
  try {
    parseUncertainty(json::parse(text), "map.uncertainty");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("uncertainty block: parse, defaults, round trip", "[dynamics][uncertainty]") {
  const ParameterUncertainty u = issueBlock();
  REQUIRE(u.mass == 0.1);
  REQUIRE(u.com_height == 0.02);
  REQUIRE(u.com_offset == 0.01);
  REQUIRE(u.motor_c2 == 0.1);
  REQUIRE_FALSE(u.empty());
  REQUIRE_FALSE(u.voltage_reserve);
  REQUIRE(voltageReserve(u, 40) == Approx(4.0));
  const ParameterUncertainty back = parseUncertainty(toJson(u), "x");
  REQUIRE(toJson(back) == toJson(u));

  const ParameterUncertainty none = parseUncertainty(json::object(), "map.uncertainty");
  REQUIRE(none.empty());
  const ParameterUncertainty reserve =
      parseUncertainty(json::parse(R"({"voltage_reserve": 2.5})"), "map.uncertainty");
  REQUIRE(reserve.empty());  // a reserve alone makes no box
  REQUIRE(voltageReserve(reserve, 40) == 2.5);
  REQUIRE(parseUncertainty(toJson(reserve), "x").voltage_reserve == 2.5);
  const ParameterUncertainty room = parseUncertainty(
      json::parse(R"({"mass": 0.1, "clearance_reserve": 0.004})"), "map.uncertainty");
  REQUIRE(room.clearance_reserve == 0.004);
  REQUIRE(parseUncertainty(toJson(room), "x").clearance_reserve == 0.004);
  REQUIRE_FALSE(toJson(u).contains("clearance_reserve"));  // 0 is left out
}

TEST_CASE("bad uncertainty blocks are refused with one line naming the field",
          "[dynamics][uncertainty]") {
  const std::pair<const char*, const char*> cases[] = {
      {R"([1])", "map.uncertainty: must be an object"},
      {R"({"mass": -0.1})", "map.uncertainty.mass: must not be negative"},
      {R"({"mass": 1.0})", "map.uncertainty.mass: must be below 1 (a relative tolerance)"},
      {R"({"motor_c1": "5%"})", "map.uncertainty.motor_c1: must be a number"},
      {R"({"com_offset": 101})", "map.uncertainty.com_offset: must be at most 100 (m)"},
      {R"({"com_height": -1e-3})", "map.uncertainty.com_height: must not be negative"},
      {R"({"voltage_reserve": -1})", "map.uncertainty.voltage_reserve: must not be negative"},
      {R"({"reaction_reserve": -0.1})", "map.uncertainty.reaction_reserve: must not be negative"},
      {R"({"friction_reserve": "0.1"})", "map.uncertainty.friction_reserve: must be a number"},
      {R"({"mas": 0.1})",
       "map.uncertainty.mas: unknown field (known: mass, com_height, com_offset, yaw_inertia, "
       "motor_c1, motor_c2, voltage_reserve, reaction_reserve, friction_reserve, "
       "clearance_reserve)"},
      {R"({"clearance_reserve": -0.001})",
       "map.uncertainty.clearance_reserve: must not be negative"},
      {R"({"clearance_reserve": 150})",
       "map.uncertainty.clearance_reserve: must be at most 100 (m)"},
  };
  for (const auto& [text, message] : cases) {
    INFO(text);
    REQUIRE(errorOf(text) == message);
  }
}

TEST_CASE("box vertices: every sign combination, the disk inside the polygon",
          "[dynamics][uncertainty]") {
  const ParameterUncertainty u = issueBlock();
  const std::vector<ParameterDeviation> vertices = boxVertices(u);
  REQUIRE(vertices.size() == 32u * kComOffsetDirections);  // 5 scalars ± and 8 offset corners
  std::set<std::vector<double>> distinct;
  for (const ParameterDeviation& d : vertices) {
    distinct.insert({d.mass, d.com_height, d.com_offset_xi, d.com_offset_eta, d.yaw_inertia,
                     d.motor_c1, d.motor_c2});
    REQUIRE(std::abs(d.mass) == u.mass);
    REQUIRE(std::abs(d.motor_c1) == u.motor_c1);
    REQUIRE(std::hypot(d.com_offset_xi, d.com_offset_eta) ==
            Approx(u.com_offset / std::cos(kPi / kComOffsetDirections)));
  }
  REQUIRE(distinct.size() == vertices.size());
  // Zero tolerances contribute one value; the empty block is the nominal vehicle alone.
  ParameterUncertainty two;
  two.mass = 0.1;
  REQUIRE(boxVertices(two).size() == 2);
  REQUIRE(boxVertices(ParameterUncertainty{}).size() == 1);

  // Every sample lies in the box, and its offset inside the polygon: the edge normals are the
  // directions (2k + 1)π/8, at distance r from the centre.
  std::mt19937_64 rng(3);
  double largest_radius = 0;
  for (int k = 0; k < 20000; ++k) {
    const ParameterDeviation d = sampleDeviation(u, rng);
    REQUIRE(std::abs(d.mass) <= u.mass);
    REQUIRE(std::abs(d.com_height) <= u.com_height);
    REQUIRE(std::abs(d.yaw_inertia) <= u.yaw_inertia);
    REQUIRE(std::abs(d.motor_c1) <= u.motor_c1);
    REQUIRE(std::abs(d.motor_c2) <= u.motor_c2);
    const double radius = std::hypot(d.com_offset_xi, d.com_offset_eta);
    REQUIRE(radius <= u.com_offset);
    largest_radius = std::max(largest_radius, radius);
    for (int e = 0; e < kComOffsetDirections; ++e) {
      const double angle = (2 * e + 1) * kPi / kComOffsetDirections;
      REQUIRE(d.com_offset_xi * std::cos(angle) + d.com_offset_eta * std::sin(angle) <=
              u.com_offset * (1 + 1e-12));
    }
  }
  REQUIRE(largest_radius > 0.99 * u.com_offset);  // the samples reach the rim
}

TEST_CASE("rim vertices: the same scalar corners, the offset on the disk's rim",
          "[dynamics][uncertainty]") {
  const ParameterUncertainty u = issueBlock();
  const std::vector<ParameterDeviation> polygon = boxVertices(u);
  const std::vector<ParameterDeviation> rim = boxRimVertices(u);
  REQUIRE(rim.size() == polygon.size());
  const double shrink = std::cos(kPi / kComOffsetDirections);
  for (std::size_t k = 0; k < rim.size(); ++k) {
    REQUIRE(std::hypot(rim[k].com_offset_xi, rim[k].com_offset_eta) == Approx(u.com_offset));
    // The same direction as the polygon's corner, scaled onto the rim.
    REQUIRE(rim[k].com_offset_xi == Approx(polygon[k].com_offset_xi * shrink).margin(1e-15));
    REQUIRE(rim[k].com_offset_eta == Approx(polygon[k].com_offset_eta * shrink).margin(1e-15));
    REQUIRE(rim[k].mass == polygon[k].mass);
    REQUIRE(rim[k].motor_c2 == polygon[k].motor_c2);
  }
  ParameterUncertainty no_offset = u;
  no_offset.com_offset = 0;
  REQUIRE(boxRimVertices(no_offset).size() == 32u);
  REQUIRE(boxRimVertices(ParameterUncertainty{}).size() == 1);
}

TEST_CASE("perturbed parameters", "[dynamics][uncertainty]") {
  const VehicleParams nominal = paperSymmetricParams();
  ParameterDeviation d;
  d.mass = -0.1;
  d.com_height = 0.02;
  d.com_offset_xi = 0.003;
  d.com_offset_eta = -0.004;
  d.yaw_inertia = 0.1;
  d.motor_c1 = 0.05;
  d.motor_c2 = -0.1;
  const VehicleParams p = perturbedParams(nominal, d);
  REQUIRE(p.mass == Approx(2.7));
  REQUIRE(p.com_height == Approx(0.22));
  REQUIRE(p.com_offset_xi == Approx(0.003));
  REQUIRE(p.com_offset == Approx(-0.004));  // signed: the Vehicle takes it
  REQUIRE(p.yaw_inertia == Approx(0.055));
  REQUIRE(p.motor_c1 == Approx(0.0105));
  REQUIRE(p.motor_c2 == Approx(2.25e-4));
  REQUIRE(p.wheel_radius == nominal.wheel_radius);
  const Vehicle vehicle(p);
  // Statement 3 at the offset S: N sums to m g, and the moments about S vanish.
  const Vec3 N = vehicle.staticReactions();
  REQUIRE(N.sum() == Approx(p.mass * p.gravity));
  REQUIRE(N.dot(vehicle.contactXi()) == Approx(0).margin(1e-12));
  REQUIRE(N.dot(vehicle.contactEta()) == Approx(0).margin(1e-12));
}
