#include "omniplan/profile/path_profile.hpp"

#include <algorithm>
#include <cmath>

#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/constraints/motion_limits.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/simulate.hpp"

namespace omniplan {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// A change of the voltages at a knot above this [V] is a switch and gets its own table row.
constexpr double kSwitchVoltageJump = 1e-2;
// verifyProfile: a replayed peak may exceed its motion limit by this share of the limit (the
// discrete profile holds the limits at the knots; between them it may exceed them by O(Δs)).
constexpr double kMotionLimitTolerance = 0.01;

// Solves the tridiagonal system lower[i] x[i-1] + diag[i] x[i] + upper[i] x[i+1] = rhs[i]
// (Thomas algorithm; the spline systems are diagonally dominant). Overwrites rhs with x.
void solveTridiagonal(const std::vector<double>& lower, std::vector<double> diag,
                      const std::vector<double>& upper, std::vector<double>& rhs) {
  const std::size_t n = diag.size();
  for (std::size_t i = 1; i < n; ++i) {
    const double w = lower[i] / diag[i - 1];
    diag[i] -= w * upper[i - 1];
    rhs[i] -= w * rhs[i - 1];
  }
  rhs[n - 1] /= diag[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) rhs[i] = (rhs[i] - upper[i] * rhs[i + 1]) / diag[i];
}

// Second derivatives M_i of the interpolating cubic spline through (s_i, y_i).
// Open: not-a-knot (third derivative continuous at s_1 and s_{n-2}); needs n ≥ 4.
// Periodic: y continues with period `period` (y_n = y_0 at s_0 + period); cyclic system solved
// by Sherman–Morrison.
std::vector<double> splineMoments(const std::vector<double>& s, const std::vector<double>& y,
                                  bool periodic, double period) {
  const std::size_t n = s.size();
  std::vector<double> h(periodic ? n : n - 1), slope(h.size());
  for (std::size_t i = 0; i < h.size(); ++i) {
    const std::size_t j = (i + 1) % n;
    h[i] = (j == 0 ? s[0] + period : s[j]) - s[i];
    slope[i] = (y[j] - y[i]) / h[i];
  }
  if (periodic) {
    // Row i: h_{i-1} M_{i-1} + 2(h_{i-1}+h_i) M_i + h_i M_{i+1} = 6(slope_i − slope_{i-1}).
    std::vector<double> lower(n), diag(n), upper(n), rhs(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t p = (i + n - 1) % n;
      lower[i] = h[p];
      diag[i] = 2 * (h[p] + h[i]);
      upper[i] = h[i];
      rhs[i] = 6 * (slope[i] - slope[p]);
    }
    // A = T + u vᵀ with corner entries moved into u vᵀ: u = (γ, 0…0, upper[n-1]),
    // v = (1, 0…0, lower[0]/γ).
    const double gamma = -diag[0];
    std::vector<double> diag_t = diag;
    diag_t[0] -= gamma;
    diag_t[n - 1] -= upper[n - 1] * lower[0] / gamma;
    std::vector<double> lo_t = lower, up_t = upper;
    lo_t[0] = 0;
    up_t[n - 1] = 0;
    std::vector<double> x = rhs, z(n, 0.0);
    z[0] = gamma;
    z[n - 1] = upper[n - 1];
    solveTridiagonal(lo_t, diag_t, up_t, x);
    solveTridiagonal(lo_t, diag_t, up_t, z);
    const double factor =
        (x[0] + lower[0] * x[n - 1] / gamma) / (1 + z[0] + lower[0] * z[n - 1] / gamma);
    for (std::size_t i = 0; i < n; ++i) x[i] -= factor * z[i];
    return x;
  }
  // Unknowns M_1 … M_{n-2}; M_0 and M_{n-1} follow from the not-a-knot conditions.
  const std::size_t m = n - 2;
  std::vector<double> lower(m, 0.0), diag(m), upper(m, 0.0), rhs(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t i = k + 1;
    lower[k] = h[i - 1];
    diag[k] = 2 * (h[i - 1] + h[i]);
    upper[k] = h[i];
    rhs[k] = 6 * (slope[i] - slope[i - 1]);
  }
  const double h0 = h[0], h1 = h[1], ha = h[n - 3], hb = h[n - 2];
  // M_0 = ((h0+h1) M_1 − h0 M_2)/h1 substituted into row 1.
  diag[0] += h0 * (h0 + h1) / h1;
  upper[0] -= h0 * h0 / h1;
  // M_{n-1} = ((ha+hb) M_{n-2} − hb M_{n-3})/ha substituted into row n-2.
  diag[m - 1] += hb * (ha + hb) / ha;
  lower[m - 1] -= hb * hb / ha;
  solveTridiagonal(lower, diag, upper, rhs);
  std::vector<double> M(n);
  for (std::size_t k = 0; k < m; ++k) M[k + 1] = rhs[k];
  M[0] = ((h0 + h1) * M[1] - h0 * M[2]) / h1;
  M[n - 1] = ((ha + hb) * M[n - 2] - hb * M[n - 3]) / ha;
  return M;
}

}  // namespace

void cubicSplineDerivatives(const std::vector<double>& s, const std::vector<double>& y,
                            bool periodic, double period, std::vector<double>& d1,
                            std::vector<double>& d2) {
  if (s.size() != y.size() || s.size() < (periodic ? 3u : 4u))
    throw InputError("spline", "needs matching s and y with at least 4 knots (3 periodic)");
  const std::size_t n = s.size();
  d2 = splineMoments(s, y, periodic, period);
  d1.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (i + 1 < n || periodic) {
      const std::size_t j = (i + 1) % n;
      const double h = (j == 0 ? s[0] + period : s[j]) - s[i];
      d1[i] = (y[j] - y[i]) / h - h * (2 * d2[i] + d2[j]) / 6;
    } else {
      const double h = s[i] - s[i - 1];
      d1[i] = (y[i] - y[i - 1]) / h + h * (d2[i - 1] + 2 * d2[i]) / 6;
    }
  }
}

namespace {

std::string rowName(int wheel, const char* format) {
  std::string out = format;
  for (auto at = out.find('#'); at != std::string::npos; at = out.find('#'))
    out.replace(at, 1, std::to_string(wheel + 1));
  return out;
}

ProfileResult noProfile(std::string why) {
  ProfileResult result;
  result.status = ProfileStatus::kNoProfile;
  result.message = std::move(why);
  return result;
}

}  // namespace

// ---- Path ----

Path::Path(std::vector<PathPoint> points) : points_(std::move(points)) {
  if (points_.size() < 2) throw InputError("path", "needs at least 2 samples");
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const PathPoint& p = points_[k];
    if (!std::isfinite(p.s) || !p.pose.allFinite() || !p.d1.allFinite() || !p.d2.allFinite())
      throw InputError("path[" + std::to_string(k) + "]", "must be finite");
    if (k > 0 && !(p.s > points_[k - 1].s))
      throw InputError("path[" + std::to_string(k) + "].s", "must increase strictly");
  }
}

Path Path::fromPoses(const std::vector<Vec3>& poses, bool closed, double yaw_scale,
                     const std::string& field) {
  const std::size_t n = poses.size();
  if (n < 4) throw InputError(field, "needs at least 4 poses, has " + std::to_string(n));
  if (!(yaw_scale > 0) || !std::isfinite(yaw_scale))
    throw InputError("yaw_scale", "must be positive");
  std::vector<double> s(n), x(n), y(n), theta(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (!poses[k].allFinite())
      throw InputError(field + "[" + std::to_string(k) + "]", "must be finite");
    x[k] = poses[k](0);
    y[k] = poses[k](1);
    theta[k] = k == 0 ? poses[0](2) : theta[k - 1] + wrapAngle(poses[k](2) - theta[k - 1]);
  }
  auto chord = [&](double dx, double dy, double dtheta) {
    return std::sqrt(dx * dx + dy * dy + yaw_scale * yaw_scale * dtheta * dtheta);
  };
  s[0] = 0;
  for (std::size_t k = 1; k < n; ++k) {
    const double ds = chord(x[k] - x[k - 1], y[k] - y[k - 1], theta[k] - theta[k - 1]);
    if (!(ds > 1e-12))
      throw InputError(field + "[" + std::to_string(k) + "]", "repeats the previous pose");
    s[k] = s[k - 1] + ds;
  }
  double period = 0, theta_jump = 0;
  if (closed) {
    // The closing segment goes from the last pose back to the first; θ may gain 2πk on the way.
    const double theta_close = theta[n - 1] + wrapAngle(poses[0](2) - theta[n - 1]);
    theta_jump = theta_close - theta[0];
    const double ds = chord(x[0] - x[n - 1], y[0] - y[n - 1], theta_close - theta[n - 1]);
    if (!(ds > 1e-12))
      throw InputError(field, "the last pose repeats the first (closed path: omit it)");
    period = s[n - 1] + ds;
  }
  // θ minus its mean drift is periodic on a closed path.
  std::vector<double> theta_periodic(n);
  for (std::size_t k = 0; k < n; ++k)
    theta_periodic[k] = theta[k] - (closed ? theta_jump * s[k] / period : 0.0);
  std::vector<double> dx1, dx2, dy1, dy2, dt1, dt2;
  cubicSplineDerivatives(s, x, closed, period, dx1, dx2);
  cubicSplineDerivatives(s, y, closed, period, dy1, dy2);
  cubicSplineDerivatives(s, theta_periodic, closed, period, dt1, dt2);
  std::vector<PathPoint> points(closed ? n + 1 : n);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::size_t i = k % n;
    PathPoint& p = points[k];
    p.s = k < n ? s[k] : period;
    p.pose = Vec3(x[i], y[i], k < n ? theta[i] : theta[0] + theta_jump);
    p.d1 = Vec3(dx1[i], dy1[i], dt1[i] + (closed ? theta_jump / period : 0.0));
    p.d2 = Vec3(dx2[i], dy2[i], dt2[i]);
  }
  return Path(std::move(points));
}

PathVelocityMap pathVelocityMap(const Vehicle& vehicle, const PathPoint& point) {
  // e = E(θ) p′ (docs/model.md §2 with ẋ = x′ṡ …); e′ = E(θ) p″ + θ′ (e2, −e1, 0) from dE/dθ.
  PathVelocityMap map;
  map.e = pseudovelocities(vehicle, point.pose(2), point.d1);
  map.de = pseudovelocities(vehicle, point.pose(2), point.d2) +
           point.d1(2) * Vec3(map.e(1), -map.e(0), 0.0);
  return map;
}

// ---- Constraints ----

MotionQuantities motionQuantities(const Vehicle& vehicle, const Vec3& v, const Vec3& U) {
  const Vec3 dv = vdot(vehicle, v, U);
  MotionQuantities q;
  q.speed = speedOfS(v);
  q.yaw_rate = yawRate(vehicle, v);
  q.acceleration = accelerationOfSInPlatformFrame(vehicle, v, dv);
  q.yaw_acceleration = dv(2) / vehicle.lambda();
  return q;
}

ProfileConstraintSet::ProfileConstraintSet(const Vehicle& vehicle, const ProfileLimits& limits)
    : vehicle_(&vehicle),
      limits_(limits),
      reaction_(vehicle, limits.reaction_margin),
      box_(limits.voltage_limit) {
  if (!std::isfinite(limits.reaction_margin) || limits.reaction_margin < 0)
    throw InputError("limits.reaction_margin", "must be a finite number >= 0");
  if (!(limits.voltage_limit > 0)) throw InputError("limits.voltage", "must be positive");
  if (limits.friction) input_ranges::positiveNumber(*limits.friction, "limits.friction");
  if (std::isfinite(limits.voltage_limit)) count_ += 6;
  if (limits.friction) {
    slip_.emplace(vehicle, *limits.friction);
    count_ += 6;
  }
  motion_first_ = count_;
  for (int k = 0; k < kMotionLimitKinds; ++k) {
    const auto kind = static_cast<MotionLimitKind>(k);
    if (const auto& cap = input_ranges::motionCapOf(limits, kind))
      input_ranges::motionCap(*cap, std::string("limits.") + motionLimitName(kind));
  }
  if (limits.max_speed) count_ += 1;
  if (limits.max_yaw_rate) count_ += 2;
  if (limits.max_acceleration) count_ += kAccelerationFacets;
  if (limits.max_yaw_acceleration) count_ += 2;
}

std::string ProfileConstraintSet::name(int k) const {
  if (k < 3) return rowName(k, "N# >= eps");
  k -= 3;
  if (std::isfinite(limits_.voltage_limit)) {
    if (k < 6) return rowName(k % 3, k < 3 ? "U# <= Umax" : "U# >= -Umax");
    k -= 6;
  }
  if (slip_) {
    if (k < 6) return rowName(k % 3, k < 3 ? "mu N# - F# >= 0" : "mu N# + F# >= 0");
    k -= 6;
  }
  if (limits_.max_speed) {
    if (k == 0) return "speed <= max_speed";
    k -= 1;
  }
  if (limits_.max_yaw_rate) {
    if (k < 2) return k == 0 ? "yaw rate <= max" : "yaw rate >= -max";
    k -= 2;
  }
  if (limits_.max_acceleration) {
    if (k < kAccelerationFacets) return "acceleration <= max";
    k -= kAccelerationFacets;
  }
  return k == 0 ? "yaw acceleration <= max" : "yaw acceleration >= -max";
}

void ProfileConstraintSet::values(const Vec3& v, const Vec3& U,
                                  std::array<double, kMaxProfileConstraints>& out) const {
  const Vec3 reaction = reaction_.value(v, U);
  int k = 0;
  for (int i = 0; i < 3; ++i) out[k++] = reaction(i);
  if (std::isfinite(limits_.voltage_limit)) {
    for (int i = 0; i < 3; ++i) out[k++] = box_.limit() - U(i);
    for (int i = 0; i < 3; ++i) out[k++] = box_.limit() + U(i);
  }
  if (slip_) {
    const Eigen::Matrix<double, 6, 1> g = slip_->smoothValue(v, U);
    for (int i = 0; i < 6; ++i) out[k++] = g(i);
  }
  if (k == count_) return;
  const MotionQuantities q = motionQuantities(*vehicle_, v, U);
  if (limits_.max_speed) out[k++] = *limits_.max_speed * *limits_.max_speed - q.speed * q.speed;
  if (limits_.max_yaw_rate) {
    out[k++] = *limits_.max_yaw_rate - q.yaw_rate;
    out[k++] = *limits_.max_yaw_rate + q.yaw_rate;
  }
  if (limits_.max_acceleration) {
    const double reach = *limits_.max_acceleration * std::cos(kPi / kAccelerationFacets);
    for (int f = 0; f < kAccelerationFacets; ++f) {
      const double angle = 2 * kPi * f / kAccelerationFacets;
      out[k++] =
          reach - (std::cos(angle) * q.acceleration(0) + std::sin(angle) * q.acceleration(1));
    }
  }
  if (limits_.max_yaw_acceleration) {
    out[k++] = *limits_.max_yaw_acceleration - q.yaw_acceleration;
    out[k++] = *limits_.max_yaw_acceleration + q.yaw_acceleration;
  }
}

PhaseConstraints ProfileConstraintSet::coefficients(const PathVelocityMap& map) const {
  // g(s̈, ṡ) = a s̈ + b ṡ² + c ṡ + d, evaluated at (0,0), (0,1), (0,−1), (1,0).
  std::array<double, kMaxProfileConstraints> g00, gp, gm, g10;
  const Vec3 zero = Vec3::Zero();
  values(zero, inverseDynamics(*vehicle_, zero, zero), g00);
  values(map.e, inverseDynamics(*vehicle_, map.e, map.de), gp);
  values(-map.e, inverseDynamics(*vehicle_, -map.e, map.de), gm);
  values(zero, inverseDynamics(*vehicle_, zero, map.e), g10);
  PhaseConstraints out;
  out.count = count_;
  for (int k = 0; k < count_; ++k) {
    PhaseConstraint& row = out.rows[k];
    row.d = g00[k];
    row.a = g10[k] - g00[k];
    row.b = 0.5 * (gp[k] + gm[k]) - g00[k];
    row.c = 0.5 * (gp[k] - gm[k]);
  }
  return out;
}

Vec3 pathControls(const Vehicle& vehicle, const PathVelocityMap& map, double rate, double accel) {
  return inverseDynamics(vehicle, map.e * rate, map.e * accel + map.de * (rate * rate));
}

// ---- Closed-form per-point answers ----

AccelInterval admissibleAcceleration(const PhaseConstraints& constraints, double rate) {
  AccelInterval out;
  for (int k = 0; k < constraints.count; ++k) {
    const PhaseConstraint& row = constraints.rows[k];
    const double q = row.steady(rate);
    if (row.a > 0) {
      const double bound = -q / row.a;
      if (bound > out.lo) {
        out.lo = bound;
        out.lo_constraint = k;
      }
    } else if (row.a < 0) {
      const double bound = -q / row.a;
      if (bound < out.hi) {
        out.hi = bound;
        out.hi_constraint = k;
      }
    } else if (q < 0) {
      out.lo = kInfinity;
      out.hi = -kInfinity;
      out.lo_constraint = out.hi_constraint = k;
      return out;
    }
  }
  return out;
}

double firstExit(double B, double C, double D) {
  if (!(D >= 0)) return 0;
  if (B == 0) return C < 0 ? -D / C : kInfinity;
  const double disc = C * C - 4 * B * D;
  if (disc < 0) return B > 0 ? kInfinity : 0;  // (B < 0 only by round-off with D ≈ 0)
  const double root = std::sqrt(disc);
  const double q = -0.5 * (C + (C >= 0 ? root : -root));
  double r1 = 0, r2 = 0;
  if (q != 0) {
    r1 = q / B;
    r2 = D / q;
    if (r1 > r2) std::swap(r1, r2);
  }
  if (B > 0) {  // negative strictly between the roots
    if (disc == 0 || r2 <= 0) return kInfinity;
    return std::max(r1, 0.0);
  }
  return std::max(r2, 0.0);  // B < 0: negative beyond the larger root
}

double maxVelocity(const PhaseConstraints& constraints, std::array<int, 2>* binding) {
  double best = kInfinity;
  std::array<int, 2> which{-1, -1};
  const int n = constraints.count;
  for (int i = 0; i < n; ++i) {
    const PhaseConstraint& lower = constraints.rows[i];
    if (lower.a == 0) {
      const double r = firstExit(lower.b, lower.c, lower.d);
      if (r < best) best = r, which = {i, i};
      continue;
    }
    if (lower.a < 0) continue;
    for (int j = 0; j < n; ++j) {
      const PhaseConstraint& upper = constraints.rows[j];
      if (!(upper.a < 0)) continue;
      // Eliminating s̈: a_i g_j − a_j g_i ≥ 0 (both multipliers positive).
      const double r =
          firstExit(lower.a * upper.b - upper.a * lower.b, lower.a * upper.c - upper.a * lower.c,
                    lower.a * upper.d - upper.a * lower.d);
      if (r < best) best = r, which = {i, j};
    }
  }
  if (binding) *binding = which;
  return best;
}

double maxSteadyRate(const PhaseConstraints& constraints, int* binding) {
  double best = kInfinity;
  int which = -1;
  for (int k = 0; k < constraints.count; ++k) {
    const PhaseConstraint& row = constraints.rows[k];
    const double r = firstExit(row.b, row.c, row.d);
    if (r < best) best = r, which = k;
  }
  if (binding) *binding = which;
  return best;
}

// ---- The profiler ----

PathProfiler::PathProfiler(const Vehicle& vehicle, const Path& path, const ProfileLimits& limits)
    : vehicle_(&vehicle), path_(&path), constraints_(vehicle, limits) {
  const std::size_t n = path.size();
  maps_.resize(n);
  coefficients_.resize(n);
  max_rate_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    maps_[k] = pathVelocityMap(vehicle, path.points()[k]);
    coefficients_[k] = constraints_.coefficients(maps_[k]);
    max_rate_[k] = maxVelocity(coefficients_[k]);
  }
}

ProfileResult PathProfiler::solve() const {
  ProfileResult result;
  const std::vector<PathPoint>& points = path_->points();
  const std::size_t n = points.size();
  SpeedProfile& profile = result.profile;
  profile.s.resize(n);
  profile.max_rate = max_rate_;
  profile.controllable_rate.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) profile.s[k] = points[k].s;

  // Backward pass: K_k = [0, X_k] (ṡ² units); X_n = 0 (rest at the end). x ∈ K_k iff some
  // admissible s̈ lands in [0, X_{k+1}]: the two extra rows s̈ ≤ (X_{k+1} − ṡ²)/(2Δ) and
  // s̈ ≥ −ṡ²/(2Δ), eliminated against every row, give one quadratic each.
  std::vector<double>& controllable = profile.controllable_rate;
  for (std::size_t k = n - 1; k-- > 0;) {
    const double delta = points[k + 1].s - points[k].s;
    const double next = controllable[k + 1] * controllable[k + 1];
    double limit = max_rate_[k];
    const PhaseConstraints& rows = coefficients_[k];
    for (int i = 0; i < rows.count; ++i) {
      const PhaseConstraint& row = rows.rows[i];
      if (row.a == 0) continue;  // speed-only rows are in the maximum velocity curve already
      const double B = 2 * delta * row.b - row.a, C = 2 * delta * row.c;
      const double D = 2 * delta * row.d + (row.a > 0 ? row.a * next : 0.0);
      limit = std::min(limit, firstExit(B, C, D));
    }
    controllable[k] = limit;
  }

  // Forward pass: the largest admissible s̈ that stays controllable.
  profile.rate.assign(n, 0.0);
  profile.accel.assign(n, 0.0);
  profile.t.assign(n, 0.0);
  double x = 0;  // ṡ² at knot k
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double delta = points[k + 1].s - points[k].s;
    const AccelInterval interval = admissibleAcceleration(coefficients_[k], std::sqrt(x));
    const double reach = controllable[k + 1] * controllable[k + 1];
    double x_next =
        std::isfinite(interval.hi) ? std::min(x + 2 * delta * interval.hi, reach) : reach;
    x_next = std::max(x_next, 0.0);
    if (!std::isfinite(x_next))
      return noProfile("no constraint limits the speed near s = " +
                       std::to_string(points[k + 1].s) + " (set a voltage limit)");
    profile.accel[k] = (x_next - x) / (2 * delta);
    profile.rate[k + 1] = std::sqrt(x_next);
    const double sum = profile.rate[k] + profile.rate[k + 1];
    if (!(sum > 0))
      return noProfile("no feasible profile: the path cannot be traversed near s = " +
                       std::to_string(points[k].s) + " (the speed limit there is 0)");
    profile.t[k + 1] = profile.t[k] + 2 * delta / sum;
    x = x_next;
  }
  profile.accel[n - 1] = profile.accel[n - 2];
  profile.poses.resize(n);
  for (std::size_t k = 0; k < n; ++k) profile.poses[k] = points[k].pose;
  evaluateProfile(*vehicle_, constraints_, maps_, coefficients_, profile);
  insertSwitchRows(profile);
  result.status = ProfileStatus::kSolved;
  return result;
}

void PathProfiler::insertSwitchRows(SpeedProfile& profile) const {
  // Segment k has s̈ = u_k throughout, so just before knot k+1 the voltages are those of
  // (ṡ_{k+1}, u_k), not of (ṡ_{k+1}, u_{k+1}). Where the two differ (a switch of the bang-bang
  // profile), a row at t_{k+1} − δ carries the former, with u_k clamped into the interval at
  // knot k+1 so the row is admissible; linear interpolation of the table then reproduces the
  // profile instead of averaging across the switch.
  const double limit = constraints_.limits().voltage_limit;
  SpeedProfile out = profile;
  auto clear = [](auto&... vectors) { (vectors.clear(), ...); };
  clear(out.s, out.t, out.rate, out.accel, out.poses, out.v, out.controls, out.reactions,
        out.tangents, out.max_rate, out.controllable_rate, out.active);
  auto copy = [&](std::size_t k) {
    out.s.push_back(profile.s[k]);
    out.t.push_back(profile.t[k]);
    out.rate.push_back(profile.rate[k]);
    out.accel.push_back(profile.accel[k]);
    out.poses.push_back(profile.poses[k]);
    out.v.push_back(profile.v[k]);
    out.tangents.push_back(profile.tangents[k]);
    out.controls.push_back(profile.controls[k]);
    out.reactions.push_back(profile.reactions[k]);
    out.max_rate.push_back(profile.max_rate[k]);
    out.controllable_rate.push_back(profile.controllable_rate[k]);
    out.active.push_back(profile.active[k]);
  };
  for (std::size_t k = 0; k < profile.t.size(); ++k) {
    if (k > 0) {
      const AccelInterval interval = admissibleAcceleration(coefficients_[k], profile.rate[k]);
      const double accel = interval.empty()
                               ? profile.accel[k]
                               : std::clamp(profile.accel[k - 1], interval.lo, interval.hi);
      Vec3 U = pathControls(*vehicle_, maps_[k], profile.rate[k], accel);
      if (std::isfinite(limit)) U = U.cwiseMax(-limit).cwiseMin(limit);
      if ((U - profile.controls[k]).norm() > kSwitchVoltageJump) {
        const double delta = std::min(1e-6, 1e-2 * (profile.t[k] - profile.t[k - 1]));
        copy(k);  // the state of knot k (its change over δ is below round-off of interest)
        out.t.back() -= delta;
        out.accel.back() = accel;
        out.controls.back() = U;
        out.reactions.back() = reactions(*vehicle_, profile.v[k], U);
        out.active.back() = accel == interval.hi   ? interval.hi_constraint
                            : accel == interval.lo ? interval.lo_constraint
                                                   : -1;
      }
    }
    copy(k);
  }
  profile = std::move(out);
}

void evaluateProfile(const Vehicle& vehicle, const ProfileConstraintSet& constraints,
                     const std::vector<PathVelocityMap>& maps,
                     const std::vector<PhaseConstraints>& rows, SpeedProfile& profile) {
  const std::size_t n = profile.s.size();
  profile.v.resize(n);
  profile.tangents.resize(n);
  profile.controls.resize(n);
  profile.reactions.resize(n);
  profile.active.assign(n, -1);
  const double limit = constraints.limits().voltage_limit;
  for (std::size_t k = 0; k < n; ++k) {
    const AccelInterval interval = admissibleAcceleration(rows[k], profile.rate[k]);
    double accel = profile.accel[k];
    // Round-off can leave s̈ a hair outside the exact interval; the controls use the interval.
    if (!interval.empty()) accel = std::clamp(accel, interval.lo, interval.hi);
    const double tol = 1e-9 * (1 + std::abs(accel));
    if (std::abs(accel - interval.hi) <= tol)
      profile.active[k] = interval.hi_constraint;
    else if (std::abs(accel - interval.lo) <= tol)
      profile.active[k] = interval.lo_constraint;
    profile.accel[k] = accel;
    profile.v[k] = maps[k].e * profile.rate[k];
    profile.tangents[k] = maps[k].e;
    Vec3 U = pathControls(vehicle, maps[k], profile.rate[k], accel);
    if (std::isfinite(limit)) U = U.cwiseMax(-limit).cwiseMin(limit);
    profile.controls[k] = U;
    profile.reactions[k] = reactions(vehicle, profile.v[k], U);
  }
}

// ---- Verification ----

ProfileVerification verifyProfile(const Vehicle& vehicle, const ProfileLimits& limits,
                                  const SpeedProfile& profile,
                                  const ProfileVerificationOptions& options) {
  ProfileVerification out;
  const std::size_t n = profile.t.size();
  if (n < 2) throw InputError("profile", "needs at least 2 knots");
  SimState start = SimState::Zero();
  start.head<3>() = profile.poses.front();
  start.segment<3>(3) = profile.v.front();
  SimulationOptions sim;
  sim.t_end = profile.t.back();
  sim.sample_interval = options.resolution;
  sim.max_step = options.resolution;
  sim.breakpoints = profile.t;  // the interpolated controls have a kink at every knot
  const SimulationResult replay = simulate(
      vehicle, start, profile.t.front(), tableControl(profile.t, profile.controls, false), {}, sim);
  ReplayChecks checks(vehicle, limits.reaction_margin, limits.voltage_limit, limits.friction,
                      nullptr, options, nullptr);
  std::size_t knot = 0;
  for (std::size_t i = 0; i < replay.t.size(); ++i) {
    const double t = replay.t[i];
    const SimState& state = replay.states[i];
    const Vec3 v = state.segment<3>(3);
    checks.sample(t, state.head<2>(), v, replay.controls[i]);
    const MotionQuantities q = motionQuantities(vehicle, v, replay.controls[i]);
    out.max_speed = std::max(out.max_speed, q.speed);
    out.max_yaw_rate = std::max(out.max_yaw_rate, std::abs(q.yaw_rate));
    out.max_acceleration = std::max(out.max_acceleration, q.acceleration.norm());
    out.max_yaw_acceleration = std::max(out.max_yaw_acceleration, std::abs(q.yaw_acceleration));
    // The profile between knots (s̈ constant on each knot interval; e and the pose linear in s),
    // for the deviation figures.
    while (knot + 2 < n && profile.t[knot + 1] <= t) ++knot;
    const double tau = std::clamp(t - profile.t[knot], 0.0, profile.t[knot + 1] - profile.t[knot]);
    const double rate_ref = profile.rate[knot] + profile.accel[knot] * tau;
    const double ds = profile.s[knot + 1] - profile.s[knot];
    const double w =
        ds > 0 ? std::clamp((profile.rate[knot] + 0.5 * profile.accel[knot] * tau) * tau / ds, 0.0,
                            1.0)
               : 0.0;
    const Vec3 v_ref =
        ((1 - w) * profile.tangents[knot] + w * profile.tangents[knot + 1]) * rate_ref;
    const Vec3 pose_ref = (1 - w) * profile.poses[knot] + w * profile.poses[knot + 1];
    out.max_rate_error = std::max(out.max_rate_error, (v - v_ref).norm());
    out.max_position_error =
        std::max(out.max_position_error, (state.head<2>() - pose_ref.head<2>()).norm());
  }
  checks.close();
  const ReplayExtremes& extremes = checks.extremes();
  out.min_reaction_margin = extremes.min_reaction_margin;
  out.min_reaction_margin_time = extremes.min_reaction_margin_time;
  out.max_voltage = extremes.max_voltage;
  if (checks.frictionChecked()) out.min_friction_margin = extremes.min_friction_margin;
  out.checks = extremes.checks;
  out.final_speed = replay.states.back().segment<3>(3).norm();
  auto holds = [](double peak, const std::optional<double>& cap) {
    return !cap || peak <= *cap * (1 + kMotionLimitTolerance);
  };
  out.motion_limits_held = holds(out.max_speed, limits.max_speed) &&
                           holds(out.max_yaw_rate, limits.max_yaw_rate) &&
                           holds(out.max_acceleration, limits.max_acceleration) &&
                           holds(out.max_yaw_acceleration, limits.max_yaw_acceleration);
  out.passed = checks.dynamicsWithinTolerance() && out.motion_limits_held;
  return out;
}

}  // namespace omniplan
