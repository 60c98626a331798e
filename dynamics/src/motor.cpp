#include "omniplan/dynamics/motor.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "omniplan/dynamics/error.hpp"

namespace omniplan {
namespace {

std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

// Ranges wide enough for any DC gearmotor from a hobby servo to a transporter's hub drive, narrow
// enough that c1 and c2 stay in the vehicle file's ranges (SI units, docs/formats.md §1).
void requirePositiveIn(double x, double lo, double hi, const std::string& field) {
  if (!std::isfinite(x)) throw InputError(field, "must be finite");
  if (!(x > 0)) throw InputError(field, "must be positive");
  if (x < lo || x > hi)
    throw InputError(field, "must be in [" + number(lo) + ", " + number(hi) + "] (SI units)");
}

void requireNonNegativeAtMost(double x, double hi, const std::string& field) {
  if (!std::isfinite(x)) throw InputError(field, "must be finite");
  if (x < 0) throw InputError(field, "must not be negative");
  if (x > hi) throw InputError(field, "must be at most " + number(hi) + " (SI units)");
}

}  // namespace

void validateMotor(const MotorDatasheet& m, const std::string& path) {
  requirePositiveIn(m.torque_constant, 1e-5, 100, path + ".torque_constant");
  requirePositiveIn(m.back_emf_constant, 1e-5, 100, path + ".back_emf_constant");
  requirePositiveIn(m.resistance, 1e-4, 1e4, path + ".resistance");
  requirePositiveIn(m.gear_ratio, 1e-2, 1e4, path + ".gear_ratio");
  if (!std::isfinite(m.gear_efficiency))
    throw InputError(path + ".gear_efficiency", "must be finite");
  if (!(m.gear_efficiency > 0 && m.gear_efficiency <= 1))
    throw InputError(path + ".gear_efficiency", "must be in (0, 1]");
  requireNonNegativeAtMost(m.rotor_inertia, 1, path + ".rotor_inertia");
  requireNonNegativeAtMost(m.viscous_friction, 100, path + ".viscous_friction");
}

MotorConstants motorConstants(const MotorDatasheet& m) {
  validateMotor(m);
  const double n = m.gear_ratio, eta = m.gear_efficiency;
  MotorConstants k;
  k.c1 = eta * n * m.torque_constant / m.resistance;
  k.c2 =
      eta * n * n * (m.torque_constant * m.back_emf_constant / m.resistance + m.viscous_friction);
  k.added_spin_inertia = n * n * m.rotor_inertia;
  return k;
}

WheelDriveFigures wheelDriveFigures(double c1, double c2, double wheel_radius, double voltage) {
  WheelDriveFigures f;
  f.stall_torque = c1 * voltage;
  f.stall_force = f.stall_torque / wheel_radius;
  f.no_load_speed = c2 > 0 ? c1 * voltage / c2 : std::numeric_limits<double>::infinity();
  f.no_load_rim_speed = f.no_load_speed * wheel_radius;
  return f;
}

}  // namespace omniplan
