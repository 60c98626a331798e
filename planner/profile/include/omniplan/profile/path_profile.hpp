#pragma once
// Time-optimal speed profiles along a fixed path p(s) = (x(s), y(s), θ(s)) (docs/profiles.md §2).
//
// Along the path the pseudovelocities are v = e(s) ṡ and v̇ = e(s) s̈ + e′(s) ṡ². Inverse
// dynamics (docs/model.md §3) makes U affine in s̈, ṡ² and ṡ (the ṡ term is the motors' back-EMF
// c2), and N, F (docs/model.md §4) are affine in U and v̇ and quadratic in v, so every constraint is
//
//     a(s) s̈ + b(s) ṡ² + c(s) ṡ + d(s) ≥ 0.
//
// Because of c(s) ṡ the admissible set is not convex in (s̈, ṡ²) (TOPP-RA's setting); it is still
// an interval of s̈ at each (s, ṡ), in closed form, and eliminating s̈ between two constraints
// (Fourier–Motzkin) leaves a quadratic in ṡ. Every set of speeds below is the connected
// component from rest of such a set, found from the quadratics' roots.
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/constraints/voltage_box.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

// ---- Paths ----

// One sample of a path: parameter s, pose p = (x, y, θ) and its derivatives in s.
struct PathPoint {
  double s = 0;
  Vec3 pose = Vec3::Zero();  // (x, y, θ), θ unwrapped (continuous)
  Vec3 d1 = Vec3::Zero();    // p′(s)
  Vec3 d2 = Vec3::Zero();    // p″(s)
};

class Path {
 public:
  // Samples with known derivatives (e.g. from the geometry). Throws InputError unless there are
  // ≥ 2 samples with strictly increasing s and finite values.
  explicit Path(std::vector<PathPoint> points);

  // Poses (x, y, θ) sampled along a path. s is the chord length in (x, y, yaw_scale·θ), so with
  // yaw_scale = Λ the rate ṡ is about |v|; θ is unwrapped. Derivatives come from an
  // interpolating cubic spline (not-a-knot ends; periodic when closed, and then the closing
  // segment back to the first pose is part of the path). Needs ≥ 4 distinct poses.
  static Path fromPoses(const std::vector<Vec3>& poses, bool closed, double yaw_scale,
                        const std::string& field = "samples");

  const std::vector<PathPoint>& points() const { return points_; }
  std::size_t size() const { return points_.size(); }
  double length() const { return points_.back().s - points_.front().s; }

 private:
  std::vector<PathPoint> points_;
};

// First and second derivatives at the knots of the interpolating cubic spline through (s_i, y_i):
// not-a-knot ends (n ≥ 4), or periodic with y(s + period) = y(s) (the knot s_0 + period is
// implied). Exact for cubics (open) and O(h⁴) / O(h²) accurate for smooth data.
void cubicSplineDerivatives(const std::vector<double>& s, const std::vector<double>& y,
                            bool periodic, double period, std::vector<double>& d1,
                            std::vector<double>& d2);

// v = e ṡ and v̇ = e s̈ + e′ ṡ² at a path point.
struct PathVelocityMap {
  Vec3 e = Vec3::Zero();   // e(s) = ∂v/∂ṡ
  Vec3 de = Vec3::Zero();  // e′(s)
};
PathVelocityMap pathVelocityMap(const Vehicle& vehicle, const PathPoint& point);

// ---- Constraints in the phase plane ----

struct ProfileLimits {
  double voltage_limit = std::numeric_limits<double>::infinity();  // U_max [V] (∞: none)
  double reaction_margin = 0;                                      // ε [N]
  std::optional<double> friction;                                  // μ (adds |F_i| ≤ μ N_i)
  // Motion limits (docs/profiles.md §2.7), each only when set: |(v1, v2)| [m/s], |θ̇| [rad/s],
  // |a_S| (acceleration of S) [m/s²] and |θ̈| [rad/s²].
  std::optional<double> max_speed, max_yaw_rate, max_acceleration, max_yaw_acceleration;
};

// |a_S| ≤ a_max enters the phase plane as kAccelerationFacets half-planes n_k · a_S ≤ a_max
// cos(π/kAccelerationFacets): the polygon lies inside the disk, so the cap holds exactly at the
// knots and binds at most 2 % below it.
inline constexpr int kAccelerationFacets = 16;

// The quantities the motion limits bound, at pseudovelocity v with voltages U.
struct MotionQuantities {
  double speed = 0;              // |(v1, v2)| [m/s]
  double yaw_rate = 0;           // θ̇ = v3/Λ [rad/s]
  Eigen::Vector2d acceleration;  // a_S in the platform frame: (v̇1 − θ̇ v2, v̇2 + θ̇ v1) [m/s²]
  double yaw_acceleration = 0;  // θ̈ = v̇3/Λ [rad/s²]
};
MotionQuantities motionQuantities(const Vehicle& vehicle, const Vec3& v, const Vec3& U);

// a s̈ + b ṡ² + c ṡ + d ≥ 0.
struct PhaseConstraint {
  double a = 0, b = 0, c = 0, d = 0;
  double steady(double rate) const { return (b * rate + c) * rate + d; }  // value at s̈ = 0
  double value(double accel, double rate) const { return a * accel + steady(rate); }
};

// 3 reactions + 6 voltage + 6 no-slip + 1 speed + 2 yaw rate + the acceleration facets + 2 yaw
// acceleration.
inline constexpr int kMaxProfileConstraints = 15 + 1 + 2 + kAccelerationFacets + 2;

// Every constraint at one path point.
struct PhaseConstraints {
  std::array<PhaseConstraint, kMaxProfileConstraints> rows{};
  int count = 0;
};

// Admissible s̈ at one (s, ṡ): [lo, hi], empty when lo > hi. The *_constraint indices name the
// binding rows (−1: unbounded on that side).
struct AccelInterval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  int lo_constraint = -1;
  int hi_constraint = -1;
  bool empty() const { return !(lo <= hi); }
  bool contains(double accel) const { return lo <= accel && accel <= hi; }
};

// The smooth constraints g_k(v, U) ≥ 0 of a profile, built from the shared constraint classes:
// rows 0–2 N_i − ε (ReactionCondition); then, when U_max is finite, U_max − U_i and U_max + U_i
// (VoltageBox); then, when μ is set, μN_i − F_i and μN_i + F_i (NoSlipCondition); then each
// motion limit that is set: max_speed² − |(v1, v2)|², ω_max ∓ θ̇, the acceleration facets
// a_max cos(π/M) − n_k · a_S, α_max ∓ θ̈ (all affine in (s̈, ṡ², ṡ, 1) along a path).
class ProfileConstraintSet {
 public:
  ProfileConstraintSet(const Vehicle& vehicle, const ProfileLimits& limits);

  const Vehicle& vehicle() const { return *vehicle_; }
  const ProfileLimits& limits() const { return limits_; }
  int count() const { return count_; }
  // Human-readable name of row k, e.g. "N3 >= eps", "U1 <= Umax", "mu N2 + F2 >= 0".
  std::string name(int k) const;

  // g_k(v, U) for k < count().
  void values(const Vec3& v, const Vec3& U, std::array<double, kMaxProfileConstraints>& out) const;
  // The coefficients (a, b, c, d) of every row at a path point. Exact: g_k is affine in (s̈, ṡ²,
  // ṡ, 1) along the path, so four evaluations of g at (s̈, ṡ) = (0,0), (0,±1), (1,0) give them.
  PhaseConstraints coefficients(const PathVelocityMap& map) const;

 private:
  const Vehicle* vehicle_;
  ProfileLimits limits_;
  ReactionCondition reaction_;
  VoltageBox box_;
  std::optional<NoSlipCondition> slip_;
  int count_ = 3;
  int motion_first_ = 3;  // index of the first motion-limit row
};

// U from inverse dynamics at (ṡ, s̈) on the path.
Vec3 pathControls(const Vehicle& vehicle, const PathVelocityMap& map, double rate, double accel);

// Closed-form per-point answers.
AccelInterval admissibleAcceleration(const PhaseConstraints& constraints, double rate);
// First ṡ ≥ 0 at which B ṡ² + C ṡ + D turns negative (D ≥ 0 assumed; 0 if D < 0; ∞ if never).
double firstExit(double B, double C, double D);
// Maximum velocity curve: the largest ṡ̄ such that every ṡ in [0, ṡ̄] has a non-empty
// interval (∞ if unbounded). `binding` receives the pair of rows (lower, upper) that closes it
// (equal for a row with a = 0).
double maxVelocity(const PhaseConstraints& constraints, std::array<int, 2>* binding = nullptr);
// Largest ṡ̄ such that s̈ = 0 is admissible on all of [0, ṡ̄] (steady motion); `binding` gets the row.
double maxSteadyRate(const PhaseConstraints& constraints, int* binding = nullptr);

// ---- Time-optimal rest-to-rest profile on a sampled path ----

struct SpeedProfile {
  std::vector<double> s, t, rate, accel;  // knots; accel[k] = s̈ at knot k
  std::vector<Vec3> poses, v, controls, reactions;
  std::vector<Vec3> tangents;             // e(s) = ∂v/∂ṡ at the knots
  std::vector<double> max_rate;           // maximum velocity curve at the knots
  std::vector<double> controllable_rate;  // largest ṡ from which rest at the end is reachable
  std::vector<int> active;                // a binding row at each knot (−1: none)
  double duration() const { return t.empty() ? 0.0 : t.back() - t.front(); }
};

// The "no answer" convention of every stage (docs/planning.md §1.1): a status, not an exception.
// kNoProfile is an answer, not an error (exit code 3 in the CLI).
enum class ProfileStatus {
  kSolved,     // `profile` is the minimum-time profile
  kNoProfile,  // no feasible profile exists; `message` says where and why
};

struct ProfileResult {
  ProfileStatus status = ProfileStatus::kNoProfile;
  SpeedProfile profile;  // when kSolved
  std::string message;   // when kNoProfile
};

// The discrete reachability method (docs/profiles.md §2.3): on the grid s_0 < … < s_n with s̈
// constant on each segment (so ṡ² is linear in s), constraints are enforced exactly at every
// knot. A backward pass computes the controllable set K_k = [0, X_k] of ṡ² (connected component
// from rest, closed form), a forward greedy pass takes the largest admissible s̈ that stays in
// K_{k+1}. The time t_n converges to the continuous optimum at first order in max Δs.
// Where s̈ jumps at a knot (a switch), the profile holds two rows 1 µs apart (left and right
// limits), so that its voltage table, interpolated linearly, reproduces the jump.
class PathProfiler {
 public:
  // `vehicle` and `path` must outlive the profiler.
  PathProfiler(const Vehicle& vehicle, const Path& path, const ProfileLimits& limits);

  const Path& path() const { return *path_; }
  const ProfileConstraintSet& constraintSet() const { return constraints_; }
  const std::vector<PhaseConstraints>& coefficients() const { return coefficients_; }
  const std::vector<PathVelocityMap>& velocityMaps() const { return maps_; }
  const std::vector<double>& maxVelocityCurve() const { return max_rate_; }

  // Minimum-time profile from rest at s_0 to rest at s_n; kNoProfile when the path cannot be
  // traversed (the maximum velocity curve is 0 somewhere inside it) or nothing limits the speed.
  ProfileResult solve() const;

 private:
  void insertSwitchRows(SpeedProfile& profile) const;

  const Vehicle* vehicle_;
  const Path* path_;
  ProfileConstraintSet constraints_;
  std::vector<PathVelocityMap> maps_;
  std::vector<PhaseConstraints> coefficients_;
  std::vector<double> max_rate_;
};

// Fills controls, reactions, v, tangents and active of a profile from s, rate, accel (inverse
// dynamics at every knot; U is clamped to ±U_max against round-off). maps and rows (the
// constraint rows there) are per knot.
void evaluateProfile(const Vehicle& vehicle, const ProfileConstraintSet& constraints,
                     const std::vector<PathVelocityMap>& maps,
                     const std::vector<PhaseConstraints>& rows, SpeedProfile& profile);

// ---- Verification by re-simulation ----

struct ProfileVerification {
  bool passed = false;
  double min_reaction_margin = 0;  // min over t, i of N_i − ε [N] (replayed)
  double min_reaction_margin_time = 0;
  double max_voltage = 0;                     // max |U_i| of the replay [V]
  std::optional<double> min_friction_margin;  // min μN_i − |F_i| [N] when μ is set
  double max_rate_error = 0;                  // max |v_replay − v_profile| [pseudovelocity units]
  double max_position_error = 0;              // max |(x, y)_replay − (x, y)_profile| [m]
  double final_speed = 0;                     // |v| at the end of the replay
  std::size_t checks = 0;
  std::string control = "table, linear interpolation";
  // Peaks of the replay, checked against the motion limits that are set.
  double max_speed = 0, max_yaw_rate = 0, max_acceleration = 0, max_yaw_acceleration = 0;
  bool motion_limits_held = true;
};

// The replay verifiers' one tolerance struct (core/verify.hpp); the profile check reads its
// resolution and its reaction, voltage and friction tolerances.
using ProfileVerificationOptions = VerificationOptions;

// Replays the profile's voltages (linear interpolation between knots) with the adaptive
// integrator from the profile's start state and checks N_i − ε, |U_i| and μN_i − |F_i|, and the
// motion limits that are set (each within 1 % of itself: between knots the discrete profile may
// exceed a cap it holds at the knots by O(Δs)).
ProfileVerification verifyProfile(const Vehicle& vehicle, const ProfileLimits& limits,
                                  const SpeedProfile& profile,
                                  const ProfileVerificationOptions& options = {});

}  // namespace omniplan
