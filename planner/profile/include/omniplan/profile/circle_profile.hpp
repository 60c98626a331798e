#pragma once
// Maximum safe acceleration on a circle (docs/profiles.md §2): how fast the vehicle may
// speed up, run and brake on a circle of radius R without N_i < ε, |U_i| > U_max or (with μ)
// |F_i| > μN_i. The path parameter s is the orbit angle travelled [rad], so ṡ = ω is the orbit
// rate [rad/s] and s̈ its rate of change [rad/s²] (multiply by R for m/s, m/s²).
#include <optional>
#include <string>
#include <vector>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/profile/path_profile.hpp"

namespace omniplan {

enum class CircleHeading {
  Tangent,  // the platform's η axis along the velocity: v1 = 0, v2 = R ω, v3 = ±Λ ω (Example II)
  Fixed,    // pure translation: θ = course_angle, v3 = 0
};

struct CircleSpec {
  double radius = 1.0;  // R_traj [m]
  bool clockwise = false;
  CircleHeading heading = CircleHeading::Tangent;
  double course_angle = 0;  // θ for the fixed heading [rad]
};

// The circle has its centre at the origin; the start (s = 0) is S = (R, 0), phase φ = ±s.
// Tangent heading: θ = φ (counterclockwise) or φ + π (clockwise), so v2 = R ω > 0 either way.
PathPoint circlePoint(const CircleSpec& spec, double s);
// Exact samples of `laps` laps, `samples_per_lap` segments per lap.
Path circlePath(const CircleSpec& spec, double laps, int samples_per_lap);
// The constraint rows at orbit angle s (they do not depend on s for the tangent heading).
PhaseConstraints circleConstraints(const ProfileConstraintSet& constraints, const CircleSpec& spec,
                                   double s);

// Example II's motion ω = a t beside the optimum.
struct UniformComparison {
  double accel = 0;                    // a [rad/s²]
  double unsafe_time = 0;              // first time a constraint fails [s] (∞: never)
  double unsafe_rate = 0;              // ω then [rad/s]
  double unsafe_phase = 0;             // orbit angle then [rad]
  int binding = -1;                    // the failing row
  std::optional<double> optimum_time;  // when the time-optimal speed-up reaches unsafe_rate [s]
};

struct CircleAnalysisOptions {
  double uniform_accel = 2 * kPi * 0.04;  // the paper's ε_traj = 0.04 rev/s², in rad/s²
  int rate_samples = 41;                  // rows of the interval table
  int phase_samples = 36;                 // phases of the interval table (fixed heading)
  int steady_phase_samples = 720;         // phases searched for the lap-wide steady limit
  double speedup_step = 1e-3;             // s, RK4 step of the speed-up (fixed heading)
  // s of simulated time for each run in time (the speed-up, the uniform run); a speed-up that
  // has not reached 0.99 ω* by then throws SimulationError (kTooManySteps): every grid and run
  // of the analysis stays bounded (a vehicle with motor_c2 = 250 crawls to ω* for hours).
  double max_run_time = 1000;
};

struct CircleAnalysis {
  // kNoProfile: the vehicle cannot even stand, or cannot move at all (`message`); only spec,
  // limits and constraint_names are set then.
  ProfileStatus status = ProfileStatus::kNoProfile;
  std::string message;
  CircleSpec spec;
  ProfileLimits limits;
  std::vector<std::string> constraint_names;

  // Largest steady rate ω* with every rate in [0, ω*] steady-safe (at every phase for the fixed
  // heading), the row that binds it, and (fixed) the phase where it binds.
  double max_steady_rate = 0;
  int steady_binding = -1;
  double steady_phase = 0;
  double max_rate = 0;  // lowest maximum velocity curve over the lap (some s̈ admissible below)
  // s̈ interval at rest (fixed: admissible at every phase, i.e. the intersection), binding rows.
  AccelInterval accel_at_rest;
  // Time-optimal speed-up from rest at s = 0: first time ω reaches 95% / 99% of ω* [s].
  double time_to_95 = 0, time_to_99 = 0;
  double angle_to_99 = 0;  // orbit angle travelled by then [rad]
  std::string speedup_method;
  UniformComparison uniform;

  // Tables. phases: {0} for the tangent heading. intervals[p][r] at (phases[p], rates[r]).
  std::vector<double> phases, rates;
  std::vector<std::vector<AccelInterval>> intervals;
  std::vector<double> steady_phases, steady_by_phase, max_rate_by_phase;  // fixed heading
  std::vector<AccelInterval> rest_by_phase;
  // The speed-up from rest to 0.99 ω* as a profile (s̈ at its upper bound), with its voltages
  // and reactions, for verification by re-simulation and for reports.
  SpeedProfile speedup;
};

CircleAnalysis analyzeCircle(const Vehicle& vehicle, const CircleSpec& spec,
                             const ProfileLimits& limits,
                             const CircleAnalysisOptions& options = {});

struct LapProfileOptions {
  int samples_per_lap = 2000;   // discrete method (fixed heading)
  double knot_interval = 2e-3;  // s between knots of the exact profile (tangent heading)
  bool error_estimate = true;   // discrete method: re-solve with half the samples
};

struct LapProfile {
  ProfileStatus status = ProfileStatus::kNoProfile;  // the rest is set when kSolved
  std::string message;                               // why there is none (kNoProfile)
  SpeedProfile profile;
  double min_time = 0;  // s
  std::string method;   // "exact bang-bang" or "discrete reachability"
  // Discrete method: |T(n) − T(n/2)|, which bounds its first-order error |T(n) − T*| (≈ equal).
  std::optional<double> min_time_error_estimate;
  double peak_rate = 0;    // rad/s
  double cruise_time = 0;  // s at (just below) ω* (tangent heading, long runs)
};

// Minimum-time rest-to-rest profile for `laps` laps (exact for the tangent heading; discrete
// reachability for the fixed heading); kNoProfile if none exists.
LapProfile minimumTimeLaps(const Vehicle& vehicle, const CircleSpec& spec,
                           const ProfileLimits& limits, double laps,
                           const LapProfileOptions& options = {});
// Its duration only (the cross-check interface for other optimisers).
double minimumLapTime(const Vehicle& vehicle, const CircleSpec& spec, const ProfileLimits& limits,
                      double laps);

// Tangent heading, exact: time and orbit angle of the maximum-acceleration (upper = true) or
// maximum-deceleration (upper = false) run between rates 0 and `rate`: ∫ dω / |s̈(ω)| and
// ∫ ω dω / |s̈(ω)|, in closed form on each piece where one row binds.
struct RateIntegral {
  double time = 0;
  double angle = 0;
};
RateIntegral tangentRunIntegral(const PhaseConstraints& constant_rows, double rate, bool upper);

}  // namespace omniplan
