#include "kinodynamic_ompl.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <ompl/base/StateSampler.h>
#include <ompl/control/planners/est/EST.h>
#include <ompl/control/planners/kpiece/KPIECE1.h>
#include <ompl/control/planners/pdst/PDST.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "ompl_kd_nearest_neighbors.hpp"

namespace omniplan::kinodynamic_ompl {
namespace {

// Stand-in for "no value" in the bookkeeping component: finite, so that the weight-0 metric term
// stays 0 (∞ − ∞ would make it NaN).
constexpr double kUnset = 1e9;

const ob::SE2StateSpace::StateType* pose(const ob::State* s) {
  return s->as<ob::CompoundState>()->as<ob::SE2StateSpace::StateType>(0);
}
ob::SE2StateSpace::StateType* pose(ob::State* s) {
  return s->as<ob::CompoundState>()->as<ob::SE2StateSpace::StateType>(0);
}
const double* velocity(const ob::State* s) {
  return s->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(1)->values;
}
double* velocity(ob::State* s) {
  return s->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(1)->values;
}
const double* bookkeeping(const ob::State* s) {
  return s->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(2)->values;
}
double* bookkeeping(ob::State* s) {
  return s->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(2)->values;
}

double clampUnset(double x) {
  return std::isnan(x) ? x : std::clamp(x, -kUnset, kUnset);
}

// The bookkeeping subspace: no projection of its own (OMPL would try to infer cell sizes for it).
class BookkeepingSpace : public ob::RealVectorStateSpace {
 public:
  BookkeepingSpace() : ob::RealVectorStateSpace(kBookkeepingSize) {
    setName("Bookkeeping" + getName());
  }
  void registerProjections() override {}
};

// Sampled states were produced by no propagation step: their margins are "unset" (valid), the
// validity checker still checks their clearance.
class BookkeepingSampler : public ob::StateSampler {
 public:
  using ob::StateSampler::StateSampler;
  void sampleUniform(ob::State* state) override { fill(state); }
  void sampleUniformNear(ob::State* state, const ob::State*, double) override { fill(state); }
  void sampleGaussian(ob::State* state, const ob::State*, double) override { fill(state); }

 private:
  static void fill(ob::State* state) {
    double* b = state->as<ob::RealVectorStateSpace::StateType>()->values;
    b[kReactionMargin] = b[kFrictionMargin] = b[kClearanceMargin] = b[kTaskMargin] = kUnset;
    b[kElapsedTime] = 0;
  }
};

class OmplUniform : public UniformSource {
 public:
  explicit OmplUniform(ompl::RNG& rng) : rng_(&rng) {}
  double uniform01() override { return rng_->uniform01(); }

 private:
  ompl::RNG* rng_;
};

// (x, y, |(v1, v2)|): the grid KPIECE1, EST and PDST spread their trees over.
class PlanarProjection : public ob::ProjectionEvaluator {
 public:
  PlanarProjection(const ob::StateSpace* space, std::vector<double> cells)
      : ob::ProjectionEvaluator(space), cells_(std::move(cells)) {}
  unsigned int getDimension() const override { return 3; }
  void defaultCellSizes() override { cellSizes_ = cells_; }
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const override {
    const auto* p = pose(state);
    const double* v = velocity(state);
    projection(0) = p->getX();
    projection(1) = p->getY();
    projection(2) = std::hypot(v[0], v[1]);
  }

 private:
  std::vector<double> cells_;
};

// The compound space with its metric written out (StateMetric), without OMPL's chain of virtual
// calls: the planners spend most of their time in nearest-neighbour queries.
class KinodynamicStateSpace : public ob::CompoundStateSpace {
 public:
  explicit KinodynamicStateSpace(StateMetric metric) : metric_(metric) {}
  double distance(const ob::State* a, const ob::State* b) const override {
    return metric_(readPlanar(a), readPlanar(b));
  }

 private:
  StateMetric metric_;
};

// SST with k-d tree nearest-neighbour structures for its tree and its witnesses (exact, and far
// cheaper than GNAT on these trees).
class KdSST : public oc::SST {
 public:
  KdSST(const oc::SpaceInformationPtr& si, StateMetric metric) : oc::SST(si), metric_(metric) {}
  void setup() override {
    using Kd = KdNearestNeighbors<Motion*, PlanarState, StateGeometry>;
    auto locate = [](Motion* const& m) { return readPlanar(m->state_); };
    if (!nn_) nn_ = std::make_shared<Kd>(locate, StateGeometry{metric_});
    if (!witnesses_) witnesses_ = std::make_shared<Kd>(locate, StateGeometry{metric_});
    oc::SST::setup();
  }
  ~KdSST() override { freeWitnessStates(); }
  void clear() override {
    freeWitnessStates();
    oc::SST::clear();
  }

 private:
  // OMPL 1.5.2's SST::freeMemory deletes its witnesses but not their state and control (found by
  // LeakSanitizer): free those first, the base class then deletes the witnesses themselves.
  void freeWitnessStates() {
    if (!witnesses_) return;
    std::vector<Motion*> witnesses;
    witnesses_->list(witnesses);
    for (Motion* witness : witnesses) {
      if (witness->state_) si_->freeState(witness->state_);
      if (witness->control_) siC_->freeControl(witness->control_);
      witness->state_ = nullptr;
      witness->control_ = nullptr;
    }
  }
  StateMetric metric_;
};

// RRT with the same k-d tree nearest neighbours.
class KdRRT : public oc::RRT {
 public:
  KdRRT(const oc::SpaceInformationPtr& si, StateMetric metric) : oc::RRT(si), metric_(metric) {}
  void setup() override {
    using Kd = KdNearestNeighbors<Motion*, PlanarState, StateGeometry>;
    auto locate = [](Motion* const& m) { return readPlanar(m->state); };
    if (!nn_) nn_ = std::make_shared<Kd>(locate, StateGeometry{metric_});
    oc::RRT::setup();
  }

 private:
  StateMetric metric_;
};

// The velocity box of the state space (OMPL's samplers assume every state inside it, so it is part
// of validity): the speed reached by accelerating flat out (at rest) along the whole diagonal of
// the map, and the yaw rate reached by accelerating flat out through one full turn.
void velocityBounds(const Map& map, double& planar, double& yaw) {
  const Vehicle& vehicle = *map.vehicle;
  double accel = 0, yaw_accel = 0;
  for (int corner = 0; corner < 8; ++corner) {
    Vec3 U;
    for (int i = 0; i < 3; ++i) U(i) = (corner >> i & 1 ? 1.0 : -1.0) * map.limits.voltage;
    const Vec3 a = vehicle.Cv() * U;  // v̇ at v = 0
    accel = std::max(accel, std::hypot(a(0), a(1)));
    yaw_accel = std::max(yaw_accel, std::abs(a(2)) / vehicle.lambda());
  }
  const double diagonal = (map.bounds_max - map.bounds_min).norm();
  planar = std::max(0.5, std::sqrt(2 * accel * diagonal));
  yaw = vehicle.lambda() * std::max(1.0, std::sqrt(2 * yaw_accel * 2 * kPi));
  // No state beyond a speed or yaw-rate cap is valid: the box need not reach further.
  const MotionLimits& caps = map.limits.motion;
  if (caps.max_speed) planar = std::min(planar, *caps.max_speed);
  if (caps.max_yaw_rate) yaw = std::min(yaw, vehicle.lambda() * *caps.max_yaw_rate);
}

}  // namespace

void checkStartInVelocityBox(const Map& map) {
  double planar_speed, yaw_speed;
  velocityBounds(map, planar_speed, yaw_speed);
  for (int i = 0; i < 3; ++i) {
    const double limit = i < 2 ? planar_speed : yaw_speed;
    // A start outside the box would end the search after 0 iterations with "no solution".
    if (!(std::abs(map.start.v(i)) <= limit))
      throw InputError("map.start.v[" + std::to_string(i) + "]",
                       fmt::format("{:.6g} is outside the planner's velocity box [-{:.6g}, {:.6g}] "
                                   "(flat-out acceleration across the map)",
                                   map.start.v(i), limit, limit));
  }
}

namespace {

void validateOptions(const KinodynamicOptions& o) {
  input_ranges::positiveNumber(o.time_limit, InputField::option("time_limit"));
  input_ranges::positiveNumber(o.propagation_step, InputField::option("propagation_step"));
  input_ranges::positiveNumber(o.substep, InputField::option("substep"));
  input_ranges::positiveNumber(o.velocity_weight, InputField::option("velocity_weight"));
  input_ranges::positiveNumber(o.goal_speed_tolerance, InputField::option("goal_speed_tolerance"));
  input_ranges::positiveNumber(o.goal_yaw_rate_tolerance,
                               InputField::option("goal_yaw_rate_tolerance"));
  if (!(o.goal_tolerance_scale > 0 && o.goal_tolerance_scale <= 1))
    throw InputError::option("goal_tolerance_scale", "must be in (0, 1]");
  if (o.min_control_steps < 1 || o.max_control_steps < o.min_control_steps)
    throw InputError::option("max_control_steps", "control steps must satisfy 1 <= min <= max");
  if (!(o.goal_bias >= 0 && o.goal_bias <= 1))
    throw InputError::option("goal_bias", "must be in [0, 1]");
  if (!(o.selection_radius > 0 && o.pruning_radius > 0))
    throw InputError::option("selection_radius", "SST radii must be positive");
  if (!(o.blind_fine_fraction >= 0 && o.blind_fine_fraction <= 1))
    throw InputError::option("blind_fine_fraction", "must be in [0, 1]");
  if (!(o.goal_steering_fraction >= 0 && o.goal_steering_fraction <= 1))
    throw InputError::option("goal_steering_fraction", "must be in [0, 1]");
}

template <typename Planner>
ob::PlannerPtr withGoalBias(const Problem& problem, double goal_bias) {
  auto planner = std::make_shared<Planner>(problem.si);
  planner->setGoalBias(goal_bias);
  return planner;
}

}  // namespace

PlanarState readPlanar(const ob::State* state) {
  const auto* p = pose(state);
  const double* v = velocity(state);
  PlanarState s;
  s << p->getX(), p->getY(), p->getYaw(), v[0], v[1], v[2];
  return s;
}

void writePlanar(ob::State* state, const PlanarState& s) {
  auto* p = pose(state);
  p->setXY(s(0), s(1));
  p->setYaw(wrapAngle(s(2)));
  double* v = velocity(state);
  for (int i = 0; i < 3; ++i) v[i] = s(3 + i);
}

MotionMargins readMargins(const ob::State* state) {
  const double* b = bookkeeping(state);
  MotionMargins m;
  m.reaction = b[kReactionMargin];
  m.friction = b[kFrictionMargin];
  m.clearance = b[kClearanceMargin];
  m.task = b[kTaskMargin];
  return m;
}

void writeMargins(ob::State* state, const MotionMargins& margins) {
  double* b = bookkeeping(state);
  b[kReactionMargin] = clampUnset(margins.reaction);
  b[kFrictionMargin] = clampUnset(margins.friction);
  b[kClearanceMargin] = clampUnset(margins.clearance);
  b[kTaskMargin] = clampUnset(margins.task);
}

double elapsedTime(const ob::State* state) {
  return bookkeeping(state)[kElapsedTime];
}
void setElapsedTime(ob::State* state, double t) {
  bookkeeping(state)[kElapsedTime] = t;
}

// ---- Propagator ----

Propagator::Propagator(const oc::SpaceInformationPtr& si,
                       std::shared_ptr<const KinodynamicModel> model)
    : oc::StatePropagator(si), model_(std::move(model)) {}

void Propagator::propagate(const ob::State* state, const oc::Control* control, double duration,
                           ob::State* result) const {
  // `state` and `result` may be the same object (OMPL chains steps in place): read first.
  const PlanarState start = readPlanar(state);
  const double t0 = elapsedTime(state);
  const double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
  const Vec3 U(u[0], u[1], u[2]);
  MotionMargins margins;
  const PlanarState end = model_->propagate(start, U, duration, &margins);
  writePlanar(result, end);
  writeMargins(result, margins);
  setElapsedTime(result, t0 + duration);
}

// ---- Validity ----

ValidityChecker::ValidityChecker(const oc::SpaceInformationPtr& si,
                                 std::shared_ptr<const KinodynamicModel> model)
    : ob::StateValidityChecker(si.get()), model_(std::move(model)) {}

bool ValidityChecker::isValid(const ob::State* state) const {
  const PlanarState s = readPlanar(state);
  if (!s.allFinite()) return false;
  // The step that produced the state kept every constraint at every sub-step (NaN fails too).
  if (!readMargins(state).holds()) return false;
  // Inside the state space's box (the map's bounds, and the velocity box the planners sample),
  // which OMPL's samplers assume of every tree state.
  if (!si_->satisfiesBounds(state)) return false;
  // The state itself (sampled states have no step).
  return model_->clearanceMargin(s) >= 0 && model_->stateTaskMargin(s) >= 0;
}

// ---- Control sampler ----

AdmissibleControlSampler::AdmissibleControlSampler(const oc::ControlSpace* space,
                                                   std::shared_ptr<const KinodynamicModel> model,
                                                   const Settings& settings)
    : oc::ControlSampler(space), model_(std::move(model)), settings_(settings) {}

void AdmissibleControlSampler::sample(oc::Control* control) {
  double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
  double limit = model_->voltageBox().limit();
  // Blind to the state, SST gets no braking or fine correction on purpose; a share of box
  // samples shrunk by a uniform factor gives it small voltages often enough to settle at rest.
  if (rng_.uniform01() < settings_.fine_fraction) limit *= rng_.uniform01();
  for (int i = 0; i < 3; ++i) u[i] = rng_.uniformReal(-limit, limit);
}

void AdmissibleControlSampler::sample(oc::Control* control, const ob::State* state) {
  const PlanarState s = readPlanar(state);
  const ControlPolytope polytope = model_->admissibleControls(s.tail<3>());
  Vec3 U;
  bool steered = false;
  if (rng_.uniform01() < settings_.goal_fraction) {
    const MapGoal& goal = model_->map().goal;
    PlanarState target;
    // A goal of any heading (a waypoint without theta) asks for no turn.
    target << goal.x, goal.y, goal.theta_tolerance >= kPi ? s(2) : goal.theta, 0, 0, 0;
    const double horizon =
        settings_.step * rng_.uniformInt(settings_.min_steps, settings_.max_steps);
    steered = clampToPolytope(polytope, model_->steeringControl(s, target, horizon), U);
  }
  if (!steered) {
    OmplUniform uniform(rng_);
    sampleAdmissibleControl(polytope, uniform, U);
    // With acceleration caps, a few more polytope samples for one within them (the validity
    // checker rejects the rest).
    constexpr int kAccelerationTries = 8;
    for (int attempt = 0;
         attempt < kAccelerationTries && !model_->accelerationWithinLimits(s.tail<3>(), U);
         ++attempt)
      sampleAdmissibleControl(polytope, uniform, U);
  }
  double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
  for (int i = 0; i < 3; ++i) u[i] = U(i);
}

void AdmissibleControlSampler::sampleNext(oc::Control* control, const oc::Control*) {
  sample(control);
}

void AdmissibleControlSampler::sampleNext(oc::Control* control, const oc::Control*,
                                          const ob::State* state) {
  sample(control, state);
}

// ---- Steering directed sampler ----

SteeringControlSampler::SteeringControlSampler(const oc::SpaceInformation* si,
                                               std::shared_ptr<const KinodynamicModel> model,
                                               unsigned random_candidates)
    : oc::DirectedControlSampler(si),
      model_(std::move(model)),
      random_(si->allocControlSampler()),
      random_candidates_(random_candidates),
      candidate_(si->allocControl()),
      reached_(si->allocState()),
      best_(si->allocState()) {}

SteeringControlSampler::~SteeringControlSampler() {
  si_->freeControl(candidate_);
  si_->freeState(reached_);
  si_->freeState(best_);
}

unsigned int SteeringControlSampler::sampleTo(oc::Control* control, const ob::State* source,
                                              ob::State* dest) {
  return sampleTo(control, nullptr, source, dest);
}

unsigned int SteeringControlSampler::sampleTo(oc::Control* control, const oc::Control*,
                                              const ob::State* source, ob::State* dest) {
  const unsigned min_steps = si_->getMinControlDuration(), max_steps = si_->getMaxControlDuration();
  const PlanarState from = readPlanar(source), to = readPlanar(dest);
  double best_distance = std::numeric_limits<double>::infinity();
  unsigned best_steps = 0;
  for (unsigned k = 0; k <= random_candidates_; ++k) {
    const unsigned steps = random_->sampleStepCount(min_steps, max_steps);
    bool ready = false;
    if (k == 0) {  // the steering candidate
      const ControlPolytope polytope = model_->admissibleControls(from.tail<3>());
      Vec3 U;
      if (clampToPolytope(polytope,
                          model_->steeringControl(from, to, steps * si_->getPropagationStepSize()),
                          U)) {
        double* u = candidate_->as<oc::RealVectorControlSpace::ControlType>()->values;
        for (int i = 0; i < 3; ++i) u[i] = U(i);
        ready = true;
      }
    }
    if (!ready) random_->sample(candidate_, source);
    const unsigned reached = si_->propagateWhileValid(source, candidate_, steps, reached_);
    const double distance = si_->distance(reached_, dest);
    if (distance < best_distance) {
      best_distance = distance;
      best_steps = reached;
      si_->copyControl(control, candidate_);
      si_->copyState(best_, reached_);
    }
  }
  si_->copyState(dest, best_);
  return best_steps;
}

// ---- Goal ----

Goal::Goal(const oc::SpaceInformationPtr& si, std::shared_ptr<const KinodynamicModel> model,
           const GoalTolerance& tolerance, std::shared_ptr<SearchCounters> counters)
    : ob::GoalSampleableRegion(si),
      model_(std::move(model)),
      tolerance_(tolerance),
      counters_(std::move(counters)) {
  threshold_ = 0;  // distanceGoal is 0 exactly inside the region
}

double Goal::distanceGoal(const ob::State* state) const {
  const MapGoal& goal = model_->map().goal;
  const GoalError e = goalError(model_->vehicle(), goal, readPlanar(state));
  double d = std::max(0.0, e.position - tolerance_.position) +
             0.5 * std::max(0.0, e.theta - tolerance_.theta);
  if (goal.stop)
    d += 0.5 * std::max(0.0, e.speed - tolerance_.speed) +
         0.1 * std::max(0.0, e.yaw_rate - tolerance_.yaw_rate);
  return d;
}

bool Goal::isSatisfied(const ob::State* state, double* distance) const {
  const double d = distanceGoal(state);
  if (distance) *distance = d;
  const bool satisfied =
      goalSatisfied(goalError(model_->vehicle(), model_->map().goal, readPlanar(state)), tolerance_,
                    model_->map().goal.stop);
  if (counters_) ++counters_->goal_tests;
  if (satisfied && counters_) {
    if (counters_->first_solution_iteration == 0) {
      counters_->first_solution_iteration = std::max(1ul, counters_->iterations);
      counters_->first_solution_time =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - counters_->start)
              .count();
    }
    counters_->best_duration = std::min(counters_->best_duration, elapsedTime(state));
  }
  return satisfied;
}

void Goal::sampleGoal(ob::State* state) const {
  const MapGoal& goal = model_->map().goal;
  // Inside half the tolerances, at rest for a stop goal.
  const double r = 0.5 * tolerance_.position * std::sqrt(rng_.uniform01());
  const double a = rng_.uniformReal(-kPi, kPi);
  PlanarState s;
  const double theta = tolerance_.theta >= kPi
                           ? rng_.uniformReal(-kPi, kPi)  // any heading
                           : goal.theta + rng_.uniformReal(-0.5, 0.5) * tolerance_.theta;
  s << goal.x + r * std::cos(a), goal.y + r * std::sin(a), theta, 0, 0, 0;
  if (!goal.stop) {
    const auto* bounds = &si_->getStateSpace()
                              ->as<ob::CompoundStateSpace>()
                              ->getSubspace(1)
                              ->as<ob::RealVectorStateSpace>()
                              ->getBounds();
    for (int i = 0; i < 3; ++i) s(3 + i) = rng_.uniformReal(bounds->low[i], bounds->high[i]);
  }
  writePlanar(state, s);
  double* b = bookkeeping(state);
  b[kReactionMargin] = b[kFrictionMargin] = b[kClearanceMargin] = b[kTaskMargin] = kUnset;
  b[kElapsedTime] = 0;
}

unsigned int Goal::maxSampleCount() const {
  return std::numeric_limits<unsigned int>::max();
}

// ---- Objective ----

DurationObjective::DurationObjective(const ob::SpaceInformationPtr& si)
    : ob::OptimizationObjective(si) {
  description_ = "duration";
}

ob::Cost DurationObjective::stateCost(const ob::State*) const {
  return identityCost();
}

ob::Cost DurationObjective::motionCost(const ob::State* s1, const ob::State* s2) const {
  return ob::Cost(elapsedTime(s2) - elapsedTime(s1));
}

// ---- Assembly ----

namespace {

// (x, y, θ) within the map's bounds, the velocity box, and the bookkeeping (no part of the
// metric); `planar_speed` is the box's planar limit.
std::shared_ptr<KinodynamicStateSpace> makeStateSpace(const Map& map,
                                                      const KinodynamicOptions& options,
                                                      const PositionBox* box,
                                                      double& planar_speed) {
  auto se2 = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds position(2);
  for (int i = 0; i < 2; ++i) {
    position.setLow(i, box ? box->min(i) : map.bounds_min(i));
    position.setHigh(i, box ? box->max(i) : map.bounds_max(i));
  }
  se2->setBounds(position);
  double yaw_speed;
  velocityBounds(map, planar_speed, yaw_speed);
  kinodynamic_ompl::checkStartInVelocityBox(map);  // qualified: not ADL's omniplan:: one
  auto velocity_space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds speeds(3);
  for (int i = 0; i < 3; ++i) {
    const double limit = i < 2 ? planar_speed : yaw_speed;
    speeds.setLow(i, -limit);
    speeds.setHigh(i, limit);
  }
  velocity_space->setBounds(speeds);
  auto book = std::make_shared<BookkeepingSpace>();
  book->setBounds(-kUnset, kUnset);
  book->setStateSamplerAllocator(
      [](const ob::StateSpace* s) { return std::make_shared<BookkeepingSampler>(s); });
  auto space = std::make_shared<KinodynamicStateSpace>(StateMetric{options.velocity_weight});
  space->addSubspace(se2, 1.0);
  space->addSubspace(velocity_space, options.velocity_weight);
  space->addSubspace(book, 0.0);  // bookkeeping: no part of the metric
  space->lock();
  return space;
}

// The voltages within the limit, sampled admissibly.
std::shared_ptr<oc::RealVectorControlSpace> makeControlSpace(
    const ob::StateSpacePtr& space, const Map& map, const KinodynamicOptions& options,
    const std::shared_ptr<KinodynamicModel>& model) {
  auto controls = std::make_shared<oc::RealVectorControlSpace>(space, 3);
  ob::RealVectorBounds voltage(3);
  voltage.setLow(-map.limits.voltage);
  voltage.setHigh(map.limits.voltage);
  controls->setBounds(voltage);
  AdmissibleControlSampler::Settings sampling;
  sampling.fine_fraction = options.blind_fine_fraction;
  sampling.goal_fraction = options.goal_steering_fraction;
  sampling.step = options.propagation_step;
  sampling.min_steps = options.min_control_steps;
  sampling.max_steps = options.max_control_steps;
  controls->setControlSamplerAllocator([model, sampling](const oc::ControlSpace* cs) {
    return std::make_shared<AdmissibleControlSampler>(cs, model, sampling);
  });
  return controls;
}

std::shared_ptr<oc::SpaceInformation> makeSpaceInformation(
    const ob::StateSpacePtr& space, const oc::ControlSpacePtr& controls,
    const KinodynamicOptions& options, const std::shared_ptr<KinodynamicModel>& model) {
  auto si = std::make_shared<oc::SpaceInformation>(space, controls);
  si->setStatePropagator(std::make_shared<Propagator>(si, model));
  si->setStateValidityChecker(std::make_shared<ValidityChecker>(si, model));
  si->setPropagationStepSize(options.propagation_step);
  si->setMinMaxControlDuration(options.min_control_steps, options.max_control_steps);
  const unsigned candidates = options.random_candidates;
  si->setDirectedControlSamplerAllocator([model, candidates](const oc::SpaceInformation* s) {
    return std::make_shared<SteeringControlSampler>(s, model, candidates);
  });
  si->setup();
  return si;
}

// The start, with its margins: clear, and some admissible voltage exists at its velocity; the
// goal clear too.
ob::ProblemDefinitionPtr makeProblemDefinition(const Map& map, const KinodynamicOptions& options,
                                               const KinodynamicModel& model,
                                               const oc::SpaceInformationPtr& si) {
  PlanarState start;
  start << map.start.x, map.start.y, map.start.theta, map.start.v;
  const double start_clearance = model.clearanceMargin(start) + options.slack.clearance;
  if (model.clearanceMargin(start) < 0)
    throw InputError("start", "footprint is not clear of the obstacles and bounds (clearance " +
                                  fmt::format("{:.6g}", start_clearance) + " m)");
  Vec3 U0;
  if (!findAdmissibleControl(model.admissibleControls(map.start.v), U0))
    throw InputError("start.v",
                     "no voltage within the limits keeps N_i >= epsilon at this velocity");
  PlanarState goal_state;
  goal_state << map.goal.x, map.goal.y, map.goal.theta, 0, 0, 0;
  if (model.clearanceMargin(goal_state) < 0)
    throw InputError("goal", "footprint is not clear of the obstacles and bounds");

  // The start's task margin is its state's (its voltage U0 is no choice of the plan).
  MotionMargins start_margins = model.margins(start, U0);
  start_margins.task = model.stateTaskMargin(start);
  if (start_margins.task < 0)
    throw InputError("start",
                     "breaks the first segment's speed or yaw-rate limit, heading rule "
                     "or keep-in region");
  ob::State* s = si->allocState();
  writePlanar(s, start);
  writeMargins(s, start_margins);
  setElapsedTime(s, 0);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->addStartState(s);
  si->freeState(s);
  return pdef;
}

}  // namespace

Problem makeProblem(const Map& map, const KinodynamicOptions& options, const PositionBox* box) {
  validateOptions(options);
  if (!map.vehicle) throw InputError("vehicle", "missing");
  Problem problem;
  auto model = std::make_shared<KinodynamicModel>(map, options.substep, options.slack);
  problem.model = model;
  problem.counters = std::make_shared<SearchCounters>();

  double planar_speed;
  const std::shared_ptr<KinodynamicStateSpace> space =
      makeStateSpace(map, options, box, planar_speed);
  const double extent =
      box ? (box->max - box->min).maxCoeff() : (map.bounds_max - map.bounds_min).maxCoeff();
  space->registerDefaultProjection(std::make_shared<PlanarProjection>(
      space.get(), std::vector<double>{extent / 20, extent / 20, planar_speed / 5}));
  const auto controls = makeControlSpace(space, map, options, model);
  const auto si = makeSpaceInformation(space, controls, options, model);
  problem.si = si;
  problem.pdef = makeProblemDefinition(map, options, *model, si);

  GoalTolerance tolerance;
  tolerance.position = map.goal.position_tolerance * options.goal_tolerance_scale;
  tolerance.theta = map.goal.theta_tolerance * options.goal_tolerance_scale;
  tolerance.speed = options.goal_speed_tolerance * options.goal_tolerance_scale;
  tolerance.yaw_rate = options.goal_yaw_rate_tolerance * options.goal_tolerance_scale;
  problem.goal = std::make_shared<Goal>(si, model, tolerance, problem.counters);
  problem.pdef->setGoal(problem.goal);
  problem.pdef->setOptimizationObjective(std::make_shared<DurationObjective>(si));
  return problem;
}

ob::PlannerPtr makePlanner(const Problem& problem, const std::string& name,
                           const KinodynamicOptions& options) {
  const std::string canonical = canonicalPlannerName(name);
  ob::PlannerPtr planner;
  if (canonical == "SST") {
    auto sst = std::make_shared<KdSST>(problem.si, StateMetric{options.velocity_weight});
    sst->setGoalBias(options.goal_bias);
    sst->setSelectionRadius(options.selection_radius);
    sst->setPruningRadius(options.pruning_radius);
    planner = sst;
  } else if (canonical == "RRT") {
    auto rrt = std::make_shared<KdRRT>(problem.si, StateMetric{options.velocity_weight});
    rrt->setGoalBias(options.goal_bias);
    planner = rrt;
  } else if (canonical == "KPIECE1") {
    planner = withGoalBias<oc::KPIECE1>(problem, options.goal_bias);
  } else if (canonical == "EST") {
    planner = withGoalBias<oc::EST>(problem, options.goal_bias);
  } else {
    planner = withGoalBias<oc::PDST>(problem, options.goal_bias);
  }
  planner->setProblemDefinition(problem.pdef);
  planner->setup();
  return planner;
}

}  // namespace omniplan::kinodynamic_ompl
