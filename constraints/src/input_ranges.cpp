#include "omniplan/constraints/input_ranges.hpp"

#include <fmt/format.h>

#include <cmath>

#include "omniplan/dynamics/error.hpp"

namespace omniplan::input_ranges {

double inRange(double x, double lo, double hi, const std::string& field, const std::string& unit) {
  if (!(x >= lo && x <= hi))
    throw InputError(
        field, fmt::format("must be in [{:g}, {:g}]", lo, hi) + (unit.empty() ? "" : " " + unit));
  return x;
}

double friction(double mu, const std::string& field) {
  return inRange(mu, kMinFriction, kMaxFriction, field, "(a friction coefficient)");
}

double voltageLimit(double u_max, const std::string& field, bool infinite_allowed) {
  if (infinite_allowed && u_max == INFINITY) return u_max;
  if (!(u_max > 0 && u_max <= kMaxVoltage))
    throw InputError(field, fmt::format("must be in (0, {:g}] V", kMaxVoltage) +
                                (infinite_allowed ? " or inf (no limit)" : ""));
  return u_max;
}

double reactionMargin(double eps, const Vehicle& vehicle, const std::string& field) {
  const double weight = vehicle.params().mass * vehicle.params().gravity;  // m g = N1 + N2 + N3
  if (!(eps >= 0 && 3 * eps < weight))
    throw InputError(field, fmt::format("must be in [0, m g / 3) = [0, {:.6g}) N (the three "
                                        "reactions sum to m g)",
                                        weight / 3));
  return eps;
}

double positiveNumber(double x, const InputField& field, const std::string& unit) {
  if (!(x > 0 && std::isfinite(x)))
    throw InputError(field, "must be a positive number" + (unit.empty() ? "" : " of " + unit));
  return x;
}

double motionCap(double cap, const std::string& field) {
  return positiveNumber(cap, field);
}

json_fields::KeyList limitsKeys(json_fields::KeyList base) {
  for (int k = 0; k < kMotionLimitKinds; ++k)
    base.emplace_back(motionLimitName(static_cast<MotionLimitKind>(k)));
  return base;
}

}  // namespace omniplan::input_ranges
