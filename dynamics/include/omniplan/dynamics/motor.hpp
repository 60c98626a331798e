#pragma once
// A wheel's DC motor and gearbox from its datasheet (docs/model.md §13): the paper's constants
// c1, c2 and the spin inertia the rotor adds at the wheel. SI units throughout.
#include <string>

namespace omniplan {

struct MotorDatasheet {
  double torque_constant = 0;    // k_t [N m/A]
  double back_emf_constant = 0;  // k_e [V s/rad]
  double resistance = 0;         // armature resistance R_a [Ω]
  double gear_ratio = 0;         // n: motor turns per wheel turn
  double gear_efficiency = 1;    // η ∈ (0, 1]
  double rotor_inertia = 0;      // J [kg m²], about the motor shaft
  double viscous_friction = 0;   // b [N m s], motor side
};

// What the motor gives at the wheel: torque c1 U − c2 φ̇ and the reflected rotor inertia.
struct MotorConstants {
  double c1 = 0;                  // η n k_t / R_a [N m/V]
  double c2 = 0;                  // η n² (k_t k_e / R_a + b) [N m s]
  double added_spin_inertia = 0;  // n² J [kg m²], added to the wheel's λ²
};

// Throws InputError("<path>.<field>", reason) for a value out of its range.
void validateMotor(const MotorDatasheet& motor, const std::string& path = "vehicle.motor");
// The constants of a validated datasheet (validates first).
MotorConstants motorConstants(const MotorDatasheet& motor);

// Wheel figures at supply voltage U [V] for a wheel of radius R [m], from c1 and c2:
// stall torque c1 U [N m], no-load speed c1 U / c2 [rad/s] (∞ for c2 = 0).
struct WheelDriveFigures {
  double stall_torque = 0;       // N m at the wheel
  double stall_force = 0;        // N at the rim: stall_torque / R
  double no_load_speed = 0;      // rad/s of the wheel
  double no_load_rim_speed = 0;  // m/s at the rim
};
WheelDriveFigures wheelDriveFigures(double c1, double c2, double wheel_radius, double voltage);

}  // namespace omniplan
