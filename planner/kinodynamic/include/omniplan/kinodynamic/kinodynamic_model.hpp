#pragma once
// The OMPL-independent core of the kinodynamic stage: fixed-step RK4 propagation of the planar
// state (x, y, θ, v1, v2, v3) under constant voltages, with every constraint margin taken at every
// sub-step, and the admissible control polytope {U : N_i(v, U) ≥ ε, |F_i| ≤ μN_i, |U_i| ≤ U_max}.
// Per-state evaluations allocate nothing.
#include <limits>

#include "omniplan/constraints/clearance.hpp"
#include "omniplan/constraints/heading_rule.hpp"
#include "omniplan/constraints/keep_in.hpp"
#include "omniplan/constraints/motion_limits.hpp"
#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/constraints/voltage_box.hpp"
#include "omniplan/constraints/voltage_polytope.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"

namespace omniplan {

// The planner demands a little more than the map's limits at its RK4 sub-steps, so that the dense
// replay with the adaptive integrator (which also looks between the sub-steps) passes.
struct KinodynamicSlack {
  double reaction = 0.05;         // N: N_i − ε ≥ this
  double friction = 0.05;         // N: μN_i − |F_i| ≥ this (only with μ)
  double clearance = 0.005;       // m: footprint clearance ≥ this (also inside keep-in polygons)
  double motion_fraction = 0.01;  // motion limits: |q| ≤ (1 − this) · max
  double heading = 0.01;          // rad: heading error ≤ tolerance − this
};

// Constraint margins of a motion, each minus its slack: the motion is admissible iff all are ≥ 0.
struct MotionMargins {
  static constexpr double kNone = std::numeric_limits<double>::infinity();
  double reaction = kNone;   // min over time and wheels of N_i − ε − slack [N]
  double friction = kNone;   // min of μN_i − |F_i| − slack [N]; +∞ without μ
  double clearance = kNone;  // min footprint clearance − slack [m] (obstacles and bounds)
  // The map's task rules (motion limits, heading rule, keep-in): the smallest of their margins,
  // each in its own unit (only the sign is compared); +∞ when the map has none.
  double task = kNone;

  bool holds() const { return reaction >= 0 && friction >= 0 && clearance >= 0 && task >= 0; }
  void include(const MotionMargins& other);
};

// At most 3 reaction + 6 friction half-spaces: the admissible polytope is {U : G U ≥ h} ∩ box.
using ControlPolytope = VoltagePolytope;

// Uniform numbers in [0, 1) for the samplers below (an interface, so nothing is allocated).
class UniformSource {
 public:
  virtual ~UniformSource() = default;
  virtual double uniform01() = 0;
};

// A point of the polytope (VoltagePolytope::vertexCentroid); false when the polytope is empty.
// Exact up to rounding; ~20 µs.
bool findAdmissibleControl(const ControlPolytope& polytope, Vec3& U);

// A sample of the polytope: uniform by rejection from the box when that succeeds within
// `rejection_tries`, else a few hit-and-run steps from findAdmissibleControl's point
// (approximately uniform). Returns false, with U uniform in the box, when no admissible U is found.
bool sampleAdmissibleControl(const ControlPolytope& polytope, UniformSource& rng, Vec3& U,
                             int rejection_tries = 16);

// The point of the segment from the polytope's vertex centroid to U that is inside and farthest
// along (U itself when admissible); false when the polytope is empty.
bool clampToPolytope(const ControlPolytope& polytope, const Vec3& U, Vec3& clamped);

class KinodynamicModel {
 public:
  // `substep`: longest RK4 step [s]. The map is one segment's (no waypoints): its
  // limits.motion, heading and keep_in are the segment's task rules.
  KinodynamicModel(const Map& map, double substep, const KinodynamicSlack& slack = {});

  const Map& map() const { return *map_; }
  const Vehicle& vehicle() const { return *map_->vehicle; }
  double substep() const { return substep_; }
  const KinodynamicSlack& slack() const { return slack_; }
  const ClearanceCondition& clearance() const { return clearance_; }
  const VoltageBox& voltageBox() const { return box_; }

  // d/dt (x, y, θ, v) under U.
  PlanarState derivative(const PlanarState& s, const Vec3& U) const;

  // Margins at one instant: the state s with U applied (reactions depend on U).
  MotionMargins margins(const PlanarState& s, const Vec3& U) const;
  // Footprint clearance − slack at s (the part of margins() that needs no control).
  double clearanceMargin(const PlanarState& s) const;
  // The map's task rules at s under U, slack subtracted (MotionMargins::task): each motion limit
  // that is set, the heading rule and the keep-in polygons. +∞ without rules.
  double taskMargin(const PlanarState& s, const Vec3& U) const;
  // The part of taskMargin that needs no control: speed, yaw rate, heading rule and keep-in.
  double stateTaskMargin(const PlanarState& s) const;
  // The limits on v̇ (acceleration, yaw acceleration) hold under U at velocity v, slack included.
  bool accelerationWithinLimits(const Vec3& v, const Vec3& U) const;
  bool hasTaskRules() const { return has_task_rules_; }

  // Integrates from s under constant U for `duration` with equal RK4 sub-steps no longer than
  // substep(). When `margins` is given, it receives the minimum over the start and every sub-step
  // end of margins(·, U). θ is not wrapped.
  PlanarState propagate(const PlanarState& s, const Vec3& U, double duration,
                        MotionMargins* margins = nullptr) const;

  // The half-spaces of the admissible polytope at pseudovelocity v (slack included).
  ControlPolytope admissibleControls(const Vec3& v) const;

  // Voltages that steer `from` towards `to` over `horizon` seconds (not yet clamped to any limit):
  // the constant acceleration (x, y, θ) minimising |Δposition|² + |horizon · Δvelocity|² at the
  // end, through inverse dynamics. A heuristic for the planners' proposals.
  Vec3 steeringControl(const PlanarState& from, const PlanarState& to, double horizon) const;

 private:
  const Map* map_;
  double substep_;
  KinodynamicSlack slack_;
  ClearanceCondition clearance_;
  ReactionCondition reaction_;
  VoltageBox box_;
  bool has_friction_;
  NoSlipCondition no_slip_;
  MotionLimits motion_limits_;
  HeadingRule heading_;
  KeepInCondition keep_in_;
  bool has_task_rules_;
};

// Goal test shared by the planner (with tightened tolerances) and the report.
struct GoalTolerance {
  double position = 0.1;  // m
  double theta = 0.2;     // rad
  double speed = 0.1;     // m/s, |(v1, v2)|, only for stop goals
  double yaw_rate = 0.2;  // rad/s, |θ̇|, only for stop goals
};

struct GoalError {
  double position = 0;  // m
  double theta = 0;     // rad, wrapped to [0, π]
  double speed = 0;     // m/s
  double yaw_rate = 0;  // rad/s
};

GoalError goalError(const Vehicle& vehicle, const MapGoal& goal, const PlanarState& s);
bool goalSatisfied(const GoalError& e, const GoalTolerance& tol, bool stop);

// Smallest angle between two headings, in [0, π].
double angleDistance(double a, double b);

}  // namespace omniplan
