// The motor block (docs/model.md §13): the datasheet conversion against hand computation and
// against a simulation of the motor on its own shaft, the vehicle file's two motor forms, and the
// Robotino preset's figures.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/motor.hpp"
#include "omniplan/dynamics/simulate.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

using namespace omniplan;
using Catch::Matchers::Contains;

namespace {

const std::string kVehicles = std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles";

MotorDatasheet robotinoMotor() {  // the figures: Dunkermotoren GR 42x25, 16:1
  MotorDatasheet m;
  m.torque_constant = 0.0514;
  m.back_emf_constant = 0.0514;
  m.resistance = 5.95;
  m.gear_ratio = 16;
  return m;
}

// The motor on a test stand, wheel in the air: armature current i = (U − k_e ω_m)/R_a (inductance
// neglected), shaft torque k_t i − b ω_m, the wheel's own inertia behind the gear and the rotor's
// in front of it. Integrated on the motor side (RK4), independent of c1 and c2.
struct StandRun {
  double wheel_speed;     // rad/s after `duration`
  double initial_torque;  // N m at the wheel at zero speed
};
StandRun runOnStand(const MotorDatasheet& m, double wheel_inertia, double voltage,
                    double duration) {
  const double n = m.gear_ratio;
  auto wheel_torque = [&](double motor_speed) {
    const double current = (voltage - m.back_emf_constant * motor_speed) / m.resistance;
    return m.gear_efficiency * n * (m.torque_constant * current - m.viscous_friction * motor_speed);
  };
  // Rotor acceleration ω̇_m = n χ̈; the rotor's inertia J takes its torque before the gear.
  auto accel = [&](double motor_speed) {  // ω̇_m
    const double inertia_at_motor = m.rotor_inertia + wheel_inertia / (n * n);
    return wheel_torque(motor_speed) / n / inertia_at_motor;
  };
  double w = 0;
  const double dt = 1e-5;
  for (double t = 0; t < duration; t += dt) {
    const double k1 = accel(w), k2 = accel(w + dt / 2 * k1), k3 = accel(w + dt / 2 * k2),
                 k4 = accel(w + dt * k3);
    w += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return {w / n, wheel_torque(0)};
}

}  // namespace

TEST_CASE("motor constants from a datasheet match hand computation", "[motor]") {
  // Robotino 2: c1 = n k_t / R = 16 · 0.0514 / 5.95, c2 = n² k_t k_e / R = 256 · 0.0514² / 5.95.
  const MotorConstants k = motorConstants(robotinoMotor());
  CHECK(k.c1 == Approx(0.13822).epsilon(1e-4));
  CHECK(k.c2 == Approx(0.11367).epsilon(1e-4));
  CHECK(k.added_spin_inertia == 0);
  // Every term: η = 0.8, n = 10, k_t = 0.02, k_e = 0.021, R = 2, J = 1e-6, b = 1e-5:
  // c1 = 0.8·10·0.02/2 = 0.08, c2 = 0.8·100·(0.02·0.021/2 + 1e-5) = 0.0176, n²J = 1e-4.
  const MotorDatasheet full{0.02, 0.021, 2.0, 10.0, 0.8, 1e-6, 1e-5};
  const MotorConstants f = motorConstants(full);
  CHECK(f.c1 == Approx(0.08).epsilon(1e-12));
  CHECK(f.c2 == Approx(0.0176).epsilon(1e-12));
  CHECK(f.added_spin_inertia == Approx(1e-4).epsilon(1e-12));
  // At 24 V: stall torque 3.32 N m at the wheel, no-load 29.2 rad/s, 1.17 m/s at a 0.04 m rim.
  const WheelDriveFigures w = wheelDriveFigures(k.c1, k.c2, 0.040, 24);
  CHECK(w.stall_torque == Approx(3.317).epsilon(1e-3));
  CHECK(w.no_load_speed == Approx(24 / (16 * 0.0514)).epsilon(1e-12));
  CHECK(w.no_load_rim_speed == Approx(1.167).epsilon(1e-3));
  CHECK(std::isinf(wheelDriveFigures(1, 0, 0.04, 24).no_load_speed));
}

TEST_CASE("a wheel on a stand reaches the no-load speed and starts at the stall torque",
          "[motor]") {
  MotorDatasheet m = robotinoMotor();
  m.rotor_inertia = 7.1e-6;
  const double wheel_inertia = 2e-4, voltage = 24;
  const MotorConstants k = motorConstants(m);
  // Time constant (λ² + n²J)/c2 ≈ 0.018 s: after 0.5 s the speed is settled to < 1e-10.
  const StandRun run = runOnStand(m, wheel_inertia, voltage, 0.5);
  CHECK(run.wheel_speed == Approx(voltage / (m.gear_ratio * m.back_emf_constant)).epsilon(1e-9));
  CHECK(run.wheel_speed ==
        Approx(wheelDriveFigures(k.c1, k.c2, 0.04, voltage).no_load_speed).epsilon(1e-9));
  CHECK(run.initial_torque == Approx(k.c1 * voltage).epsilon(1e-12));
  // With friction and a lossy gear the stand settles where c1 U = c2 χ̇.
  m.viscous_friction = 2e-5;
  m.gear_efficiency = 0.7;
  const MotorConstants lossy = motorConstants(m);
  // (Time constant (λ² + n²J/η)/c2 ≈ 0.034 s: 1.5 s settles it to < 1e-15.)
  CHECK(runOnStand(m, wheel_inertia, voltage, 1.5).wheel_speed ==
        Approx(lossy.c1 * voltage / lossy.c2).epsilon(1e-9));
}

TEST_CASE("the Robotino preset spins in place at the motors' no-load speed", "[motor]") {
  // Equal voltages on the ground: a pure rotation whose steady state has c1 Σᵀ U = c2 ΣᵀΣ v,
  // i.e. every wheel at χ̇ = c1 U / c2 = U / (n k_e): the model's simulator, not the stand.
  const Vehicle robotino = loadVehicle(kVehicles + "/robotino2.json");
  REQUIRE(robotino.motor());
  SimulationOptions options;
  options.t_end = 2.0;
  options.sample_interval = 2.0;
  const SimulationResult r =
      simulate(robotino, SimState::Zero(), 0.0, constantControl(Vec3::Constant(24.0)), {}, options);
  const Vec3 v = r.states.back().segment<3>(3);
  const Vec3 wheel_rates = robotino.sigma() * v;
  INFO("wheel rates " << wheel_rates.transpose());
  CHECK((wheel_rates.array() - 24 / (16 * 0.0514)).abs().maxCoeff() < 1e-6);
  CHECK(std::hypot(v(0), v(1)) < 1e-9);
}

TEST_CASE("a vehicle file gives exactly one of the two motor forms", "[motor]") {
  const nlohmann::json preset = json_fields::readFile(kVehicles + "/robotino2.json", "vehicle");
  // The file form is kept as given; the model's form has the derived constants.
  const VehicleParams given = vehicleParamsFromJson(preset);
  REQUIRE(given.motor);
  CHECK(given.motor_c1 == 0);
  const Vehicle vehicle(given);
  CHECK(vehicle.params().motor_c1 == Approx(0.13822).epsilon(1e-4));
  CHECK_FALSE(vehicle.params().motor);
  CHECK(vehicle.params().wheel_spin_inertia == Approx(2e-4 + 256 * 7.1e-6).epsilon(1e-12));
  CHECK(vehicleParamsToJson(vehicle.givenParams()) == vehicleParamsToJson(given));
  // The derived form is the same vehicle again (no rotor inertia added twice).
  const Vehicle again(vehicle.params());
  CHECK(again.CN() == vehicle.CN());
  CHECK(again.Bv() == vehicle.Bv());
  CHECK(again.kinetic() == vehicle.kinetic());

  auto refused = [](const nlohmann::json& j) {
    try {
      vehicleFromJson(j);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  nlohmann::json both = preset;
  both["motor_c1"] = 0.1;
  CHECK(refused(both) ==
        "vehicle.motor: give either the motor block or motor_c1 and motor_c2, not both");
  nlohmann::json neither = preset;
  neither.erase("motor");
  CHECK(refused(neither) == "vehicle.motor_c1: missing");
  nlohmann::json j = preset;
  j["motor"]["gear_ratoi"] = 19;
  CHECK_THAT(refused(j), Contains("vehicle.motor.gear_ratoi: unknown field"));
  j = preset;
  j["motor"].erase("resistance");
  CHECK(refused(j) == "vehicle.motor.resistance: missing");
  j = preset;
  j["motor"]["resistance"] = 0;
  CHECK(refused(j) == "vehicle.motor.resistance: must be positive");
  j = preset;
  j["motor"]["gear_efficiency"] = 1.2;
  CHECK(refused(j) == "vehicle.motor.gear_efficiency: must be in (0, 1]");
  j = preset;
  j["motor"]["rotor_inertia"] = -1e-6;
  CHECK(refused(j) == "vehicle.motor.rotor_inertia: must not be negative");
  // Each value in range, the product out of c1's: named at the block.
  j = preset;
  j["motor"]["torque_constant"] = 100;
  j["motor"]["gear_ratio"] = 1e4;
  j["motor"]["resistance"] = 1e-4;
  CHECK_THAT(refused(j), Contains("vehicle.motor: gives c1 = 1e+10 N m/V, outside [1e-06, 10000]"));
  // Defaults: efficiency 1, no rotor inertia, no friction.
  j = preset;
  j["motor"].erase("gear_efficiency");
  j["motor"].erase("rotor_inertia");
  j["motor"].erase("viscous_friction");
  const VehicleParams defaults = vehicleParamsFromJson(j);
  CHECK(defaults.motor->gear_efficiency == 1);
  CHECK(defaults.motor->rotor_inertia == 0);
  CHECK(defaults.motor->viscous_friction == 0);
  j["description"] = 3;
  CHECK(refused(j) == "vehicle.description: must be a string");
}
