// omniplan vehicle VEHICLE.json | --map MAP: the derived matrices, det A, the motor's constants and
// figures at the rim, and the static margin.
#include <iomanip>
#include <iostream>
#include <optional>

#include "commands.hpp"
#include "omniplan/constraints/static_condition.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/motor.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

namespace omniplan::cli {
namespace {

struct VehicleOptions {
  std::string file;
  std::string map;                // a map's vehicle (and its voltage limit) instead of `file`
  std::optional<double> voltage;  // U [V] of the figures at the rim (default: the map's, or 24)
  bool json = false;
};

constexpr double kDefaultVoltage = 24;  // V: a common battery, when no map gives a limit

void printMotor(const Vehicle& vehicle, double voltage, const WheelDriveFigures& f) {
  const VehicleParams& p = vehicle.params();
  if (const auto& m = vehicle.motor())
    std::cout << "motor (datasheet): k_t = " << m->torque_constant
              << " N m/A, k_e = " << m->back_emf_constant << " V s/rad, R_a = " << m->resistance
              << " ohm, gear n = " << m->gear_ratio << ", efficiency " << m->gear_efficiency
              << ", rotor J = " << m->rotor_inertia << " kg m^2, b = " << m->viscous_friction
              << " N m s\n";
  std::cout << "motor c1 = " << p.motor_c1 << " N m/V, c2 = " << p.motor_c2
            << " N m s, wheel spin inertia lambda^2 = " << p.wheel_spin_inertia << " kg m^2"
            << (vehicle.motor() ? " (derived)" : "") << "\n";
  std::cout << "at " << voltage << " V: stall torque " << f.stall_torque << " N m per wheel ("
            << f.stall_force << " N at the rim), no-load speed " << f.no_load_speed << " rad/s ("
            << f.no_load_rim_speed << " m/s at the rim)\n";
}

void printMatrix(const char* name, const Mat3& m) {
  std::cout << name << " =\n";
  for (int i = 0; i < 3; ++i) {
    std::cout << "  ";
    for (int j = 0; j < 3; ++j) std::cout << std::setw(15) << m(i, j);
    std::cout << "\n";
  }
}

void printVector(const char* name, const Vec3& v) {
  std::cout << name << " = [" << v(0) << ", " << v(1) << ", " << v(2) << "]\n";
}

int runVehicle(const VehicleOptions& o) {
  if (o.file.empty() == o.map.empty())
    throw InputError::option("--map", "give a VEHICLE file or --map MAP, one of the two");
  std::optional<Map> map;
  if (!o.map.empty()) {
    MapOverrideArguments none;
    map = loadMapWith(o.map, none);
  }
  const Vehicle vehicle = map ? *map->vehicle : loadVehicle(o.file);
  const double voltage = o.voltage.value_or(map ? map->limits.voltage : kDefaultVoltage);
  const StaticCondition rest(vehicle, 0.0);
  const VehicleParams& p = vehicle.params();
  const WheelDriveFigures drive =
      wheelDriveFigures(p.motor_c1, p.motor_c2, p.wheel_radius, voltage);
  namespace jf = json_fields;
  if (o.json) {
    nlohmann::json j = {{"name", vehicle.params().name},
                        {"det_A", vehicle.supportDeterminant()},
                        {"A", jf::toJson(vehicle.supportMatrix())},
                        {"Sigma", jf::toJson(vehicle.sigma())},
                        {"K", jf::toJson(vehicle.kinetic())},
                        {"Av", jf::toJson(vehicle.Av())},
                        {"Bv", jf::toJson(vehicle.Bv())},
                        {"Cv", jf::toJson(vehicle.Cv())},
                        {"AN", jf::toJson(vehicle.AN())},
                        {"BN", jf::toJson(vehicle.BN())},
                        {"CN", jf::toJson(vehicle.CN())},
                        {"DN", jf::toJson(vehicle.DN())},
                        {"static_reactions", jf::toJson(rest.reactions())},
                        {"static_margin", rest.minValue()},
                        {"statically_stable", rest.holds()},
                        {"motor_c1", p.motor_c1},
                        {"motor_c2", p.motor_c2},
                        {"wheel_spin_inertia", p.wheel_spin_inertia},
                        {"voltage", voltage},
                        {"stall_torque", drive.stall_torque},
                        {"stall_force", drive.stall_force},
                        {"no_load_speed", drive.no_load_speed},
                        {"no_load_rim_speed", drive.no_load_rim_speed}};
    if (vehicle.motor()) j["motor"] = motorToJson(*vehicle.motor());
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::cout << std::setprecision(8);
  std::cout << "vehicle " << vehicle.params().name << "\n";
  printMotor(vehicle, voltage, drive);
  std::cout << "det A = " << vehicle.supportDeterminant() << " m^2\n";
  printMatrix("A (support)", vehicle.supportMatrix());
  printMatrix("Sigma (chi_dot = Sigma v)", vehicle.sigma());
  printMatrix("K (kinetic)", vehicle.kinetic());
  printMatrix("A^v", vehicle.Av());
  printMatrix("B^v", vehicle.Bv());
  printMatrix("C^v", vehicle.Cv());
  printMatrix("A^N", vehicle.AN());
  printMatrix("B^N", vehicle.BN());
  printMatrix("C^N", vehicle.CN());
  printVector("D^N", vehicle.DN());
  printVector("static reactions D^N g [N]", rest.reactions());
  std::cout << "static margin min_i d_i g = " << rest.minValue() << " N"
            << (rest.holds() ? "" : "  (centre of mass outside the support triangle!)") << "\n";
  return kOk;
}

}  // namespace

void addVehicleCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<VehicleOptions>();
  CLI::App* sub =
      app.add_subcommand("vehicle", "Derived matrices, det A and static margin of a vehicle");
  sub->add_option("VEHICLE", opts->file, "vehicle JSON file (or --map)");
  sub->add_option("--map", opts->map,
                  "the vehicle of this map file or shipped map, and its voltage");
  sub->add_option("--voltage", opts->voltage,
                  "U [V] of the stall force and no-load speed (default: the map's limit, or 24)")
      ->check(CLI::Range(1e-3, 1e4));
  sub->add_flag("--json", opts->json, "print one JSON object");
  sub->callback([opts, &run] { run = [opts] { return runVehicle(*opts); }; });
}

}  // namespace omniplan::cli
