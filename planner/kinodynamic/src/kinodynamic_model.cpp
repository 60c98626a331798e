#include "omniplan/kinodynamic/kinodynamic_model.hpp"

#include <algorithm>
#include <cmath>

#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

void MotionMargins::include(const MotionMargins& other) {
  reaction = std::min(reaction, other.reaction);
  friction = std::min(friction, other.friction);
  clearance = std::min(clearance, other.clearance);
  task = std::min(task, other.task);
}

KinodynamicModel::KinodynamicModel(const Map& map, double substep, const KinodynamicSlack& slack)
    : map_(&map),
      substep_(substep),
      slack_(slack),
      clearance_(clearanceCondition(map)),  // the one the refinement and verification use
      reaction_(*map.vehicle, map.limits.reaction_margin),
      box_(map.limits.voltage),
      has_friction_(map.limits.friction.has_value()),
      no_slip_(*map.vehicle, map.limits.friction.value_or(0.0)),
      motion_limits_(map.limits.motion),
      heading_(map.heading),
      keep_in_(map.vehicle->params().footprint_radius, map.keep_in),
      has_task_rules_(map.limits.motion.any() || map.heading.kind != HeadingRuleKind::kFree ||
                      !keep_in_.empty()) {}

PlanarState KinodynamicModel::derivative(const PlanarState& s, const Vec3& U) const {
  const Vec3 v = s.tail<3>();
  PlanarState d;
  d.head<3>() = poseRate(vehicle(), s(2), v);
  d.tail<3>() = vdot(vehicle(), v, U);
  return d;
}

double KinodynamicModel::clearanceMargin(const PlanarState& s) const {
  return clearance_.value(s.head<2>()).value - slack_.clearance;
}

MotionMargins KinodynamicModel::margins(const PlanarState& s, const Vec3& U) const {
  const Vec3 v = s.tail<3>();
  MotionMargins m;
  m.reaction = reaction_.minValue(v, U) - slack_.reaction;
  if (has_friction_) m.friction = no_slip_.minValue(v, U) - slack_.friction;
  m.clearance = clearanceMargin(s);
  if (has_task_rules_) m.task = taskMargin(s, U);
  return m;
}

namespace {

constexpr MotionLimitKind kStateLimits[] = {MotionLimitKind::kSpeed, MotionLimitKind::kYawRate};
constexpr MotionLimitKind kAccelerationLimits[] = {MotionLimitKind::kAcceleration,
                                                   MotionLimitKind::kYawAcceleration};

}  // namespace

double KinodynamicModel::stateTaskMargin(const PlanarState& s) const {
  double margin = MotionMargins::kNone;
  if (!has_task_rules_) return margin;
  const Vec3 v = s.tail<3>();
  for (MotionLimitKind kind : kStateLimits)
    if (const std::optional<double> max = motionLimitValue(motion_limits_, kind))
      margin = std::min(margin, (1 - slack_.motion_fraction) * *max -
                                    motionQuantity(vehicle(), kind, v, Vec3::Zero()));
  if (heading_.kind != HeadingRuleKind::kFree)
    margin = std::min(margin,
                      heading_.tolerance - slack_.heading - headingError(heading_, s.head<3>(), v));
  if (!keep_in_.empty())
    margin = std::min(margin, keep_in_.value(s.head<2>()).value - slack_.clearance);
  return margin;
}

double KinodynamicModel::taskMargin(const PlanarState& s, const Vec3& U) const {
  double margin = stateTaskMargin(s);
  for (MotionLimitKind kind : kAccelerationLimits)
    if (const std::optional<double> max = motionLimitValue(motion_limits_, kind))
      margin = std::min(margin, (1 - slack_.motion_fraction) * *max -
                                    motionQuantity(vehicle(), kind, s.tail<3>(), U));
  return margin;
}

bool KinodynamicModel::accelerationWithinLimits(const Vec3& v, const Vec3& U) const {
  for (MotionLimitKind kind : kAccelerationLimits)
    if (const std::optional<double> max = motionLimitValue(motion_limits_, kind))
      if (motionQuantity(vehicle(), kind, v, U) > (1 - slack_.motion_fraction) * *max) return false;
  return true;
}

PlanarState KinodynamicModel::propagate(const PlanarState& s, const Vec3& U, double duration,
                                        MotionMargins* margins_out) const {
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / substep_ - 1e-9)));
  const double h = duration / steps;
  PlanarState x = s;
  MotionMargins m;
  if (margins_out) m = margins(x, U);
  for (int k = 0; k < steps; ++k) {
    const PlanarState k1 = derivative(x, U);
    const PlanarState k2 = derivative(x + 0.5 * h * k1, U);
    const PlanarState k3 = derivative(x + 0.5 * h * k2, U);
    const PlanarState k4 = derivative(x + h * k3, U);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if (margins_out) m.include(margins(x, U));
  }
  if (margins_out) *margins_out = m;
  return x;
}

Vec3 KinodynamicModel::steeringControl(const PlanarState& from, const PlanarState& to,
                                       double horizon) const {
  const double lambda = vehicle().lambda();
  const Vec3 rate = poseRate(vehicle(), from(2), from.tail<3>());  // (ẋ, ẏ, θ̇) now
  const Vec3 target_rate = poseRate(vehicle(), to(2), to.tail<3>());
  Vec3 position_error(from(0) + rate(0) * horizon - to(0), from(1) + rate(1) * horizon - to(1),
                      wrapAngle(from(2) + rate(2) * horizon - to(2)));
  // argmin_a |e_p + ½T²a|² + |T(e_v + T a)|² = −(½ e_p + T e_v) / (1.25 T²), per coordinate.
  const Vec3 accel =
      -(0.5 * position_error + horizon * (rate - target_rate)) / (1.25 * horizon * horizon);
  // (ẍ, ÿ, θ̈) → v̇: v12 = R(θ)ᵀ ṗ gives v̇12 = R(θ)ᵀ p̈ + θ̇ (v2, −v1); v̇3 = Λ θ̈.
  const double c = std::cos(from(2)), s = std::sin(from(2));
  const Vec3 vdot_wanted(c * accel(0) + s * accel(1) + rate(2) * from(4),
                         -s * accel(0) + c * accel(1) - rate(2) * from(3), lambda * accel(2));
  return inverseDynamics(vehicle(), from.tail<3>(), vdot_wanted);
}

ControlPolytope KinodynamicModel::admissibleControls(const Vec3& v) const {
  return voltagePolytope(reaction_, has_friction_ ? &no_slip_ : nullptr, box_, v, slack_.reaction,
                         slack_.friction);
}

namespace {

// The chord {U + t d} ∩ polytope as [t_lo, t_hi] (U inside).
void chord(const ControlPolytope& p, const Vec3& U, const Vec3& d, double& t_lo, double& t_hi) {
  t_lo = -std::numeric_limits<double>::infinity();
  t_hi = std::numeric_limits<double>::infinity();
  auto cut = [&](double a, double b) {  // a t ≥ b
    if (a > 0)
      t_lo = std::max(t_lo, b / a);
    else if (a < 0)
      t_hi = std::min(t_hi, b / a);
  };
  for (int r = 0; r < p.rows; ++r) {
    const auto g = p.normals.row(r);
    cut(g.dot(d), p.offsets(r) - g.dot(U));
  }
  for (int i = 0; i < 3; ++i) {
    cut(d(i), -p.voltage_limit - U(i));  // U_i + t d_i ≥ −U_max
    cut(-d(i), U(i) - p.voltage_limit);  // U_i + t d_i ≤ U_max
  }
}

}  // namespace

bool findAdmissibleControl(const ControlPolytope& polytope, Vec3& U) {
  return polytope.vertexCentroid(U);
}

bool sampleAdmissibleControl(const ControlPolytope& polytope, UniformSource& rng, Vec3& U,
                             int rejection_tries) {
  const double limit = polytope.voltage_limit;
  for (int attempt = 0; attempt < rejection_tries; ++attempt) {
    for (int i = 0; i < 3; ++i) U(i) = limit * (2 * rng.uniform01() - 1);
    if (polytope.contains(U)) return true;
  }
  Vec3 inside;
  if (!findAdmissibleControl(polytope, inside)) return false;  // U stays uniform in the box
  constexpr int kHitAndRunSteps = 4;
  for (int step = 0; step < kHitAndRunSteps; ++step) {
    Vec3 d;
    do {
      for (int i = 0; i < 3; ++i) d(i) = 2 * rng.uniform01() - 1;
    } while (d.squaredNorm() > 1 || d.squaredNorm() < 1e-6);  // uniform direction
    d.normalize();
    double t_lo, t_hi;
    chord(polytope, inside, d, t_lo, t_hi);
    if (!(t_hi >= t_lo)) break;
    const Vec3 candidate = inside + (t_lo + (t_hi - t_lo) * rng.uniform01()) * d;
    if (polytope.contains(candidate)) inside = candidate;
  }
  U = inside;
  return true;
}

bool clampToPolytope(const ControlPolytope& polytope, const Vec3& U, Vec3& clamped) {
  if (polytope.contains(U)) {
    clamped = U;
    return true;
  }
  Vec3 inside;
  if (!findAdmissibleControl(polytope, inside)) return false;
  const Vec3 d = U - inside;
  const double length = d.norm();
  clamped = inside;
  if (!(length > 0)) return true;
  double t_lo, t_hi;
  chord(polytope, inside, d / length, t_lo, t_hi);
  // A hair inside the boundary, so that rounding in a later evaluation cannot put it outside.
  if (t_hi > 0) clamped = inside + std::min(t_hi * (1 - 1e-6), length) * (d / length);
  return true;
}

double angleDistance(double a, double b) {
  return angularDistance(a, b);
}

GoalError goalError(const Vehicle& vehicle, const MapGoal& goal, const PlanarState& s) {
  GoalError e;
  e.position = std::hypot(s(0) - goal.x, s(1) - goal.y);
  e.theta = angleDistance(s(2), goal.theta);
  e.speed = std::hypot(s(3), s(4));
  e.yaw_rate = std::abs(s(5)) / vehicle.lambda();
  return e;
}

bool goalSatisfied(const GoalError& e, const GoalTolerance& tol, bool stop) {
  if (e.position > tol.position || e.theta > tol.theta) return false;
  return !stop || (e.speed <= tol.speed && e.yaw_rate <= tol.yaw_rate);
}

}  // namespace omniplan
