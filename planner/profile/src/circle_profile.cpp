#include "omniplan/profile/circle_profile.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/simulate.hpp"

namespace omniplan {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// A tangent-heading run never reaches a rate where |s̈| = 0 (the time diverges logarithmically);
// long runs stop this far below ω* and cruise there instead (a relative time loss of ~1e-12).
constexpr double kTopFraction = 1 - 1e-12;
// The voltages change from one arc to the next over this short ramp (the knots must increase).
constexpr double kSwitchRamp = 1e-6;  // s

// ∫ dw / q and ∫ w dw / q over [w0, w1] for q = B w² + C w + D > 0 there, in closed form.
void quadraticIntegrals(double B, double C, double D, double w0, double w1, double& i0,
                        double& i1) {
  const double width = w1 - w0;
  if (B == 0) {
    if (C == 0) {
      i0 = width / D;
      i1 = (w1 * w1 - w0 * w0) / (2 * D);
    } else {
      i0 = std::log1p(C * width / (C * w0 + D)) / C;
      i1 = width / C - D / C * i0;
    }
    return;
  }
  const double disc = C * C - 4 * B * D;
  if (std::abs(disc) <= 1e-14 * C * C) {  // double root r: q = B (w − r)²
    const double r = -C / (2 * B);
    i0 = (1 / (w0 - r) - 1 / (w1 - r)) / B;
    i1 = (std::log1p(width / (w0 - r)) + r * (1 / (w0 - r) - 1 / (w1 - r))) / B;
    return;
  }
  if (disc > 0) {  // q = B (w − ra)(w − rb); partial fractions, logs as log1p for accuracy
    const double root = std::sqrt(disc);
    const double q = -0.5 * (C + (C >= 0 ? root : -root));
    const double ra = q / B, rb = D / q;
    const double la = std::log1p(width / (w0 - ra)), lb = std::log1p(width / (w0 - rb));
    const double scale = 1 / (B * (ra - rb));
    i0 = scale * (la - lb);
    i1 = scale * (ra * la - rb * lb);
    return;
  }
  const double k = std::sqrt(-disc);
  i0 = 2 / k * (std::atan((2 * B * w1 + C) / k) - std::atan((2 * B * w0 + C) / k));
  const double q0 = (B * w0 + C) * w0 + D, q1 = (B * w1 + C) * w1 + D;
  i1 = std::log(q1 / q0) / (2 * B) - C / (2 * B) * i0;
}

// Real roots of B w² + C w + D strictly inside (lo, hi).
void rootsInside(double B, double C, double D, double lo, double hi, std::vector<double>& out) {
  auto keep = [&](double r) {
    if (r > lo && r < hi) out.push_back(r);
  };
  if (B == 0) {
    if (C != 0) keep(-D / C);
    return;
  }
  const double disc = C * C - 4 * B * D;
  if (disc < 0) return;
  const double root = std::sqrt(disc);
  const double q = -0.5 * (C + (C >= 0 ? root : -root));
  if (q == 0) {
    keep(0.0);
    return;
  }
  keep(q / B);
  keep(D / q);
}

// RK4 step of (s, ω)' = (ω, s̈(s, ω)).
template <class Accel>
void rk4Step(const Accel& accel, double& s, double& w, double h) {
  const double k1s = w, k1w = accel(s, w);
  const double k2s = w + 0.5 * h * k1w, k2w = accel(s + 0.5 * h * k1s, k2s);
  const double k3s = w + 0.5 * h * k2w, k3w = accel(s + 0.5 * h * k2s, k3s);
  const double k4s = w + h * k3w, k4w = accel(s + h * k3s, k4s);
  s += h / 6 * (k1s + 2 * k2s + 2 * k3s + k4s);
  w += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
}

// Golden-section search for the minimiser of f on [lo, hi] (f unimodal there).
template <class F>
double goldenMinimum(const F& f, double lo, double hi) {
  const double ratio = 0.5 * (std::sqrt(5.0) - 1);
  double a = lo, b = hi;
  double x1 = b - ratio * (b - a), x2 = a + ratio * (b - a);
  double f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 80 && b - a > 1e-13 * (1 + std::abs(a)); ++it) {
    if (f1 <= f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - ratio * (b - a), f1 = f(x1);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + ratio * (b - a), f2 = f(x2);
    }
  }
  return f1 <= f2 ? x1 : x2;
}

// Minimum of f over a periodic grid of `n` phases in [0, 2π), refined by golden section around
// the best grid point. Returns the phase.
template <class F>
double periodicMinimum(const F& f, int n) {
  const double step = 2 * kPi / n;
  int best = 0;
  double best_value = kInfinity;
  for (int j = 0; j < n; ++j) {
    const double value = f(j * step);
    if (value < best_value) best_value = value, best = j;
  }
  const double phase = goldenMinimum(f, (best - 1) * step, (best + 1) * step);
  return f(phase) < best_value ? phase : best * step;
}

struct Knot {
  double t, s, rate, accel;
};

}  // namespace

// ---- Geometry ----

PathPoint circlePoint(const CircleSpec& spec, double s) {
  const double sign = spec.clockwise ? -1.0 : 1.0;
  const double R = spec.radius, phase = sign * s;
  const double c = std::cos(phase), si = std::sin(phase);
  PathPoint p;
  p.s = s;
  p.pose = Vec3(R * c, R * si, 0.0);
  p.d1 = Vec3(-sign * R * si, sign * R * c, 0.0);
  p.d2 = Vec3(-R * c, -R * si, 0.0);
  if (spec.heading == CircleHeading::Tangent) {
    p.pose(2) = phase + (spec.clockwise ? kPi : 0.0);
    p.d1(2) = sign;
  } else {
    p.pose(2) = spec.course_angle;
  }
  return p;
}

Path circlePath(const CircleSpec& spec, double laps, int samples_per_lap) {
  input_ranges::positiveNumber(laps, "laps");
  if (samples_per_lap < 2) throw InputError("samples_per_lap", "must be at least 2");
  const int n = std::max(2, static_cast<int>(std::ceil(laps * samples_per_lap)));
  const double total = 2 * kPi * laps;
  std::vector<PathPoint> points(n + 1);
  for (int k = 0; k <= n; ++k) points[k] = circlePoint(spec, total * k / n);
  return Path(std::move(points));
}

PhaseConstraints circleConstraints(const ProfileConstraintSet& constraints, const CircleSpec& spec,
                                   double s) {
  return constraints.coefficients(pathVelocityMap(constraints.vehicle(), circlePoint(spec, s)));
}

// ---- Tangent heading in closed form ----

RateIntegral tangentRunIntegral(const PhaseConstraints& rows, double rate, bool upper) {
  RateIntegral out;
  if (!(rate > 0)) return out;
  // Breakpoints: where two rows of the bounding side cross.
  std::vector<double> cuts{0.0, rate};
  for (int i = 0; i < rows.count; ++i) {
    const PhaseConstraint& ri = rows.rows[i];
    if (ri.a == 0 || (ri.a < 0) != upper) continue;
    for (int j = i + 1; j < rows.count; ++j) {
      const PhaseConstraint& rj = rows.rows[j];
      if (rj.a == 0 || (rj.a < 0) != upper) continue;
      rootsInside(rj.b / rj.a - ri.b / ri.a, rj.c / rj.a - ri.c / ri.a, rj.d / rj.a - ri.d / ri.a,
                  0.0, rate, cuts);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double w0 = cuts[k], w1 = cuts[k + 1];
    if (!(w1 > w0)) continue;
    const AccelInterval interval = admissibleAcceleration(rows, 0.5 * (w0 + w1));
    const int j = upper ? interval.hi_constraint : interval.lo_constraint;
    if (j < 0) continue;  // unbounded |s̈|: no time spent
    const double accel = upper ? interval.hi : -interval.lo;
    if (!(accel > 0))
      throw std::logic_error("internal: the run is not monotone below the rate " +
                             std::to_string(rate));
    // |s̈| = q_j(w)/|a_j| on this piece.
    const PhaseConstraint& row = rows.rows[j];
    double i0 = 0, i1 = 0;
    quadraticIntegrals(row.b, row.c, row.d, w0, w1, i0, i1);
    out.time += std::abs(row.a) * i0;
    out.angle += std::abs(row.a) * i1;
  }
  return out;
}

namespace {

// Exact tangent-heading lap profile: accelerate at the upper bound, (cruise,) brake at the
// lower bound; the switching rate makes the two angles add up to the laps.
// The switching rate of the exact tangent-heading laps: the accelerating and braking angles add
// up to the laps (bisection; the sum increases with the rate), or, when they cannot, cruising
// just below ω* makes up the rest.
// Inside this file only: no tangent-heading lap profile (the public calls return kNoProfile).
struct NoLapProfile : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct TangentSwitch {
  double rate = 0, cruise_angle = 0;
  RateIntegral up, down;
  double time() const { return up.time + cruise_angle / rate + down.time; }
};

TangentSwitch tangentSwitch(const PhaseConstraints& rows, double laps) {
  const double total = 2 * kPi * laps;
  int binding = -1;
  const double steady = maxSteadyRate(rows, &binding);
  if (!(steady > 0)) throw NoLapProfile("no feasible profile: the vehicle cannot move at all");
  auto excess = [&](double w) {
    return tangentRunIntegral(rows, w, true).angle + tangentRunIntegral(rows, w, false).angle -
           total;
  };
  double top = steady;
  if (!std::isfinite(top)) {  // no steady limit: bracket by doubling
    top = 1;
    while (excess(top) < 0) top *= 2;
  } else if (rows.rows[binding].a != 0) {
    top *= kTopFraction;
  }
  TangentSwitch out;
  out.rate = top;
  const double at_top = excess(top);
  if (at_top <= 0) {
    out.cruise_angle = -at_top;
  } else {
    double lo = 0, hi = top;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * top; ++it) {
      const double mid = 0.5 * (lo + hi);
      (excess(mid) < 0 ? lo : hi) = mid;
    }
    out.rate = 0.5 * (lo + hi);
  }
  out.up = tangentRunIntegral(rows, out.rate, true);
  out.down = tangentRunIntegral(rows, out.rate, false);
  return out;
}

// Exact tangent-heading lap profile: accelerate at the upper bound, (cruise,) brake at the
// lower bound.
LapProfile tangentLaps(const Vehicle& vehicle, const ProfileConstraintSet& set,
                       const CircleSpec& spec, double laps, const LapProfileOptions& options) {
  const PhaseConstraints rows = circleConstraints(set, spec, 0.0);
  const double total = 2 * kPi * laps;
  const TangentSwitch sw = tangentSwitch(rows, laps);
  const RateIntegral& up = sw.up;
  const RateIntegral& down = sw.down;
  const double switch_rate = sw.rate, cruise_angle = sw.cruise_angle;
  LapProfile out;
  out.method = "exact bang-bang";
  out.peak_rate = switch_rate;
  out.cruise_time = cruise_angle / switch_rate;
  out.min_time = sw.time();

  // Knots: RK4 in time along each arc (the accel/brake arcs from their rest ends).
  auto upper = [&](double, double w) { return admissibleAcceleration(rows, w).hi; };
  auto lower = [&](double, double w) { return admissibleAcceleration(rows, w).lo; };
  auto reversedLower = [&](double, double w) { return -admissibleAcceleration(rows, w).lo; };
  const int substeps = 4;
  std::vector<Knot> knots;
  auto steps = [&](double duration) {
    return std::max(1, static_cast<int>(std::ceil(duration / options.knot_interval)));
  };
  // Acceleration arc on [0, up.time − ramp].
  {
    const double span = std::max(up.time - kSwitchRamp, 0.5 * up.time);
    const int n = steps(span);
    const double h = span / n;
    double s = 0, w = 0;
    for (int k = 0; k <= n; ++k) {
      knots.push_back({k * h, s, w, upper(s, w)});
      if (k < n)
        for (int i = 0; i < substeps; ++i) rk4Step(upper, s, w, h / substeps);
    }
  }
  if (out.cruise_time > 2 * kSwitchRamp) {  // (a shorter cruise is the ramp itself)
    const double span = out.cruise_time - kSwitchRamp;
    const int n = steps(span);
    const double h = span / n;
    for (int k = 0; k <= n; ++k)
      knots.push_back({up.time + k * h, up.angle + switch_rate * k * h, switch_rate, 0.0});
  }
  // Braking arc, integrated backward from rest at the end.
  {
    const int n = steps(down.time);
    const double h = down.time / n;
    std::vector<Knot> arc(n + 1);
    double s = 0, w = 0;  // s: angle before the end
    for (int k = n; k >= 0; --k) {
      arc[k] = {out.min_time - (n - k) * h, total - s, w, lower(s, w)};
      if (k > 0)
        for (int i = 0; i < substeps; ++i) rk4Step(reversedLower, s, w, h / substeps);
    }
    arc.front().t = up.time + out.cruise_time;  // exact, against round-off in (n − k) h
    knots.insert(knots.end(), arc.begin(), arc.end());
  }
  SpeedProfile& profile = out.profile;
  std::vector<PathVelocityMap> maps;
  for (const Knot& knot : knots) {
    profile.t.push_back(knot.t);
    profile.s.push_back(knot.s);
    profile.rate.push_back(knot.rate);
    profile.accel.push_back(knot.accel);
    const PathPoint point = circlePoint(spec, knot.s);
    profile.poses.push_back(point.pose);
    maps.push_back(pathVelocityMap(vehicle, point));
  }
  const double mvc = maxVelocity(rows);
  profile.max_rate.assign(knots.size(), mvc);
  profile.controllable_rate = profile.rate;
  evaluateProfile(vehicle, set, maps, std::vector<PhaseConstraints>(knots.size(), rows), profile);
  return out;
}

LapProfile discreteLaps(const Vehicle& vehicle, const CircleSpec& spec, const ProfileLimits& limits,
                        double laps, const LapProfileOptions& options) {
  const Path path = circlePath(spec, laps, options.samples_per_lap);
  const PathProfiler profiler(vehicle, path, limits);
  LapProfile out;
  out.method = "discrete reachability";
  ProfileResult solved = profiler.solve();
  out.status = solved.status;
  out.message = std::move(solved.message);
  if (solved.status != ProfileStatus::kSolved) return out;
  out.profile = std::move(solved.profile);
  out.min_time = out.profile.duration();
  out.peak_rate = *std::max_element(out.profile.rate.begin(), out.profile.rate.end());
  if (options.error_estimate && options.samples_per_lap >= 8) {
    const Path coarse = circlePath(spec, laps, options.samples_per_lap / 2);
    const ProfileResult coarse_result = PathProfiler(vehicle, coarse, limits).solve();
    if (coarse_result.status == ProfileStatus::kSolved)
      out.min_time_error_estimate = std::abs(coarse_result.profile.duration() - out.min_time);
  }
  return out;
}

}  // namespace

LapProfile minimumTimeLaps(const Vehicle& vehicle, const CircleSpec& spec,
                           const ProfileLimits& limits, double laps,
                           const LapProfileOptions& options) {
  input_ranges::positiveNumber(laps, "laps");
  input_ranges::positiveNumber(spec.radius, "radius");
  if (!(options.knot_interval > 0)) throw InputError("knot_interval", "must be positive");
  const ProfileConstraintSet set(vehicle, limits);
  if (spec.heading != CircleHeading::Tangent)
    return discreteLaps(vehicle, spec, limits, laps, options);
  try {
    LapProfile out = tangentLaps(vehicle, set, spec, laps, options);
    out.status = ProfileStatus::kSolved;
    return out;
  } catch (const NoLapProfile& e) {
    LapProfile none;
    none.message = e.what();
    return none;
  }
}

double minimumLapTime(const Vehicle& vehicle, const CircleSpec& spec, const ProfileLimits& limits,
                      double laps) {
  if (spec.heading == CircleHeading::Tangent) {  // the time needs no profile
    input_ranges::positiveNumber(laps, "laps");
    try {
      return tangentSwitch(circleConstraints(ProfileConstraintSet(vehicle, limits), spec, 0.0),
                           laps)
          .time();
    } catch (const NoLapProfile&) {
      return kInfinity;
    }
  }
  LapProfileOptions options;
  options.error_estimate = false;
  const LapProfile out = minimumTimeLaps(vehicle, spec, limits, laps, options);
  return out.status == ProfileStatus::kSolved ? out.min_time : kInfinity;
}

// ---- Analysis ----

namespace {

// The constraint rows of one circle at a phase s, and the s̈ bound they give.
struct CircleRows {
  const ProfileConstraintSet& set;
  const CircleSpec& spec;
  bool tangent;
  PhaseConstraints constant;  // at s = 0: the tangent heading's rows, which do not depend on s

  PhaseConstraints at(double s) const { return circleConstraints(set, spec, s); }
  // s̈ bound at (s, ω).
  double upper(double s, double w) const {
    return admissibleAcceleration(tangent ? constant : at(s), w).hi;
  }
};

// The tangent heading: limits, speed-up times and the uniform run, all exact.
void analyzeTangentCircle(const CircleRows& circle, CircleAnalysis& out) {
  const PhaseConstraints& constant_rows = circle.constant;
  out.phases = {0.0};
  out.max_steady_rate = maxSteadyRate(constant_rows, &out.steady_binding);
  out.max_rate = maxVelocity(constant_rows);
  out.accel_at_rest = admissibleAcceleration(constant_rows, 0.0);
  out.speedup_method = "exact: closed-form integral of dw / max accel(w)";
  if (std::isfinite(out.max_steady_rate) && out.max_steady_rate > 0) {
    out.time_to_95 = tangentRunIntegral(constant_rows, 0.95 * out.max_steady_rate, true).time;
    const RateIntegral r99 = tangentRunIntegral(constant_rows, 0.99 * out.max_steady_rate, true);
    out.time_to_99 = r99.time;
    out.angle_to_99 = r99.angle;
  } else {
    out.time_to_95 = out.time_to_99 = kInfinity;
  }
  // Uniform: ω = a t is safe while every row at s̈ = a stays ≥ 0.
  UniformComparison& u = out.uniform;
  u.unsafe_rate = kInfinity;
  for (int k = 0; k < constant_rows.count; ++k) {
    const PhaseConstraint& row = constant_rows.rows[k];
    const double r = firstExit(row.b, row.c, row.d + row.a * u.accel);
    if (r < u.unsafe_rate) u.unsafe_rate = r, u.binding = k;
  }
  u.unsafe_time = u.unsafe_rate / u.accel;
  u.unsafe_phase = 0.5 * u.accel * u.unsafe_time * u.unsafe_time;
  if (std::isfinite(u.unsafe_rate))
    u.optimum_time = tangentRunIntegral(constant_rows, u.unsafe_rate, true).time;
}

// A heading that turns with the phase: lap-wide limits from a phase grid, refined at the worst
// phase.
void phaseGridLimits(const CircleRows& circle, const CircleAnalysisOptions& options,
                     CircleAnalysis& out) {
  auto rowsAt = [&](double s) { return circle.at(s); };
  const int m = std::max(8, options.steady_phase_samples);
  for (int j = 0; j < m; ++j) {
    const double phase = 2 * kPi * j / m;
    const PhaseConstraints rows = rowsAt(phase);
    out.steady_phases.push_back(phase);
    out.steady_by_phase.push_back(maxSteadyRate(rows));
    out.max_rate_by_phase.push_back(maxVelocity(rows));
    out.rest_by_phase.push_back(admissibleAcceleration(rows, 0.0));
  }
  auto steadyAt = [&](double s) { return maxSteadyRate(rowsAt(s)); };
  out.steady_phase = periodicMinimum(steadyAt, m);
  const PhaseConstraints worst = rowsAt(out.steady_phase);
  out.max_steady_rate = maxSteadyRate(worst, &out.steady_binding);
  out.max_rate =
      maxVelocity(rowsAt(periodicMinimum([&](double s) { return maxVelocity(rowsAt(s)); }, m)));
  const double lo_phase =
      periodicMinimum([&](double s) { return -admissibleAcceleration(rowsAt(s), 0.0).lo; }, m);
  const double hi_phase =
      periodicMinimum([&](double s) { return admissibleAcceleration(rowsAt(s), 0.0).hi; }, m);
  const AccelInterval lo_at = admissibleAcceleration(rowsAt(lo_phase), 0.0);
  const AccelInterval hi_at = admissibleAcceleration(rowsAt(hi_phase), 0.0);
  out.accel_at_rest.lo = lo_at.lo;
  out.accel_at_rest.lo_constraint = lo_at.lo_constraint;
  out.accel_at_rest.hi = hi_at.hi;
  out.accel_at_rest.hi_constraint = hi_at.hi_constraint;
  out.speedup_method = "RK4 in time of (s, w)' = (w, max accel(s, w)), step " +
                       std::to_string(options.speedup_step * 1e3) + " ms";
  for (int j = 0; j < options.phase_samples; ++j)
    out.phases.push_back(2 * kPi * j / std::max(1, options.phase_samples));
}

// The uniform run in time, ω = a t, s = a t²/2: the first time some row at s̈ = a fails (scan,
// then bisection), and the row that fails.
void uniformRunFailure(const CircleRows& circle, const CircleAnalysisOptions& options,
                       const std::vector<double>& max_rate_by_phase, UniformComparison& u) {
  auto margin = [&](double t) {
    const PhaseConstraints rows = circle.at(0.5 * u.accel * t * t);
    double worst = kInfinity;
    for (int k = 0; k < rows.count; ++k)
      worst = std::min(worst, rows.rows[k].value(u.accel, u.accel * t));
    return worst;
  };
  u.unsafe_time = kInfinity;
  u.unsafe_rate = kInfinity;
  const double dt = 1e-3;
  const double rate_cap = 4 * *std::max_element(max_rate_by_phase.begin(), max_rate_by_phase.end());
  for (double t = 0; u.accel * t <= rate_cap && t < options.max_run_time; t += dt) {
    if (margin(t) < 0) {
      double lo = std::max(0.0, t - dt), hi = t;
      if (margin(lo) < 0) hi = lo;
      for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
        const double mid = 0.5 * (lo + hi);
        (margin(mid) < 0 ? hi : lo) = mid;
      }
      u.unsafe_time = hi;
      u.unsafe_rate = u.accel * hi;
      u.unsafe_phase = 0.5 * u.accel * hi * hi;
      const PhaseConstraints rows = circle.at(u.unsafe_phase);
      double worst = kInfinity;
      for (int k = 0; k < rows.count; ++k) {
        const double value = rows.rows[k].value(u.accel, u.unsafe_rate);
        if (value < worst) worst = value, u.binding = k;
      }
      break;
    }
  }
}

// When the maximum-acceleration run (RK4 in time) reaches the rate where the uniform run fails,
// unless its interval closes first.
void uniformRunOptimum(const CircleRows& circle, const CircleAnalysisOptions& options,
                       UniformComparison& u) {
  if (!std::isfinite(u.unsafe_rate)) return;
  auto upperAt = [&](double s, double w) { return circle.upper(s, w); };
  const double h = options.speedup_step;
  double s = 0, w = 0, t = 0;
  while (w < u.unsafe_rate && t < options.max_run_time) {
    const double w_before = w;
    if (admissibleAcceleration(circle.at(s), w).empty()) break;
    rk4Step(upperAt, s, w, h);
    t += h;
    if (w >= u.unsafe_rate)
      u.optimum_time = t - h + h * (u.unsafe_rate - w_before) / (w - w_before);
  }
}

// The time-optimal speed-up from rest at s = 0, in time (RK4), sampled every 5 ms as a
// profile; for the fixed heading it also gives the times to 95% and 99% of ω*.
void speedUpFromRest(const CircleRows& circle, const CircleAnalysisOptions& options,
                     CircleAnalysis& out) {
  auto upperAt = [&](double s, double w) { return circle.upper(s, w); };
  const double h = options.speedup_step;
  const double target = 0.99 * out.max_steady_rate;
  double to_95 = kInfinity, to_99 = kInfinity, angle_99 = 0;
  double s = 0, w = 0, t = 0;
  const long every = std::max(1L, std::lround(5e-3 / h));
  long step = 0;
  while (w < target) {
    if (t >= options.max_run_time)
      throw SimulationError(SimulationError::Kind::kTooManySteps,
                            (std::ostringstream() << "the speed-up from rest has not reached "
                                                     "99% of w* = "
                                                  << out.max_steady_rate << " rad/s after "
                                                  << options.max_run_time << " s")
                                .str());
    if (step++ % every == 0) {
      out.speedup.t.push_back(t);
      out.speedup.s.push_back(s);
      out.speedup.rate.push_back(w);
    }
    const double w_before = w;
    rk4Step(upperAt, s, w, h);
    t += h;
    auto crossed = [&](double level, double& when) {
      if (w_before < level && w >= level && !std::isfinite(when))
        when = t - h + h * (level - w_before) / (w - w_before);
    };
    crossed(0.95 * out.max_steady_rate, to_95);
    crossed(target, to_99);
    if (w >= target) angle_99 = s;
  }
  if (out.speedup.t.back() < t) {  // the last step, at or just past 0.99 ω*
    out.speedup.t.push_back(t);
    out.speedup.s.push_back(s);
    out.speedup.rate.push_back(w);
  }
  if (!circle.tangent) {  // the tangent heading has them exactly
    out.time_to_95 = to_95;
    out.time_to_99 = to_99;
    out.angle_to_99 = angle_99;
  }
}

// Interval table over rates up to the lowest maximum velocity curve (or 1.5 ω*).
void intervalTable(const CircleRows& circle, const CircleAnalysisOptions& options,
                   CircleAnalysis& out) {
  const double rate_top = std::isfinite(out.max_rate) ? out.max_rate : 1.5 * out.max_steady_rate;
  const int nr = std::max(2, options.rate_samples);
  for (int r = 0; r < nr; ++r) out.rates.push_back(rate_top * r / (nr - 1));
  for (double phase : out.phases) {
    const PhaseConstraints rows = circle.tangent ? circle.constant : circle.at(phase);
    std::vector<AccelInterval> row;
    for (double w : out.rates) row.push_back(admissibleAcceleration(rows, w));
    out.intervals.push_back(row);
  }
}

// The speed-up as a profile (s̈ at its upper bound), with voltages and reactions, so that it
// can be verified by re-simulation like any other.
void evaluateSpeedUp(const Vehicle& vehicle, const CircleRows& circle, SpeedProfile& run) {
  std::vector<PathVelocityMap> maps;
  std::vector<PhaseConstraints> rows;
  for (std::size_t i = 0; i < run.t.size(); ++i) {
    const PathPoint point = circlePoint(circle.spec, run.s[i]);
    maps.push_back(pathVelocityMap(vehicle, point));
    rows.push_back(circle.tangent ? circle.constant : circle.set.coefficients(maps.back()));
    const AccelInterval interval = admissibleAcceleration(rows.back(), run.rate[i]);
    run.accel.push_back(interval.hi);
    run.poses.push_back(point.pose);
    run.max_rate.push_back(maxVelocity(rows.back()));
  }
  run.controllable_rate = run.max_rate;
  evaluateProfile(vehicle, circle.set, maps, rows, run);
}

}  // namespace

CircleAnalysis analyzeCircle(const Vehicle& vehicle, const CircleSpec& spec,
                             const ProfileLimits& limits, const CircleAnalysisOptions& options) {
  if (!(spec.radius > 0) || !std::isfinite(spec.radius))
    throw InputError("radius", "must be a positive number");
  if (!(options.uniform_accel > 0) || !std::isfinite(options.uniform_accel))
    throw InputError("uniform_accel", "must be a positive number");
  const ProfileConstraintSet set(vehicle, limits);
  CircleAnalysis out;
  out.spec = spec;
  out.limits = limits;
  for (int k = 0; k < set.count(); ++k) out.constraint_names.push_back(set.name(k));
  const double standing = vehicle.staticMargin();  // min_i d_i g: N at rest
  if (standing < limits.reaction_margin) {
    out.message = "the vehicle cannot even stand: its smallest static reaction " +
                  std::to_string(standing) + " N is below the margin " +
                  std::to_string(limits.reaction_margin) + " N";
    return out;
  }
  const CircleRows circle{set, spec, spec.heading == CircleHeading::Tangent,
                          circleConstraints(set, spec, 0.0)};
  out.uniform.accel = options.uniform_accel;
  if (circle.tangent) {
    analyzeTangentCircle(circle, out);
  } else {
    phaseGridLimits(circle, options, out);
    uniformRunFailure(circle, options, out.max_rate_by_phase, out.uniform);
    uniformRunOptimum(circle, options, out.uniform);
  }
  speedUpFromRest(circle, options, out);
  intervalTable(circle, options, out);
  evaluateSpeedUp(vehicle, circle, out.speedup);
  out.status = ProfileStatus::kSolved;
  return out;
}

}  // namespace omniplan
