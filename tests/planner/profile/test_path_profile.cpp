// Path profiles: the phase-plane constraint rows, the closed-form per-point answers against brute
// force, the discrete reachability solver against a dynamic programme and against the exact
// tangent-circle optimum, saturation (time-optimality) and re-simulation.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <random>

#include "omniplan/dynamics/model.hpp"
#include "omniplan/profile/circle_profile.hpp"
#include "omniplan/profile/path_profile.hpp"
#include "planner/profile/profile_fixtures.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;
using test::limitsWith;
using test::paperVehicle;
using test::sCurvePoses;

TEST_CASE("path velocity map: v = e ṡ and e′ is the derivative of e", "[profile]") {
  const Vehicle& vehicle = paperVehicle();
  for (CircleHeading heading : {CircleHeading::Tangent, CircleHeading::Fixed}) {
    CircleSpec spec;
    spec.radius = 0.8;
    spec.heading = heading;
    spec.course_angle = 0.3;
    for (double s : {0.0, 0.7, 2.5, 5.9}) {
      const PathPoint p = circlePoint(spec, s);
      const PathVelocityMap map = pathVelocityMap(vehicle, p);
      // v from the pose rate (docs/model.md §2) with (ẋ, ẏ, θ̇) = p′ ṡ.
      const double rate = 1.7;
      REQUIRE((map.e * rate - pseudovelocities(vehicle, p.pose(2), p.d1 * rate)).norm() < 1e-12);
      const double h = 1e-5;
      const Vec3 fd = (pathVelocityMap(vehicle, circlePoint(spec, s + h)).e -
                       pathVelocityMap(vehicle, circlePoint(spec, s - h)).e) /
                      (2 * h);
      REQUIRE((fd - map.de).norm() < 1e-8);
      // The paper's Example II motion: v1 = 0, v2 = R ω, v3 = Λ ω.
      if (heading == CircleHeading::Tangent)
        REQUIRE((map.e - Vec3(0, spec.radius, vehicle.lambda())).norm() < 1e-12);
      else
        REQUIRE(map.e(2) == 0);
    }
  }
}

TEST_CASE("constraint rows reproduce the constraints at every (s̈, ṡ)", "[profile]") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(trial));
    const ProfileConstraintSet set(vehicle, limitsWith(20.0, 0.3, 0.8));
    REQUIRE(set.count() == 15);
    PathPoint point;
    point.pose = Vec3(0.1, -0.2, test::uniform(rng, -3, 3));
    point.d1 = test::randomDirection(rng);
    point.d2 = 2.0 * test::randomDirection(rng);
    const PathVelocityMap map = pathVelocityMap(vehicle, point);
    const PhaseConstraints rows = set.coefficients(map);
    for (int sample = 0; sample < 5; ++sample) {
      const double rate = test::uniform(rng, -3, 3), accel = test::uniform(rng, -5, 5);
      const Vec3 v = map.e * rate;
      const Vec3 U = pathControls(vehicle, map, rate, accel);
      // The controls really produce v̇ = e s̈ + e′ ṡ² (forward dynamics, docs/model.md §3).
      REQUIRE((vdot(vehicle, v, U) - (map.e * accel + map.de * rate * rate)).norm() < 1e-9);
      std::array<double, kMaxProfileConstraints> direct{};
      set.values(v, U, direct);
      for (int k = 0; k < set.count(); ++k) {
        INFO(set.name(k));
        REQUIRE(rows.rows[k].value(accel, rate) ==
                Approx(direct[k]).margin(1e-9 * (1 + std::abs(direct[k]))));
      }
      // And the rows are the shared constraint classes' values.
      REQUIRE(direct[0] == Approx(ReactionCondition(vehicle, 0.3).value(v, U)(0)));
      REQUIRE(std::min({direct[3], direct[4], direct[5], direct[6], direct[7], direct[8]}) ==
              Approx(VoltageBox(20.0).minValue(U)).margin(1e-12));
      REQUIRE(std::min({direct[9], direct[10], direct[11], direct[12], direct[13], direct[14]}) ==
              Approx(NoSlipCondition(vehicle, 0.8).minValue(v, U)).margin(1e-9));
    }
  }
}

TEST_CASE("firstExit agrees with a scan of the quadratic", "[profile]") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    const double B = test::uniform(rng, -2, 2), C = test::uniform(rng, -2, 2);
    const double D = trial % 10 == 0 ? 0.0 : test::uniform(rng, 0, 2);
    const double exit = firstExit(B, C, D);
    auto q = [&](double x) { return (B * x + C) * x + D; };
    // Non-negative up to the exit (scan), negative just after it.
    const double end = std::isfinite(exit) ? exit : 50.0;
    for (int i = 0; i <= 400; ++i) REQUIRE(q(end * i / 400) >= -1e-9);
    if (std::isfinite(exit)) REQUIRE(q(exit + 1e-6 * (1 + exit)) < 0);
  }
  REQUIRE(firstExit(1, -1, 0) == 0);         // negative right away
  REQUIRE(std::isinf(firstExit(1, -2, 1)));  // touches 0 at 1 only (double root)
  REQUIRE(firstExit(0, -2, 1) == 0.5);
}

TEST_CASE("admissible interval and maximum velocity curve against brute force", "[profile]") {
  const Vehicle& vehicle = paperVehicle();
  const ProfileConstraintSet set(vehicle, limitsWith(24.0, 1.0, 1.0));
  CircleSpec spec;
  spec.heading = CircleHeading::Fixed;
  for (double s : {0.0, 0.4, 1.3, 3.0}) {
    const PhaseConstraints rows = circleConstraints(set, spec, s);
    const double mvc = maxVelocity(rows);
    REQUIRE(std::isfinite(mvc));
    auto feasible = [&](double accel, double rate) {
      for (int k = 0; k < rows.count; ++k)
        if (rows.rows[k].value(accel, rate) < 0) return false;
      return true;
    };
    // The interval: s̈ on a fine grid is admissible exactly inside it.
    for (double rate : {0.0, 0.3 * mvc, 0.8 * mvc, 0.999 * mvc}) {
      const AccelInterval interval = admissibleAcceleration(rows, rate);
      REQUIRE(!interval.empty());
      REQUIRE(feasible(interval.lo + 1e-9, rate));
      REQUIRE(feasible(interval.hi - 1e-9, rate));
      REQUIRE(!feasible(interval.lo - 1e-6, rate));
      REQUIRE(!feasible(interval.hi + 1e-6, rate));
      for (int i = 0; i <= 200; ++i) {
        const double accel = -20 + 40.0 * i / 200;
        if (accel < interval.lo - 1e-9 || accel > interval.hi + 1e-9)
          REQUIRE(!feasible(accel, rate));
        else if (accel > interval.lo + 1e-9 && accel < interval.hi - 1e-9)
          REQUIRE(feasible(accel, rate));
      }
    }
    // The curve: a scan of rates finds the first empty interval there.
    double scan = 0;
    while (!admissibleAcceleration(rows, scan + 1e-5).empty()) scan += 1e-5;
    REQUIRE(scan == Approx(mvc).margin(2e-5));
  }
}

TEST_CASE("speeds beyond a gap of the feasible set do not count", "[profile]") {
  // Two rows, s̈ ≥ 0 and s̈ ≤ ṡ² − 3ṡ + 2: eliminating s̈ leaves (ṡ − 1)(ṡ − 2) ≥ 0, feasible
  // on [0, 1] and again from 2 on (the ṡ terms, e.g. back-EMF, make such gaps possible).
  PhaseConstraints rows;
  rows.count = 2;
  rows.rows[0] = {1, 0, 0, 0};    // s̈ ≥ 0
  rows.rows[1] = {-1, 1, -3, 2};  // s̈ ≤ ṡ² − 3ṡ + 2
  REQUIRE(maxVelocity(rows) == Approx(1.0));
  REQUIRE(admissibleAcceleration(rows, 1.5).empty());
  REQUIRE(!admissibleAcceleration(rows, 2.5).empty());  // feasible, but not reachable from rest
  REQUIRE(maxSteadyRate(rows) == Approx(1.0));
}

TEST_CASE("cubic spline derivatives: exact for cubics, accurate for periodic data", "[profile]") {
  std::vector<double> s, y;
  for (int k = 0; k < 9; ++k) {
    s.push_back(0.3 * k + 0.05 * k * k);  // uneven spacing
    y.push_back(1 - 2 * s.back() + 0.5 * std::pow(s.back(), 3));
  }
  std::vector<double> d1, d2;
  cubicSplineDerivatives(s, y, false, 0, d1, d2);
  for (std::size_t k = 0; k < s.size(); ++k) {
    REQUIRE(d1[k] == Approx(-2 + 1.5 * s[k] * s[k]).margin(1e-9));
    REQUIRE(d2[k] == Approx(3 * s[k]).margin(1e-9));
  }
  const int n = 64;
  s.clear();
  y.clear();
  for (int k = 0; k < n; ++k) {
    s.push_back(2 * M_PI * k / n);
    y.push_back(std::sin(s.back()) + 0.3 * std::cos(2 * s.back()));
  }
  cubicSplineDerivatives(s, y, true, 2 * M_PI, d1, d2);
  for (int k = 0; k < n; ++k) {
    REQUIRE(d1[k] == Approx(std::cos(s[k]) - 0.6 * std::sin(2 * s[k])).margin(2e-5));
    REQUIRE(d2[k] == Approx(-std::sin(s[k]) - 1.2 * std::cos(2 * s[k])).margin(5e-3));
  }
}

TEST_CASE("a sampled circle gives the same profile time as the exact circle", "[profile]") {
  const Vehicle& vehicle = paperVehicle();
  const ProfileLimits limits = limitsWith(48.0, 0.0);
  CircleSpec spec;  // tangent heading, one lap
  const int n = 1000;
  std::vector<Vec3> poses;
  for (int k = 0; k < n; ++k) poses.push_back(circlePoint(spec, 2 * M_PI * k / n).pose);
  const Path sampled = Path::fromPoses(poses, true, vehicle.lambda());
  REQUIRE(sampled.size() == n + 1);
  REQUIRE(sampled.points().back().pose(2) == Approx(2 * M_PI));  // θ unwrapped over the lap
  const double sampled_time = PathProfiler(vehicle, sampled, limits).solve().profile.duration();
  const double exact_time = minimumLapTime(vehicle, spec, limits, 1.0);
  REQUIRE(sampled_time == Approx(exact_time).epsilon(1e-3));
}

TEST_CASE("discrete solver converges at first order to the exact tangent optimum", "[profile]") {
  const Vehicle& vehicle = paperVehicle();
  const ProfileLimits limits = limitsWith(30.0, 0.5);
  CircleSpec spec;
  const double laps = 1.5;
  const double exact = minimumLapTime(vehicle, spec, limits, laps);
  double previous_error = 0;
  for (int n : {250, 500, 1000, 2000}) {
    const Path path = circlePath(spec, laps, n);
    const double error =
        std::abs(PathProfiler(vehicle, path, limits).solve().profile.duration() - exact);
    INFO("samples per lap " << n << ": error " << error);
    REQUIRE(error < 2e-3 * exact * 250 / n);
    if (previous_error > 0) REQUIRE(error / previous_error == Approx(0.5).margin(0.1));
    previous_error = error;
  }
}

TEST_CASE("discrete solver equals a brute-force dynamic programme on a coarse grid", "[profile]") {
  // Same discrete model (s̈ constant per segment, constraints at the knots), but over a fine grid
  // of ṡ² levels with every admissible transition: no connected-component or greedy assumption.
  const Vehicle& vehicle = paperVehicle();
  const ProfileLimits limits = limitsWith(24.0, 0.5, 1.0);
  CircleSpec spec;
  spec.heading = CircleHeading::Fixed;
  const Path path = circlePath(spec, 0.5, 24);  // 12 segments
  const PathProfiler profiler(vehicle, path, limits);
  const double solver_time = profiler.solve().profile.duration();
  const std::size_t n = path.size();
  const auto& mvc = profiler.maxVelocityCurve();
  const double x_top = std::pow(*std::max_element(mvc.begin(), mvc.end()), 2);
  const int levels = 1500;
  std::vector<double> x(levels);
  for (int i = 0; i < levels; ++i) x[i] = x_top * i / (levels - 1);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> best(levels, inf), next(levels);
  best[0] = 0;  // rest at s_0
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double delta = path.points()[k + 1].s - path.points()[k].s;
    std::fill(next.begin(), next.end(), inf);
    for (int i = 0; i < levels; ++i) {
      if (!std::isfinite(best[i])) continue;
      const AccelInterval interval =
          admissibleAcceleration(profiler.coefficients()[k], std::sqrt(x[i]));
      if (interval.empty()) continue;
      for (int j = 0; j < levels; ++j) {
        const double accel = (x[j] - x[i]) / (2 * delta);
        if (!interval.contains(accel)) continue;
        const double sum = std::sqrt(x[i]) + std::sqrt(x[j]);
        if (sum > 0) next[j] = std::min(next[j], best[i] + 2 * delta / sum);
      }
    }
    std::swap(best, next);
  }
  const double dp_time = best[0];  // rest at s_n
  INFO("solver " << solver_time << " s, dynamic programme " << dp_time << " s");
  REQUIRE(std::isfinite(dp_time));
  // The programme searches a subset of the solver's continuum of levels: never faster.
  REQUIRE(dp_time >= solver_time * (1 - 1e-9));
  REQUIRE(dp_time <= solver_time * 1.01);
}

TEST_CASE("the profile saturates a constraint at every knot but the switches", "[profile]") {
  // Pontryagin-style check of time-optimality: s̈ is at an end of its interval everywhere except
  // where the arc changes from accelerating to braking (one knot per switch).
  const Vehicle& vehicle = paperVehicle();
  const ProfileLimits limits = limitsWith(24.0, 1.0);
  CircleSpec spec;
  spec.heading = CircleHeading::Fixed;
  const Path path = circlePath(spec, 2.0, 600);
  const SpeedProfile profile = PathProfiler(vehicle, path, limits).solve().profile;
  int unsaturated = 0, switches = 0;
  for (std::size_t k = 0; k + 1 < profile.s.size(); ++k) {
    // Rows 1 µs before a knot are the left limits of a jump of s̈, not segments of their own.
    if (profile.t[k + 1] - profile.t[k] <= 2e-6) continue;
    if (profile.active[k] < 0) ++unsaturated;
    if (k > 0 && (profile.accel[k] > 0) != (profile.accel[k - 1] > 0)) ++switches;
  }
  INFO(unsaturated << " unsaturated knots, " << switches << " switches of sign");
  REQUIRE(switches >= 2);
  REQUIRE(unsaturated <= switches + 1);
  // The profile never exceeds the maximum velocity curve, and ends at rest.
  for (std::size_t k = 0; k < profile.s.size(); ++k)
    REQUIRE(profile.rate[k] <= profile.max_rate[k] * (1 + 1e-12));
  REQUIRE(profile.rate.back() == 0);
}

TEST_CASE("a sampled S-curve profile is verified by re-simulation", "[profile]") {
  const Vehicle& vehicle = paperVehicle();
  for (const ProfileLimits& limits : {limitsWith(24.0, 1.0), limitsWith(24.0, 1.0, 0.6)}) {
    const Path path = Path::fromPoses(sCurvePoses(800), false, vehicle.lambda());
    const SpeedProfile profile = PathProfiler(vehicle, path, limits).solve().profile;
    REQUIRE(profile.duration() > 0);
    // Constraints hold at every knot (exactly, up to round-off) ...
    for (std::size_t k = 0; k < profile.t.size(); ++k) {
      REQUIRE(profile.reactions[k].minCoeff() >= limits.reaction_margin - 1e-9);
      REQUIRE(profile.controls[k].cwiseAbs().maxCoeff() <= limits.voltage_limit);
    }
    // ... and along the replay of the voltages at 1 ms.
    const ProfileVerification check = verifyProfile(vehicle, limits, profile);
    INFO("min N - eps " << check.min_reaction_margin << ", max |U| " << check.max_voltage
                        << ", position error " << check.max_position_error);
    REQUIRE(check.passed);
    REQUIRE(check.checks >= static_cast<std::size_t>(profile.duration() / 1e-3));
    REQUIRE(check.min_reaction_margin >= -0.01);
    REQUIRE(check.max_voltage <= limits.voltage_limit + 1e-6);
    if (limits.friction) REQUIRE(*check.min_friction_margin >= -0.01);
    REQUIRE(check.max_position_error < 0.02);
  }
}

TEST_CASE("bad paths are rejected with the field named", "[profile]") {
  const Vehicle& vehicle = paperVehicle();
  std::vector<Vec3> poses = sCurvePoses(10);
  poses[4] = poses[3];
  REQUIRE_THROWS_WITH(Path::fromPoses(poses, false, vehicle.lambda()),
                      "samples[4]: repeats the previous pose");
  REQUIRE_THROWS_WITH(Path::fromPoses(sCurvePoses(3), false, vehicle.lambda()),
                      "samples: needs at least 4 poses, has 3");
  // A margin above the static reactions: the vehicle cannot even stand.
  const Path path = Path::fromPoses(sCurvePoses(20), false, vehicle.lambda());
  const PathProfiler profiler(vehicle, path, limitsWith(24.0, 20.0));
  const ProfileResult cannot_stand = profiler.solve();
  REQUIRE(cannot_stand.status == ProfileStatus::kNoProfile);
  REQUIRE(cannot_stand.message.find("cannot be traversed") != std::string::npos);
  REQUIRE(cannot_stand.profile.t.empty());
  // Turning in place with no voltage limit: nothing limits the speed (N does not depend on it
  // for the symmetric vehicle), which is reported rather than returned as an infinite profile.
  std::vector<Vec3> spin;
  for (int k = 0; k < 10; ++k) spin.emplace_back(0, 0, 0.1 * k);
  const Path spin_path = Path::fromPoses(spin, false, vehicle.lambda());
  const PathProfiler unbounded(vehicle, spin_path, limitsWith(INFINITY, 0.0));
  const ProfileResult no_limit = unbounded.solve();
  REQUIRE(no_limit.status == ProfileStatus::kNoProfile);
  REQUIRE(no_limit.message.find("no constraint limits the speed") != std::string::npos);
  REQUIRE(std::isfinite(
      PathProfiler(vehicle, spin_path, limitsWith(24.0, 0.0)).solve().profile.duration()));
}
