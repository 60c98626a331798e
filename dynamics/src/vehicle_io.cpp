#include "omniplan/dynamics/vehicle_io.hpp"

#include "omniplan/dynamics/json_fields.hpp"

namespace omniplan {

using nlohmann::json;
namespace jf = json_fields;

namespace {
// The keys of a vehicle object and of each wheel (maps/schema/vehicle.schema.json says
// additionalProperties: false; a new key is added here, in the schema and in docs/formats.md).
const jf::KeyList kVehicleKeys = {"name",         "mass",        "com_height",         "com_offset",
                                  "wheel_radius", "yaw_inertia", "wheel_spin_inertia", "motor_c1",
                                  "motor_c2",     "gravity",     "footprint_radius",   "wheels",
                                  "motor",        "description", "com_offset_xi"};
const jf::KeyList kWheelKeys = {"distance", "position_angle", "axle_angle", "roller_angle"};
const jf::KeyList kMotorKeys = {"torque_constant", "back_emf_constant", "resistance",
                                "gear_ratio",      "gear_efficiency",   "rotor_inertia",
                                "viscous_friction"};

MotorDatasheet motorFromJson(const json& j, const std::string& path) {
  jf::requireObject(j, path);
  jf::requireKnownKeys(j, path, kMotorKeys);
  MotorDatasheet m;
  auto num = [&](const char* key, double& out) { out = jf::memberNumber(j, path, key); };
  num("torque_constant", m.torque_constant);
  num("back_emf_constant", m.back_emf_constant);
  num("resistance", m.resistance);
  num("gear_ratio", m.gear_ratio);
  if (jf::has(j, "gear_efficiency")) num("gear_efficiency", m.gear_efficiency);
  if (jf::has(j, "rotor_inertia")) num("rotor_inertia", m.rotor_inertia);
  if (jf::has(j, "viscous_friction")) num("viscous_friction", m.viscous_friction);
  validateMotor(m, path);
  return m;
}

}  // namespace

VehicleParams vehicleParamsFromJson(const json& j, const std::string& path) {
  jf::requireObject(j, path);
  jf::requireKnownKeys(j, path, kVehicleKeys);
  VehicleParams p;
  p.name = jf::string(jf::member(j, path, "name"), jf::join(path, "name"));
  // For people only (a preset's sources and assumptions): checked, not kept.
  if (jf::has(j, "description")) jf::string(j["description"], jf::join(path, "description"));
  auto num = [&](const char* key, double& out) { out = jf::memberNumber(j, path, key); };
  num("mass", p.mass);
  num("com_height", p.com_height);
  num("com_offset", p.com_offset);
  // |QS| along Qη in the file (docs/model.md §1); the Vehicle accepts either sign (perturbations).
  if (p.com_offset < 0) throw InputError(jf::join(path, "com_offset"), "must not be negative");
  if (jf::has(j, "com_offset_xi")) num("com_offset_xi", p.com_offset_xi);
  num("wheel_radius", p.wheel_radius);
  num("yaw_inertia", p.yaw_inertia);
  num("wheel_spin_inertia", p.wheel_spin_inertia);
  // Exactly one of the two motor forms (docs/formats.md §1).
  if (jf::has(j, "motor")) {
    if (jf::has(j, "motor_c1") || jf::has(j, "motor_c2"))
      throw InputError(jf::join(path, "motor"),
                       "give either the motor block or motor_c1 and motor_c2, not both");
    p.motor = motorFromJson(j["motor"], jf::join(path, "motor"));
  } else {
    num("motor_c1", p.motor_c1);
    num("motor_c2", p.motor_c2);
  }
  num("gravity", p.gravity);
  num("footprint_radius", p.footprint_radius);
  const std::string wheels_path = jf::join(path, "wheels");
  const json& wheels = jf::member(j, path, "wheels");
  if (!wheels.is_array()) throw InputError(wheels_path, "must be an array");
  if (wheels.size() != 3)
    throw InputError(wheels_path,
                     "must list exactly 3 wheels, has " + std::to_string(wheels.size()));
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string wp = jf::index(wheels_path, i);
    const json& w = wheels[i];
    jf::requireObject(w, wp);
    jf::requireKnownKeys(w, wp, kWheelKeys);
    p.wheels[i].distance = jf::memberNumber(w, wp, "distance");
    p.wheels[i].position_angle = jf::memberNumber(w, wp, "position_angle");
    p.wheels[i].axle_angle = jf::memberNumber(w, wp, "axle_angle");
    p.wheels[i].roller_angle = jf::memberNumber(w, wp, "roller_angle");
  }
  return p;
}

json motorToJson(const MotorDatasheet& m) {
  return {{"torque_constant", m.torque_constant},
          {"back_emf_constant", m.back_emf_constant},
          {"resistance", m.resistance},
          {"gear_ratio", m.gear_ratio},
          {"gear_efficiency", m.gear_efficiency},
          {"rotor_inertia", m.rotor_inertia},
          {"viscous_friction", m.viscous_friction}};
}

json vehicleParamsToJson(const VehicleParams& p) {
  json wheels = json::array();
  for (const WheelParams& w : p.wheels)
    wheels.push_back({{"distance", w.distance},
                      {"position_angle", w.position_angle},
                      {"axle_angle", w.axle_angle},
                      {"roller_angle", w.roller_angle}});
  json j = {{"name", p.name},
            {"mass", p.mass},
            {"com_height", p.com_height},
            {"com_offset", p.com_offset},
            {"wheel_radius", p.wheel_radius},
            {"yaw_inertia", p.yaw_inertia},
            {"wheel_spin_inertia", p.wheel_spin_inertia},
            {"gravity", p.gravity},
            {"footprint_radius", p.footprint_radius},
            {"wheels", wheels}};
  if (p.motor) {
    j["motor"] = motorToJson(*p.motor);
  } else {
    j["motor_c1"] = p.motor_c1;
    j["motor_c2"] = p.motor_c2;
  }
  // Written only when set, so that files of today's vehicles stay byte-identical.
  if (p.com_offset_xi != 0) j["com_offset_xi"] = p.com_offset_xi;
  return j;
}

namespace {
// Vehicle's own validation names fields "vehicle.<x>"; re-root them under `path`.
Vehicle buildUnder(const VehicleParams& p, const std::string& path) {
  try {
    return Vehicle(p);
  } catch (const InputError& e) {
    std::string field = e.field();
    if (path != "vehicle" && field.rfind("vehicle", 0) == 0) field = path + field.substr(7);
    const std::string what = e.what();
    throw InputError(field, what.substr(e.field().size() + 2));
  }
}
}  // namespace

Vehicle vehicleFromJson(const json& j, const std::string& path) {
  return buildUnder(vehicleParamsFromJson(j, path), path);
}

Vehicle loadVehicle(const std::string& filename) {
  return vehicleFromJson(jf::readFile(filename, "vehicle"), "vehicle");
}

}  // namespace omniplan
