#include "omniplan/kinodynamic/kinodynamic.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "kinodynamic_ompl.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {
namespace {

namespace ko = kinodynamic_ompl;

// OMPL's console level for the duration of a call (OMPL informs about every tree it builds).
class OmplLogLevel {
 public:
  explicit OmplLogLevel(ompl::msg::LogLevel level) : saved_(ompl::msg::getLogLevel()) {
    ompl::msg::setLogLevel(level);
  }
  ~OmplLogLevel() { ompl::msg::setLogLevel(saved_); }
  OmplLogLevel(const OmplLogLevel&) = delete;
  OmplLogLevel& operator=(const OmplLogLevel&) = delete;

 private:
  ompl::msg::LogLevel saved_;
};

// Warnings only while any search runs, on any thread; the level from before the first one
// comes back after the last one (a plain OmplLogLevel per thread would restore out of turn).
class OmplWarningsWhileSearching {
 public:
  OmplWarningsWhileSearching() {
    std::lock_guard<std::mutex> lock(state().mutex);
    if (state().searches++ == 0) state().saved.emplace(ompl::msg::LOG_WARN);
  }
  ~OmplWarningsWhileSearching() {
    std::lock_guard<std::mutex> lock(state().mutex);
    if (--state().searches == 0) state().saved.reset();
  }
  OmplWarningsWhileSearching(const OmplWarningsWhileSearching&) = delete;
  OmplWarningsWhileSearching& operator=(const OmplWarningsWhileSearching&) = delete;

 private:
  struct State {
    std::mutex mutex;
    int searches = 0;
    std::optional<OmplLogLevel> saved;
  };
  static State& state() {
    static State s;
    return s;
  }
};

// OMPL seeds every generator it builds from one process-wide generator. A search holds this
// turn from seeding it until the planner's first termination check, by which time the planner
// has built all of its generators (OMPL 1.5's control planners build their samplers before
// their loop), so searches on several threads each stay a function of their own seed.
std::mutex& omplConstructionTurn() {
  static std::mutex turn;
  return turn;
}

// OMPL draws the seed of every RNG it constructs from one global generator. Re-seeding it before
// any OMPL object of this run is built makes the run a function of `seed` alone, even in a
// process that planned before (OMPL then complains that generation already started, but re-seeds
// all the same; the complaint is silenced).
void seedOmpl(unsigned long seed) {
  // Spread user seeds over OMPL's 32-bit range; OMPL rejects 0.
  std::uint_fast32_t mixed =
      static_cast<std::uint_fast32_t>((seed * 2654435761ul + 12345u) & 0xffffffffu);
  if (mixed == 0) mixed = 1;
  OmplLogLevel quiet(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(mixed);
}

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

}  // namespace

const std::vector<std::string>& kinodynamicPlannerNames() {
  static const std::vector<std::string> names = {"SST", "RRT", "KPIECE1", "EST", "PDST"};
  return names;
}

std::string canonicalPlannerName(const std::string& name) {
  const std::string wanted = upper(name);
  for (const std::string& known : kinodynamicPlannerNames())
    if (known == wanted) return known;
  throw InputError("--planner", "unknown planner '" + name + "' (SST, RRT, KPIECE1, EST, PDST)");
}

Trajectory rolloutTrajectory(const KinodynamicModel& model, const std::vector<Vec3>& controls,
                             const std::vector<double>& durations, double propagation_step,
                             MotionMargins* margins) {
  const Map& map = model.map();
  Trajectory trajectory;
  trajectory.map = map.name;
  trajectory.vehicle = model.vehicle().params();
  trajectory.stage = "kinodynamic";
  trajectory.control_interpolation = ControlInterpolation::ZeroOrderHold;
  trajectory.reaction_margin = map.limits.reaction_margin;
  trajectory.voltage_limit = map.limits.voltage;

  PlanarState s;
  s << map.start.x, map.start.y, map.start.theta, map.start.v;
  double t = 0;
  MotionMargins total;
  for (std::size_t k = 0; k < controls.size(); ++k) {
    const int steps = std::max(1, static_cast<int>(std::lround(durations[k] / propagation_step)));
    const double h = durations[k] / steps;
    for (int j = 0; j < steps; ++j) {
      trajectory.t.push_back(t);
      trajectory.states.push_back(s);
      trajectory.controls.push_back(controls[k]);
      MotionMargins step_margins;
      s = model.propagate(s, controls[k], h, &step_margins);
      total.include(step_margins);
      t += h;
    }
  }
  trajectory.t.push_back(t);
  trajectory.states.push_back(s);
  trajectory.controls.push_back(controls.empty() ? Vec3::Zero() : controls.back());
  for (std::size_t i = 0; i < trajectory.t.size(); ++i)
    trajectory.reactions.push_back(
        reactions(model.vehicle(), trajectory.states[i].tail<3>(), trajectory.controls[i]));
  if (margins) *margins = total;
  return trajectory;
}

KinodynamicResult planKinodynamic(const Map& map, const KinodynamicOptions& options) {
  KinodynamicResult result;
  result.planner = canonicalPlannerName(options.planner);
  OmplWarningsWhileSearching quiet;
  std::unique_lock<std::mutex> construction(omplConstructionTurn());
  seedOmpl(options.seed);  // before any OMPL object of this run exists
  ko::Problem problem = ko::makeProblem(map, options);
  ompl::base::PlannerPtr planner = ko::makePlanner(problem, result.planner, options);

  ko::SearchCounters& counters = *problem.counters;
  counters.start = std::chrono::steady_clock::now();
  auto elapsed = [&counters] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - counters.start).count();
  };
  const bool improves = result.planner == "SST";  // the others stop at their first solution
  double next_progress = options.progress_interval;
  bool stopped_by_time = false;
  // Deterministic stops first (iteration budgets), then the wall clock.
  ompl::base::PlannerTerminationCondition ptc([&]() -> bool {
    if (construction.owns_lock()) construction.unlock();  // every generator is built
    const unsigned long iteration = ++counters.iterations;
    if (options.max_iterations > 0 && iteration >= options.max_iterations) return true;
    if (counters.first_solution_iteration > 0) {
      if (!improves) return true;
      const auto extra =
          std::max<unsigned long>(options.min_improvement_iterations,
                                  static_cast<unsigned long>(options.improvement_ratio *
                                                             counters.first_solution_iteration));
      if (iteration >= counters.first_solution_iteration + extra) return true;
    }
    const double now = elapsed();
    if (now >= options.time_limit) {
      stopped_by_time = true;
      return true;
    }
    if (options.progress && now >= next_progress) {
      next_progress = now + options.progress_interval;
      KinodynamicProgress progress;
      progress.elapsed = now;
      progress.iterations = iteration;
      progress.solved = counters.first_solution_iteration > 0;
      progress.best_duration = progress.solved ? counters.best_duration : 0;
      options.progress(progress);
    }
    return false;
  });
  planner->solve(ptc);
  result.planning_time = elapsed();
  result.iterations = counters.iterations;
  result.stopped_by_time_limit = stopped_by_time;
  result.first_solution_iteration = counters.first_solution_iteration;
  result.first_solution_time = counters.first_solution_time;

  const auto& pdef = problem.pdef;
  result.goal_distance = std::numeric_limits<double>::infinity();
  if (pdef->getSolutionCount() > 0) {
    const ompl::base::PlannerSolution best = pdef->getSolutions().front();
    result.goal_distance = best.difference_;
  }
  if (!pdef->hasExactSolution()) {
    if (pdef->getSolutionCount() > 0) {  // the closest approach, for the message
      result.approximate = true;
      auto* approx = pdef->getSolutionPath()->as<ompl::control::PathControl>();
      result.goal_error =
          goalError(*map.vehicle, map.goal, ko::readPlanar(approx->getStates().back()));
    }
    return result;
  }

  auto* path = pdef->getSolutionPath()->as<ompl::control::PathControl>();
  std::vector<Vec3> controls;
  std::vector<double> durations;
  for (std::size_t k = 0; k < path->getControlCount(); ++k) {
    const double* u =
        path->getControl(k)->as<ompl::control::RealVectorControlSpace::ControlType>()->values;
    controls.emplace_back(u[0], u[1], u[2]);
    durations.push_back(path->getControlDuration(k));
  }
  result.trajectory = rolloutTrajectory(*problem.model, controls, durations,
                                        options.propagation_step, &result.margins);
  result.segments = controls.size();
  for (std::size_t k = 1; k < result.trajectory.states.size(); ++k)
    result.path_length +=
        (result.trajectory.states[k].head<2>() - result.trajectory.states[k - 1].head<2>()).norm();
  const PlanarState& end = result.trajectory.states.back();
  result.goal_error = goalError(*map.vehicle, map.goal, end);
  // The rollout repeats the planner's own propagation, so it must land where the planner did
  // (up to rounding: the planner's states hold θ wrapped, the rollout's θ is continuous).
  const PlanarState planner_end = ko::readPlanar(path->getStates().back());
  const double mismatch = std::hypot(end(0) - planner_end(0), end(1) - planner_end(1));
  constexpr double kRounding = 1e-9;
  const bool margins_hold = result.margins.reaction >= -kRounding &&
                            result.margins.friction >= -kRounding &&
                            result.margins.clearance >= -kRounding;
  if (!(mismatch < 1e-6) || !margins_hold ||
      !goalSatisfied(result.goal_error, problem.goal->tolerance(), map.goal.stop))
    throw std::logic_error(
        "kinodynamic: the rollout of the planner's controls disagrees with the planner (end "
        "position off by " +
        std::to_string(mismatch) + " m, margins " + std::to_string(result.margins.reaction) +
        " N, " + std::to_string(result.margins.friction) + " N, " +
        std::to_string(result.margins.clearance) + " m, goal error " +
        std::to_string(result.goal_error.position) + " m)");
  result.status = KinodynamicStatus::kSolved;
  result.trajectory.planner = result.planner;
  result.trajectory.seed = options.seed;
  result.trajectory.planning_time = result.planning_time;
  return result;
}

}  // namespace omniplan
