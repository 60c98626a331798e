#include "omniplan/dynamics/parameter_uncertainty.hpp"

#include <cmath>
#include <utility>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/json_fields.hpp"

namespace omniplan {

namespace jf = json_fields;
using nlohmann::json;

bool ParameterUncertainty::empty() const {
  return mass == 0 && com_height == 0 && com_offset == 0 && yaw_inertia == 0 && motor_c1 == 0 &&
         motor_c2 == 0;
}

double voltageReserve(const ParameterUncertainty& u, double voltage_limit) {
  return u.voltage_reserve ? *u.voltage_reserve : kDefaultVoltageReserveFraction * voltage_limit;
}

VehicleParams perturbedParams(const VehicleParams& nominal, const ParameterDeviation& d) {
  VehicleParams p = nominal;
  p.mass *= 1 + d.mass;
  p.com_height += d.com_height;
  p.com_offset_xi += d.com_offset_xi;
  p.com_offset += d.com_offset_eta;
  p.yaw_inertia *= 1 + d.yaw_inertia;
  p.motor_c1 *= 1 + d.motor_c1;
  p.motor_c2 *= 1 + d.motor_c2;
  return p;
}

namespace {
// {−t, +t}, or {0} for t = 0.
std::vector<double> corners(double t) {
  if (t == 0) return {0.0};
  return {-t, t};
}

using Offsets = std::vector<std::pair<double, double>>;  // (ξ, η)

// `directions` points on the circle of `radius` about the nominal S, the first on +ξ.
Offsets circleOffsets(double radius, int directions) {
  Offsets offsets;
  for (int k = 0; k < directions; ++k) {
    const double angle = 2 * kPi * k / directions;
    offsets.emplace_back(radius * std::cos(angle), radius * std::sin(angle));
  }
  return offsets;
}

// Every ± combination of the non-zero scalar tolerances, each with every offset of `offsets`.
std::vector<ParameterDeviation> scalarCornersTimes(const ParameterUncertainty& u,
                                                   const Offsets& offsets) {
  std::vector<ParameterDeviation> vertices;
  for (double mass : corners(u.mass))
    for (double height : corners(u.com_height))
      for (double yaw : corners(u.yaw_inertia))
        for (double c1 : corners(u.motor_c1))
          for (double c2 : corners(u.motor_c2))
            for (const auto& [xi, eta] : offsets)
              vertices.push_back({mass, height, xi, eta, yaw, c1, c2});
  return vertices;
}

const Offsets kNoOffset = {{0.0, 0.0}};
}  // namespace

std::vector<ParameterDeviation> boxVertices(const ParameterUncertainty& u) {
  if (u.com_offset == 0) return scalarCornersTimes(u, kNoOffset);
  return scalarCornersTimes(
      u, circleOffsets(u.com_offset / std::cos(kPi / kComOffsetDirections), kComOffsetDirections));
}

std::vector<ParameterDeviation> boxRimVertices(const ParameterUncertainty& u) {
  if (u.com_offset == 0) return scalarCornersTimes(u, kNoOffset);
  return scalarCornersTimes(u, circleOffsets(u.com_offset, kComOffsetDirections));
}

std::vector<ParameterDeviation> boxCornersOnRim(const ParameterUncertainty& u, int directions) {
  Offsets offsets = kNoOffset;  // the centre, then the rim
  if (u.com_offset > 0) {
    const Offsets rim = circleOffsets(u.com_offset, directions);
    offsets.insert(offsets.end(), rim.begin(), rim.end());
  }
  return scalarCornersTimes(u, offsets);
}

ParameterDeviation sampleDeviation(const ParameterUncertainty& u, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0), fraction(0.0, 1.0);
  ParameterDeviation d;
  d.mass = u.mass * unit(rng);
  d.com_height = u.com_height * unit(rng);
  d.yaw_inertia = u.yaw_inertia * unit(rng);
  d.motor_c1 = u.motor_c1 * unit(rng);
  d.motor_c2 = u.motor_c2 * unit(rng);
  // Uniform by area: radius r √s.
  const double radius = u.com_offset * std::sqrt(fraction(rng));
  const double angle = 2 * kPi * fraction(rng);
  d.com_offset_xi = radius * std::cos(angle);
  d.com_offset_eta = radius * std::sin(angle);
  return d;
}

ParameterUncertainty parseUncertainty(const json& j, const std::string& field_path) {
  jf::requireObject(j, field_path);
  jf::requireKnownKeys(
      j, field_path,
      {"mass", "com_height", "com_offset", "yaw_inertia", "motor_c1", "motor_c2", "voltage_reserve",
       "reaction_reserve", "friction_reserve", "clearance_reserve"});
  ParameterUncertainty u;
  auto length = [&](const char* key, double& out) {
    if (!jf::has(j, key)) return;
    const std::string path = jf::join(field_path, key);
    out = jf::nonNegative(j[key], path);
    if (out > 100) throw InputError(path, "must be at most 100 (m)");
  };
  auto relative = [&](const char* key, double& out) {
    if (!jf::has(j, key)) return;
    const std::string path = jf::join(field_path, key);
    out = jf::nonNegative(j[key], path);
    if (!(out < 1)) throw InputError(path, "must be below 1 (a relative tolerance)");
  };
  relative("mass", u.mass);
  length("com_height", u.com_height);
  length("com_offset", u.com_offset);
  relative("yaw_inertia", u.yaw_inertia);
  relative("motor_c1", u.motor_c1);
  relative("motor_c2", u.motor_c2);
  if (jf::has(j, "voltage_reserve"))
    u.voltage_reserve =
        jf::nonNegative(j["voltage_reserve"], jf::join(field_path, "voltage_reserve"));
  // The closed-loop reserves of the robust rows (docs/robust.md §5): any number ≥ 0 (δ_μ < μ is
  // the map loader's check).
  for (const auto& [key, out] : {std::pair{"reaction_reserve", &u.reaction_reserve},
                                 std::pair{"friction_reserve", &u.friction_reserve}})
    if (jf::has(j, key)) *out = jf::nonNegative(j[key], jf::join(field_path, key));
  length("clearance_reserve", u.clearance_reserve);
  return u;
}

json toJson(const ParameterUncertainty& u) {
  json j = {{"mass", u.mass},
            {"com_height", u.com_height},
            {"com_offset", u.com_offset},
            {"yaw_inertia", u.yaw_inertia},
            {"motor_c1", u.motor_c1},
            {"motor_c2", u.motor_c2}};
  if (u.voltage_reserve) j["voltage_reserve"] = *u.voltage_reserve;
  if (u.reaction_reserve != 0) j["reaction_reserve"] = u.reaction_reserve;
  if (u.friction_reserve != 0) j["friction_reserve"] = u.friction_reserve;
  if (u.clearance_reserve != 0) j["clearance_reserve"] = u.clearance_reserve;
  return j;
}

}  // namespace omniplan
