#pragma once
// The ranges accepted for the limits and states that files and options give (docs/formats.md §9).
// Outside them a run could not end, or would print nan/inf: μ → 0 stretches a profile's time as
// 1/μ (circle --friction 1e-300 never ends), a coordinate of 1e308 breaks OMPL's bounds, a yaw
// angle of 1e300 has no digits left below 2π. Loaders and options check through these.
#include <optional>
#include <string>

#include "omniplan/constraints/motion_limits.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan::input_ranges {

inline constexpr double kMinFriction = 1e-3;  // μ; ice on ice is about 0.02
inline constexpr double kMaxFriction = 10;
inline constexpr double kMaxVoltage = 1e4;     // V: U_max and any |U_i| given
inline constexpr double kMaxCoordinate = 1e5;  // m: map bounds, poses
inline constexpr double kMaxAngle = 1e3;       // rad: headings θ
inline constexpr double kMaxSpeed = 1e3;       // m/s (v3 = Λ θ̇ too): given velocities

// x when lo <= x <= hi, else InputError(field, "must be in [lo, hi] <unit>").
double inRange(double x, double lo, double hi, const std::string& field, const std::string& unit);
// μ in [kMinFriction, kMaxFriction].
double friction(double mu, const std::string& field);
// U_max in (0, kMaxVoltage]; with `infinite_allowed`, inf too (no limit: the profile commands).
double voltageLimit(double u_max, const std::string& field, bool infinite_allowed);
// ε in [0, m g / 3): the three reactions sum to m g, so no state has every N_i ≥ a larger ε.
double reactionMargin(double eps, const Vehicle& vehicle, const std::string& field);

// x when positive and finite, else InputError(field, "must be a positive number"), with
// " of <unit>" when a unit is given ("must be a positive number of metres").
double positiveNumber(double x, const InputField& field, const std::string& unit = "");
// A motion cap (max_speed, max_yaw_rate, ...): positiveNumber. Map, path, profile options and the
// profile's constraint set all check through this one.
double motionCap(double cap, const std::string& field);

// The keys of a limits object: `base`, then every motionLimitName, so a new kind of cap is a
// known key in every file at once.
json_fields::KeyList limitsKeys(json_fields::KeyList base);

// The cap of `kind` in MotionLimits or ProfileLimits (both name the fields max_speed, ...);
// const when `limits` is.
template <class Limits>
auto& motionCapOf(Limits& limits, MotionLimitKind kind) {
  switch (kind) {
    case MotionLimitKind::kSpeed:
      return limits.max_speed;
    case MotionLimitKind::kYawRate:
      return limits.max_yaw_rate;
    case MotionLimitKind::kAcceleration:
      return limits.max_acceleration;
    case MotionLimitKind::kYawAcceleration:
      break;
  }
  return limits.max_yaw_acceleration;
}

// Reads every cap that `limits` (the JSON object at `path`) sets, not null, into `out`.
template <class Limits>
void readMotionCaps(const nlohmann::json& limits, const std::string& path, Limits& out) {
  for (int k = 0; k < kMotionLimitKinds; ++k) {
    const auto kind = static_cast<MotionLimitKind>(k);
    const std::string key = motionLimitName(kind);
    if (!json_fields::has(limits, key) || limits[key].is_null()) continue;
    const std::string field = json_fields::join(path, key);
    motionCapOf(out, kind) = motionCap(json_fields::number(limits[key], field), field);
  }
}

}  // namespace omniplan::input_ranges
