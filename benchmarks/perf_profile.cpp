// Cost of the speed profiles (docs/profiles.md): a full time-optimal profile for 1000 path
// samples (constraint rows, maximum velocity curve, backward and forward passes, voltages and
// reactions at every knot; target ≤ 5 ms), the exact tangent-circle laps, the circle analysis
// and the verification replay; median over repetitions.
#include <cmath>
#include <string>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/profile/circle_profile.hpp"
#include "timing.hpp"

using namespace omniplan;
using namespace omniplan::timing;

int main() {
  const Vehicle vehicle(paperSymmetricParams());
  ProfileLimits limits;
  limits.voltage_limit = 48;
  limits.reaction_margin = 0;
  ProfileLimits with_friction = limits;
  with_friction.friction = 0.8;

  // A circle at fixed heading (the constraints change along the path), one lap, 1000 samples.
  CircleSpec fixed;
  fixed.heading = CircleHeading::Fixed;
  const Path circle = circlePath(fixed, 1.0, 999);
  for (const auto& [label, l] :
       {std::pair<std::string, ProfileLimits>{"9 rows", limits},
        std::pair<std::string, ProfileLimits>{"15 rows, friction", with_friction}}) {
    double duration = 0;
    const Summary s = measureEach(
        [&] {
          const PathProfiler profiler(vehicle, circle, l);
          const SpeedProfile p = profiler.solve().profile;
          duration = p.duration();
          doNotOptimize(p.controls.back());
        },
        41);
    printFigure("profile, 1000 samples, fixed-heading lap (" + label + ")", s, 1e3, "ms");
    printValue("  its minimum time", duration, "s");
  }

  // A path given as 1000 poses: spline derivatives plus the profile.
  std::vector<Vec3> poses;
  for (int k = 0; k < 1000; ++k) {
    const double t = 2.0 * k / 999;
    poses.emplace_back(t, 0.4 * std::sin(kPi * t), 0.6 * std::sin(0.5 * kPi * t));
  }
  const Summary sampled = measureEach(
      [&] {
        const Path path = Path::fromPoses(poses, false, vehicle.lambda());
        const SpeedProfile p = PathProfiler(vehicle, path, limits).solve().profile;
        doNotOptimize(p.t.back());
      },
      41);
  printFigure("profile, 1000 poses (spline + profile), S-curve", sampled, 1e3, "ms");

  // Exact tangent-heading laps (closed-form switch, RK4 knots every 2 ms).
  const CircleSpec tangent;
  for (double laps : {1.0, 3.0}) {
    const Summary s = measureEach(
        [&] { doNotOptimize(minimumTimeLaps(vehicle, tangent, limits, laps).min_time); }, 21);
    printFigure("exact tangent laps, L = " + std::to_string(static_cast<int>(laps)), s, 1e3, "ms");
  }
  const Summary min_time =
      measureEach([&] { doNotOptimize(minimumLapTime(vehicle, tangent, limits, 3.0)); }, 21);
  printFigure("minimumLapTime (tangent, L = 3)", min_time, 1e3, "ms");

  // The circle analysis: closed form (tangent) and phase search + RK4 speed-up (fixed).
  const Summary analysis_tangent =
      measureEach([&] { doNotOptimize(analyzeCircle(vehicle, tangent, limits).time_to_99); }, 21);
  printFigure("circle analysis, tangent heading", analysis_tangent, 1e3, "ms");
  const Summary analysis_fixed =
      measureEach([&] { doNotOptimize(analyzeCircle(vehicle, fixed, limits).time_to_99); }, 11);
  printFigure("circle analysis, fixed heading", analysis_fixed, 1e3, "ms");

  // The replay that verifies a profile (1 ms checks).
  const SpeedProfile lap = PathProfiler(vehicle, circle, limits).solve().profile;
  const Summary replay = measureEach(
      [&] { doNotOptimize(verifyProfile(vehicle, limits, lap).min_reaction_margin); }, 11);
  printFigure("verification replay of the 1000-sample lap", replay, 1e3, "ms");
  return 0;
}
