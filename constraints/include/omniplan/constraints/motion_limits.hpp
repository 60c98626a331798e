#pragma once
// Motion limits on the speed and acceleration of S and on the yaw rate and yaw acceleration
// (docs/formats.md §2). Each limit is written as a smooth margin, ≥ 0 where it holds:
// (max² − q²) / (2 max), which equals max − |q| to first order near the limit and is
// differentiable everywhere (|q| is not at q = 0). Allocation-free, for every stage.
#include <optional>

#include "omniplan/dynamics/types.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

struct MotionLimits {
  std::optional<double> max_speed;             // m/s, |velocity of S|
  std::optional<double> max_yaw_rate;          // rad/s, |θ'|
  std::optional<double> max_acceleration;      // m/s², |acceleration of S|
  std::optional<double> max_yaw_acceleration;  // rad/s², |θ''|
  bool any() const { return max_speed || max_yaw_rate || max_acceleration || max_yaw_acceleration; }
};

enum class MotionLimitKind { kSpeed, kYawRate, kAcceleration, kYawAcceleration };
inline constexpr int kMotionLimitKinds = 4;
const char* motionLimitName(MotionLimitKind kind);  // "max_speed", ...
std::optional<double> motionLimitValue(const MotionLimits& limits, MotionLimitKind kind);

// A smooth margin and its gradient in the pseudovelocities v and the voltages U.
struct LimitMargin {
  double value = 0;
  Vec3 d_v = Vec3::Zero();
  Vec3 d_U = Vec3::Zero();
};

// Speed of S (|(v1, v2)|), yaw rate θ' = v3/Λ, acceleration of S and yaw acceleration θ'' at the
// state's velocity v under voltages U (the physical quantities, for reports and verification).
double speedOfS(const Vec3& v);
double yawRate(const Vehicle& vehicle, const Vec3& v);
double accelerationOfS(const Vehicle& vehicle, const Vec3& v, const Vec3& U);
// The acceleration of S in the platform frame, (v̇1 − θ' v2, v̇2 + θ' v1) for v̇ = `vdot_value`
// (d/dt R(θ)(v1, v2) = R(θ)(that)): its norm is accelerationOfS.
Eigen::Vector2d accelerationOfSInPlatformFrame(const Vehicle& vehicle, const Vec3& v,
                                               const Vec3& vdot_value);
double yawAcceleration(const Vehicle& vehicle, const Vec3& v, const Vec3& U);
// |quantity| of `kind` (speed, |yaw rate|, ...).
double motionQuantity(const Vehicle& vehicle, MotionLimitKind kind, const Vec3& v, const Vec3& U);

// The smooth margin of limit `kind` with bound `max` > 0, with its gradient.
LimitMargin motionLimitMargin(const Vehicle& vehicle, MotionLimitKind kind, double max,
                              const Vec3& v, const Vec3& U);

// Σ_k weight · ∂²margin/∂z² for z = (v, U) (6×6, v first): the exact-Hessian term of one limit.
using Mat6 = Eigen::Matrix<double, 6, 6>;
Mat6 motionLimitHessian(const Vehicle& vehicle, MotionLimitKind kind, double max, const Vec3& v,
                        const Vec3& U);

}  // namespace omniplan
