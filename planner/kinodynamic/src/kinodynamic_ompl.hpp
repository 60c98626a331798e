#pragma once
// The OMPL pieces of the kinodynamic stage (docs/planning.md §3).
//
// A state is the compound SE(2) × R³ × R⁵: (x, y, θ), v = (v1, v2, v3) and five bookkeeping
// numbers written by the propagator: the reaction, friction and clearance margins of the step that
// produced the state (minimum over its RK4 sub-steps, slack subtracted), the elapsed time and the
// margin of the map's task rules (motion limits, heading rule, keep-in; docs/planning.md §3.3).
// OMPL's validity checker sees only the state, and SST's control sampler sees no state at all in
// OMPL 1.5.2, so the margins travel in the state: the checker rejects a state whose step violated
// a constraint, and no planner can accept such a segment. The bookkeeping part has weight 0 in the
// metric; sampled states get margins +∞ (no step produced them) and are checked for clearance
// directly. SST's cost is elapsed-time difference: it minimises duration, not path length.
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/control/ControlSampler.h>
#include <ompl/control/DirectedControlSampler.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "omniplan/kinodynamic/kinodynamic_model.hpp"

namespace omniplan::kinodynamic_ompl {

namespace ob = ompl::base;
namespace oc = ompl::control;

// Indices into the bookkeeping component.
enum BookkeepingIndex : int {
  kReactionMargin = 0,
  kFrictionMargin = 1,
  kClearanceMargin = 2,
  kElapsedTime = 3,
  kTaskMargin = 4,  // MotionMargins::task: motion limits, heading rule, keep-in
  kBookkeepingSize = 5,
};

// The metric on (x, y, θ, v1, v2, v3): |Δ(x, y)| + 0.5 |Δθ| + w |Δv| (θ on the circle). It is the
// weighted sum OMPL's compound SE(2) × R³ space would compute (SE(2) weighs θ by 0.5), and it
// dominates |Δ(x, y)|, as GridNearestNeighbors requires.
struct StateMetric {
  double velocity_weight = 0.5;  // w [m per m/s]
  double operator()(const PlanarState& a, const PlanarState& b) const {
    const double dtheta = angularDistance(a(2), b(2));
    const double dx = a(0) - b(0), dy = a(1) - b(1);
    const double dv0 = a(3) - b(3), dv1 = a(4) - b(4), dv2 = a(5) - b(5);
    return std::sqrt(dx * dx + dy * dy) + 0.5 * dtheta +
           velocity_weight * std::sqrt(dv0 * dv0 + dv1 * dv1 + dv2 * dv2);
  }
};

// StateMetric with the box lower bound KdNearestNeighbors needs: the metric's terms are norms of
// coordinate groups, so the per-coordinate gaps from q to a box bound each term from below.
struct StateGeometry {
  StateMetric metric;
  double distance(const PlanarState& a, const PlanarState& b) const { return metric(a, b); }
  double lowerBound(const PlanarState& q, const PlanarState& lo, const PlanarState& hi) const {
    PlanarState gap = (lo - q).cwiseMax(q - hi).cwiseMax(0.0);
    // θ lives on the circle (keys hold θ in (−π, π]): the gap may also wrap around.
    if (gap(2) > 0) {
      const double below = q(2) < lo(2) ? q(2) + 2 * kPi - hi(2) : q(2) - hi(2);
      const double above = q(2) > hi(2) ? lo(2) + 2 * kPi - q(2) : lo(2) - q(2);
      gap(2) = std::max(0.0, std::min(below, above));
    }
    return std::sqrt(gap(0) * gap(0) + gap(1) * gap(1)) + 0.5 * gap(2) +
           metric.velocity_weight * gap.tail<3>().norm();
  }
  double splitScale(int coordinate) const {
    return coordinate < 2 ? 1.0 : coordinate == 2 ? 0.5 : metric.velocity_weight;
  }
};

PlanarState readPlanar(const ob::State* state);
void writePlanar(ob::State* state, const PlanarState& s);  // θ wrapped to (−π, π]
MotionMargins readMargins(const ob::State* state);
void writeMargins(ob::State* state, const MotionMargins& margins);
double elapsedTime(const ob::State* state);
void setElapsedTime(ob::State* state, double t);

// Counters shared by the goal, the termination condition and planKinodynamic.
struct SearchCounters {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  unsigned long iterations = 0;
  unsigned long first_solution_iteration = 0;                      // 0: none yet
  double first_solution_time = 0;                                  // s since start
  double best_duration = std::numeric_limits<double>::infinity();  // of exact solutions, s
  // States the planner tested against the goal: every state it adds to its tree (0 while the
  // tree is the start alone).
  unsigned long goal_tests = 0;
};

class Propagator : public oc::StatePropagator {
 public:
  Propagator(const oc::SpaceInformationPtr& si, std::shared_ptr<const KinodynamicModel> model);
  void propagate(const ob::State* state, const oc::Control* control, double duration,
                 ob::State* result) const override;

 private:
  std::shared_ptr<const KinodynamicModel> model_;
};

class ValidityChecker : public ob::StateValidityChecker {
 public:
  ValidityChecker(const oc::SpaceInformationPtr& si, std::shared_ptr<const KinodynamicModel> model);
  bool isValid(const ob::State* state) const override;

 private:
  std::shared_ptr<const KinodynamicModel> model_;
};

// sample(control): in the voltage box (SST; the validity checker rejects bad segments), with a
// share `fine_fraction` of the samples from the box shrunk by a uniform factor.
// sample(control, state) and sampleNext(…, state): from the admissible polytope at the state's v
// (RRT, EST, PDST through SteeringControlSampler; KPIECE1 directly); a share `goal_fraction` of
// them is instead the steering control towards the goal at rest (over a random control
// duration), clamped into the polytope.
class AdmissibleControlSampler : public oc::ControlSampler {
 public:
  struct Settings {
    double fine_fraction = 0;
    double goal_fraction = 0;
    double step = 0.05;  // s, propagation step
    unsigned min_steps = 1, max_steps = 1;
  };
  AdmissibleControlSampler(const oc::ControlSpace* space,
                           std::shared_ptr<const KinodynamicModel> model, const Settings& settings);
  void sample(oc::Control* control) override;
  void sample(oc::Control* control, const ob::State* state) override;
  void sampleNext(oc::Control* control, const oc::Control* previous) override;
  void sampleNext(oc::Control* control, const oc::Control* previous,
                  const ob::State* state) override;

 private:
  std::shared_ptr<const KinodynamicModel> model_;
  Settings settings_;
};

// For RRT, EST and PDST: of a steering control towards the planner's target (clamped into the
// admissible polytope) and `random_candidates` samples of the control sampler, each propagated
// for a random number of steps, the one that ends closest to the target.
class SteeringControlSampler : public oc::DirectedControlSampler {
 public:
  SteeringControlSampler(const oc::SpaceInformation* si,
                         std::shared_ptr<const KinodynamicModel> model, unsigned random_candidates);
  ~SteeringControlSampler() override;
  unsigned int sampleTo(oc::Control* control, const ob::State* source, ob::State* dest) override;
  unsigned int sampleTo(oc::Control* control, const oc::Control* previous, const ob::State* source,
                        ob::State* dest) override;

 private:
  std::shared_ptr<const KinodynamicModel> model_;
  oc::ControlSamplerPtr random_;
  unsigned random_candidates_;
  oc::Control* candidate_;
  ob::State *reached_, *best_;
};

// The map's goal region, tolerances scaled; at a stop goal also |(v1, v2)| and |θ̇| small.
class Goal : public ob::GoalSampleableRegion {
 public:
  Goal(const oc::SpaceInformationPtr& si, std::shared_ptr<const KinodynamicModel> model,
       const GoalTolerance& tolerance, std::shared_ptr<SearchCounters> counters);
  double distanceGoal(const ob::State* state) const override;
  bool isSatisfied(const ob::State* state, double* distance) const override;
  bool isSatisfied(const ob::State* state) const override { return isSatisfied(state, nullptr); }
  void sampleGoal(ob::State* state) const override;
  unsigned int maxSampleCount() const override;
  const GoalTolerance& tolerance() const { return tolerance_; }

 private:
  std::shared_ptr<const KinodynamicModel> model_;
  GoalTolerance tolerance_;
  std::shared_ptr<SearchCounters> counters_;
  mutable ompl::RNG rng_;
};

// Cost = duration: motionCost is the elapsed-time difference the propagator recorded.
class DurationObjective : public ob::OptimizationObjective {
 public:
  explicit DurationObjective(const ob::SpaceInformationPtr& si);
  ob::Cost stateCost(const ob::State* state) const override;
  ob::Cost motionCost(const ob::State* s1, const ob::State* s2) const override;
};

struct Problem {
  std::shared_ptr<const KinodynamicModel> model;
  oc::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
  std::shared_ptr<Goal> goal;
  std::shared_ptr<SearchCounters> counters;
};

// A rectangle the search's positions stay in (a guided segment's, docs/grids.md §7).
struct PositionBox {
  Eigen::Vector2d min, max;  // m
};

// Builds the spaces, propagator, checker, samplers, goal and objective. `map` must outlive it.
// Throws InputError("start", ...) when the start state is not valid. With `box`, the state
// space's (x, y) bounds are the box instead of the map's (the velocity box stays the map's).
Problem makeProblem(const Map& map, const KinodynamicOptions& options,
                    const PositionBox* box = nullptr);

// omniplan::checkStartInVelocityBox (kinodynamic.hpp): the start within the state space's box.
void checkStartInVelocityBox(const Map& map);

// One of kinodynamicPlannerNames(), configured from the options and set up.
ob::PlannerPtr makePlanner(const Problem& problem, const std::string& name,
                           const KinodynamicOptions& options);

}  // namespace omniplan::kinodynamic_ompl
