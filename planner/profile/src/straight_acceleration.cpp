#include "omniplan/profile/straight_acceleration.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// ā(ψ) with its binding row.
struct DirectionBound {
  double direction = 0;
  double accel = kInfinity;
  int row = -1;
};

DirectionBound boundAt(const ProfileConstraintSet& constraints, double direction) {
  const AccelInterval i = straightIntervalAtRest(constraints, direction);
  return {direction, i.hi, i.hi_constraint};
}

// Golden-section search for the least ā on [lo, hi] (unimodal there near a row's minimum).
DirectionBound goldenMinimum(const ProfileConstraintSet& constraints, double lo, double hi) {
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  DirectionBound x1 = boundAt(constraints, hi - ratio * (hi - lo));
  DirectionBound x2 = boundAt(constraints, lo + ratio * (hi - lo));
  // 80 steps shrink a 2° bracket to 1e-18 rad: below the round-off of ψ itself.
  for (int step = 0; step < 80 && hi - lo > 1e-15; ++step) {
    if (x1.accel <= x2.accel) {
      hi = x2.direction;
      x2 = x1;
      x1 = boundAt(constraints, hi - ratio * (hi - lo));
    } else {
      lo = x1.direction;
      x1 = x2;
      x2 = boundAt(constraints, lo + ratio * (hi - lo));
    }
  }
  return x1.accel <= x2.accel ? x1 : x2;
}

}  // namespace

AccelInterval straightIntervalAtRest(const ProfileConstraintSet& constraints, double direction) {
  PathPoint point;  // S at the origin, θ = 0: the platform frame is the world frame
  point.d1 = Vec3(std::cos(direction), std::sin(direction), 0.0);  // p′ = (cos ψ, sin ψ, 0)
  const PathVelocityMap map = pathVelocityMap(constraints.vehicle(), point);
  return admissibleAcceleration(constraints.coefficients(map), 0.0);
}

StraightAcceleration maxStraightAcceleration(const Vehicle& vehicle, const ProfileLimits& limits,
                                             const StraightAccelerationOptions& options) {
  if (!(options.directions >= 8 && options.directions <= 1'000'000))
    throw InputError::option("directions", "must be a whole number in [8, 1000000]");
  if (!(options.refine_within >= 0 && options.refine_within <= 1))
    throw InputError::option("refine_within", "must be in [0, 1]");
  const ProfileConstraintSet constraints(vehicle, limits);
  StraightAcceleration out;
  const int n = options.directions;
  const double step = 2 * kPi / n;
  std::vector<DirectionBound> samples(static_cast<std::size_t>(n));
  DirectionBound lowest;
  for (int k = 0; k < n; ++k) {
    const double direction = k * step;
    const AccelInterval i = straightIntervalAtRest(constraints, direction);
    if (!i.contains(0.0)) {  // with U = 0 at rest every row holds iff S stands with N_i ≥ ε
      const int row = i.lo > 0 ? i.lo_constraint : i.hi_constraint;
      out.message = "at rest the row " + constraints.name(row) +
                    " fails: the vehicle cannot stand (smallest static reaction " +
                    fmt::format("{:.6g}", vehicle.staticMargin()) + " N, margin " +
                    fmt::format("{:.6g}", limits.reaction_margin) + " N)";
      return out;
    }
    samples[k] = {direction, i.hi, i.hi_constraint};
    if (samples[k].accel < lowest.accel) lowest = samples[k];
  }
  if (!std::isfinite(lowest.accel)) {
    out.message = "no constraint bounds the acceleration from rest";
    return out;
  }
  // Refine every sampled local minimum (cyclic) close to the lowest one.
  DirectionBound best = lowest;
  for (int k = 0; k < n; ++k) {
    const DirectionBound& before = samples[(k + n - 1) % n];
    const DirectionBound& after = samples[(k + 1) % n];
    const DirectionBound& here = samples[k];
    if (here.accel > before.accel || here.accel > after.accel) continue;
    if (here.accel > lowest.accel * (1 + options.refine_within)) continue;
    const DirectionBound refined =
        goldenMinimum(constraints, here.direction - step, here.direction + step);
    if (refined.accel < best.accel) best = refined;
  }
  out.status = ProfileStatus::kSolved;
  out.max_acceleration = best.accel;
  out.worst_direction = std::fmod(best.direction + 2 * kPi, 2 * kPi);
  out.binding = best.row;
  out.binding_name = constraints.name(best.row);
  return out;
}

}  // namespace omniplan
