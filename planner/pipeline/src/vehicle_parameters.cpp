// The parameters of `omniplan sweep` (docs/design.md §1.1): "NAME=LO:HI:N" and the keys of a
// vehicle file that such a NAME may set. The vehicle is edited as JSON, so that the loader's
// checks and messages apply to every swept vehicle unchanged.
#include <fmt/core.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/planner/vehicle_sweep.hpp"

namespace omniplan {

using nlohmann::json;

namespace {

InputError paramError(const std::string& reason) {
  return InputError::option("param", reason);
}

// A finite number, the whole of `text`.
bool parseNumber(const std::string& text, double& out) {
  if (text.empty() || text.find_first_of(" \t") != std::string::npos) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(text.c_str(), &end);
  return *end == '\0' && errno != ERANGE && std::isfinite(out);
}

// A whole number in [1, kMaxSweepValues], decimal digits only.
bool parseCount(const std::string& text, int& out) {
  if (text.empty() || text.size() > 6 || text.find_first_not_of("0123456789") != std::string::npos)
    return false;
  out = std::stoi(text);
  return out >= 1 && out <= kMaxSweepValues;
}

// The number-valued keys of a JSON object, in its order.
std::vector<std::string> numberKeys(const json& object) {
  std::vector<std::string> keys;
  if (!object.is_object()) return keys;
  for (const auto& [key, value] : object.items())
    if (value.is_number()) keys.push_back(key);
  return keys;
}

bool contains(const std::vector<std::string>& keys, const std::string& key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

// The objects whose key `key` the parameter `name` sets, or none when it names no parameter.
struct ParameterTarget {
  std::vector<json*> objects;
  std::string key;
};

ParameterTarget targetOf(json& vehicle, const std::string& name) {
  ParameterTarget t;
  const std::size_t dot = name.find('.');
  if (dot == std::string::npos) {  // a top-level number
    if (contains(numberKeys(vehicle), name)) t.objects.push_back(&vehicle);
    t.key = name;
    return t;
  }
  const std::string block = name.substr(0, dot);
  t.key = name.substr(dot + 1);
  json* wheels = vehicle.contains("wheels") ? &vehicle["wheels"] : nullptr;
  if (block == "wheels" && wheels && wheels->is_array()) {
    for (json& wheel : *wheels)
      if (contains(numberKeys(wheel), t.key)) t.objects.push_back(&wheel);
    if (t.objects.size() != wheels->size()) t.objects.clear();
  } else if (block.size() == 9 && block.rfind("wheels[", 0) == 0 && block[8] == ']' &&
             std::isdigit(static_cast<unsigned char>(block[7])) && wheels && wheels->is_array()) {
    const std::size_t i = static_cast<std::size_t>(block[7] - '0');
    if (i < wheels->size() && contains(numberKeys((*wheels)[i]), t.key))
      t.objects.push_back(&(*wheels)[i]);
  } else if (block == "motor") {
    if (!vehicle.contains("motor") || !vehicle["motor"].is_object())
      throw paramError("'" + name +
                       "': the vehicle has no motor block (its c1 and c2 are given as "
                       "motor_c1 and motor_c2)");
    if (contains(numberKeys(vehicle["motor"]), t.key)) t.objects.push_back(&vehicle["motor"]);
  }
  return t;
}

}  // namespace

std::vector<double> SweepParameter::values() const {
  std::vector<double> out;
  // Inside, rounded to 15 significant digits: 0:0.15:4 gives 0.05, not 0.049999999999999996
  // (the spacing stays even to 1e-15 relative); LO and HI exactly as given.
  for (int k = 0; k < count; ++k) {
    const double inside = low + (high - low) * k / (count - 1.0);
    out.push_back(k == 0           ? low
                  : k + 1 == count ? high
                                   : std::strtod(fmt::format("{:.15g}", inside).c_str(), nullptr));
  }
  return out;
}

SweepParameter parseSweepParameter(const std::string& text) {
  const std::string expected =
      "must be NAME=LO:HI:N (a vehicle key, two finite numbers and a whole number N >= 1), is '" +
      text + "'";
  const std::size_t equals = text.find('=');
  if (equals == std::string::npos || equals == 0) throw paramError(expected);
  SweepParameter p;
  p.name = text.substr(0, equals);
  const std::string range = text.substr(equals + 1);
  const std::size_t c1 = range.find(':');
  const std::size_t c2 = c1 == std::string::npos ? c1 : range.find(':', c1 + 1);
  if (c2 == std::string::npos || range.find(':', c2 + 1) != std::string::npos)
    throw paramError(expected);
  if (!parseNumber(range.substr(0, c1), p.low) ||
      !parseNumber(range.substr(c1 + 1, c2 - c1 - 1), p.high))
    throw paramError(expected);
  if (!parseCount(range.substr(c2 + 1), p.count))
    throw paramError("'" + text + "': N must be a whole number in [1, " +
                     std::to_string(kMaxSweepValues) + "]");
  if (p.count == 1 && p.high != p.low)
    throw paramError("'" + text + "': with N = 1 the one value is LO, so HI must equal LO");
  if (p.count > 1 && !(p.low < p.high)) throw paramError("'" + text + "': LO must be below HI");
  return p;
}

std::vector<std::string> vehicleParameterNames(const json& vehicle) {
  std::vector<std::string> names = numberKeys(vehicle);
  if (vehicle.contains("wheels") && vehicle["wheels"].is_array() && !vehicle["wheels"].empty()) {
    const std::vector<std::string> wheel_keys = numberKeys(vehicle["wheels"][0]);
    for (const std::string& key : wheel_keys) names.push_back("wheels." + key);
    for (std::size_t i = 0; i < vehicle["wheels"].size(); ++i)
      for (const std::string& key : wheel_keys)
        names.push_back("wheels[" + std::to_string(i) + "]." + key);
  }
  if (vehicle.contains("motor"))
    for (const std::string& key : numberKeys(vehicle["motor"])) names.push_back("motor." + key);
  return names;
}

std::string vehicleParameterUnit(const std::string& name) {
  static const std::map<std::string, std::string> units = {
      {"mass", "kg"},
      {"com_height", "m"},
      {"com_offset", "m"},
      {"wheel_radius", "m"},
      {"yaw_inertia", "kg m^2"},
      {"wheel_spin_inertia", "kg m^2"},
      {"motor_c1", "N m/V"},
      {"motor_c2", "N m s"},
      {"gravity", "m/s^2"},
      {"footprint_radius", "m"},
      {"distance", "m"},
      {"position_angle", "rad"},
      {"axle_angle", "rad"},
      {"roller_angle", "rad"},
      {"torque_constant", "N m/A"},
      {"back_emf_constant", "V s/rad"},
      {"resistance", "Ohm"},
      {"rotor_inertia", "kg m^2"},
      {"viscous_friction", "N m s"},
  };
  // wheels.distance and wheels[1].distance are a wheel's distance, motor.resistance the motor's;
  // gear_ratio and gear_efficiency have no unit.
  const std::size_t dot = name.rfind('.');
  const bool block = name.rfind("wheels", 0) == 0 || name.rfind("motor.", 0) == 0;
  const std::string key = block && dot != std::string::npos ? name.substr(dot + 1) : name;
  const auto found = units.find(key);
  return found == units.end() ? "" : found->second;
}

void setVehicleParameter(json& vehicle, const std::string& name, double value) {
  const ParameterTarget target = targetOf(vehicle, name);
  if (target.objects.empty()) {
    std::vector<std::string> top = numberKeys(vehicle);
    std::string known = joined(top);
    if (vehicle.contains("wheels") && vehicle["wheels"].is_array() && !vehicle["wheels"].empty())
      known += "; wheels.KEY (every wheel) or wheels[0..2].KEY with KEY one of " +
               joined(numberKeys(vehicle["wheels"][0]));
    if (vehicle.contains("motor"))
      known += "; motor.KEY with KEY one of " + joined(numberKeys(vehicle["motor"]));
    throw paramError("'" + name + "' is no number of the vehicle file (known: " + known + ")");
  }
  for (json* object : target.objects) (*object)[target.key] = value;
}

}  // namespace omniplan
