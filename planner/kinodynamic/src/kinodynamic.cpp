#include "omniplan/kinodynamic/kinodynamic.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>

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
  throw InputError::option("planner",
                           "unknown planner '" + name + "' (SST, RRT, KPIECE1, EST, PDST)");
}

Trajectory rolloutTrajectory(const KinodynamicModel& model, const std::vector<Vec3>& controls,
                             const std::vector<double>& durations, double propagation_step,
                             MotionMargins* margins) {
  const Map& map = model.map();
  Trajectory trajectory = trajectoryHeader(map, "kinodynamic", ControlInterpolation::ZeroOrderHold);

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

namespace {

// A heading tolerance that accepts every heading (goal errors are in [0, π]; also after the
// planner scales the tolerance by goal_tolerance_scale).
constexpr double kAnyHeading = 4.0;

// The map of segment k (docs/planning.md §3.3): from `start` to the segment's end as the goal,
// with the segment's heading rule and keep-in and no waypoints, so that the one-move machinery
// plans it. For a map without waypoints and segment 0 it equals the map.
Map segmentMap(const Map& map, std::size_t segment, const PlanarState& start) {
  Map out = map;
  out.waypoints.clear();
  out.start.x = start(0);
  out.start.y = start(1);
  out.start.theta = start(2);
  out.start.v = start.tail<3>();
  const MapWaypoint end = segmentEnd(map, segment);
  out.goal.x = end.x;
  out.goal.y = end.y;
  out.goal.theta = end.theta.value_or(0.0);
  out.goal.position_tolerance = end.position_tolerance;
  out.goal.theta_tolerance = end.theta ? end.theta_tolerance : kAnyHeading;
  out.goal.stop = end.stop;
  out.heading = segmentHeading(map, segment);
  out.goal.heading.reset();
  out.keep_in = segmentKeepIn(map, segment);
  out.goal.keep_in.clear();
  return out;
}

// The map searched through the guide's points as waypoints (no heading, no stop).
Map guidedMap(const Map& map, const KinodynamicOptions& options) {
  Map out = map;
  for (const Eigen::Vector2d& p : options.guide) {
    MapWaypoint w;
    w.x = p.x();
    w.y = p.y();
    w.position_tolerance = options.guide_tolerance;
    out.waypoints.push_back(w);
  }
  return out;
}

// A guided segment's positions: the rectangle of its start and end, guide_corridor wider on
// every side, within the map's bounds.
ko::PositionBox guidedSegmentBox(const Map& segment_map, const KinodynamicOptions& options) {
  const Eigen::Vector2d from(segment_map.start.x, segment_map.start.y),
      to(segment_map.goal.x, segment_map.goal.y);
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(options.guide_corridor);
  ko::PositionBox box;
  box.min = (from.cwiseMin(to) - margin).cwiseMax(segment_map.bounds_min);
  box.max = (from.cwiseMax(to) + margin).cwiseMin(segment_map.bounds_max);
  return box;
}

// The search of one segment: its own OMPL problem, seed and budgets.
struct SegmentSearch {
  bool solved = false;
  bool approximate = false;
  bool stopped_by_time = false;
  bool dead_end = false;  // the tree never grew past its start (see kDeadEndIterations)
  unsigned long iterations = 0, first_solution_iteration = 0;
  double first_solution_time = 0;  // s since the whole search started
  double goal_distance = std::numeric_limits<double>::infinity();
  PlanarState approximate_end;  // closest approach when not solved but approximate
  Trajectory trajectory;        // when solved
  std::size_t controls = 0;
  MotionMargins margins;
};

// The rollout of the planner's exact solution: the segment's trajectory, which must agree with
// the planner's own propagation.
void rolloutSolution(const ko::Problem& problem, const Map& segment_map,
                     const KinodynamicOptions& options, SegmentSearch& out) {
  auto* path = problem.pdef->getSolutionPath()->as<ompl::control::PathControl>();
  std::vector<Vec3> controls;
  std::vector<double> durations;
  for (std::size_t k = 0; k < path->getControlCount(); ++k) {
    const double* u =
        path->getControl(k)->as<ompl::control::RealVectorControlSpace::ControlType>()->values;
    controls.emplace_back(u[0], u[1], u[2]);
    durations.push_back(path->getControlDuration(k));
  }
  out.trajectory = rolloutTrajectory(*problem.model, controls, durations, options.propagation_step,
                                     &out.margins);
  out.controls = controls.size();
  const PlanarState& end = out.trajectory.states.back();
  const GoalError goal_error = goalError(*segment_map.vehicle, segment_map.goal, end);
  // The rollout repeats the planner's own propagation, so it must land where the planner did
  // (up to rounding: the planner's states hold θ wrapped, the rollout's θ is continuous).
  const PlanarState planner_end = ko::readPlanar(path->getStates().back());
  const double mismatch = std::hypot(end(0) - planner_end(0), end(1) - planner_end(1));
  constexpr double kRounding = 1e-9;
  const bool margins_hold = out.margins.reaction >= -kRounding &&
                            out.margins.friction >= -kRounding &&
                            out.margins.clearance >= -kRounding && out.margins.task >= -kRounding;
  if (!(mismatch < 1e-6) || !margins_hold ||
      !goalSatisfied(goal_error, problem.goal->tolerance(), segment_map.goal.stop))
    throw std::logic_error(
        "kinodynamic: the rollout of the planner's controls disagrees with the planner (end "
        "position off by " +
        std::to_string(mismatch) + " m, margins " + std::to_string(out.margins.reaction) + " N, " +
        std::to_string(out.margins.friction) + " N, " + std::to_string(out.margins.clearance) +
        " m, task " + std::to_string(out.margins.task) + ", goal error " +
        std::to_string(goal_error.position) + " m)");
  out.solved = true;
}

SegmentSearch searchSegment(const Map& segment_map, const KinodynamicOptions& options,
                            const ko::PositionBox* box, unsigned long seed, double time_limit,
                            unsigned long max_iterations,
                            std::chrono::steady_clock::time_point start,
                            const std::string& planner_name, double progress_offset_iterations,
                            unsigned long dead_end_iterations) {
  SegmentSearch out;
  std::unique_lock<std::mutex> construction(omplConstructionTurn());
  seedOmpl(seed);  // before any OMPL object of this segment exists
  ko::Problem problem = ko::makeProblem(segment_map, options, box);
  ompl::base::PlannerPtr planner = ko::makePlanner(problem, planner_name, options);

  ko::SearchCounters& counters = *problem.counters;
  counters.start = start;
  auto elapsed = [&counters] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - counters.start).count();
  };
  const bool improves = planner_name == "SST";  // the others stop at their first solution
  double next_progress = options.progress_interval;
  // Deterministic stops first (iteration budgets), then the wall clock.
  ompl::base::PlannerTerminationCondition ptc([&]() -> bool {
    if (construction.owns_lock()) construction.unlock();  // every generator is built
    const unsigned long iteration = ++counters.iterations;
    if (max_iterations > 0 && iteration >= max_iterations) return true;
    if (dead_end_iterations > 0 && iteration >= dead_end_iterations && counters.goal_tests == 0) {
      out.dead_end = true;
      return true;
    }
    if (counters.first_solution_iteration > 0) {
      if (!improves) return true;
      const auto extra =
          std::max<unsigned long>(options.min_improvement_iterations,
                                  static_cast<unsigned long>(options.improvement_ratio *
                                                             counters.first_solution_iteration));
      if (iteration >= counters.first_solution_iteration + extra) return true;
    }
    const double now = elapsed();
    if (now >= time_limit) {
      out.stopped_by_time = true;
      return true;
    }
    if (options.progress && now >= next_progress) {
      next_progress = now + options.progress_interval;
      KinodynamicProgress progress;
      progress.elapsed = now;
      progress.iterations = static_cast<unsigned long>(progress_offset_iterations) + iteration;
      progress.solved = counters.first_solution_iteration > 0;
      progress.best_duration = progress.solved ? counters.best_duration : 0;
      options.progress(progress);
    }
    return false;
  });
  planner->solve(ptc);
  out.iterations = counters.iterations;
  out.first_solution_iteration = counters.first_solution_iteration;
  out.first_solution_time = counters.first_solution_time;

  const auto& pdef = problem.pdef;
  if (pdef->getSolutionCount() > 0) out.goal_distance = pdef->getSolutions().front().difference_;
  if (!pdef->hasExactSolution()) {
    if (pdef->getSolutionCount() > 0) {  // the closest approach, for the message
      out.approximate = true;
      auto* approx = pdef->getSolutionPath()->as<ompl::control::PathControl>();
      out.approximate_end = ko::readPlanar(approx->getStates().back());
    }
    return out;
  }

  rolloutSolution(problem, segment_map, options, out);
  return out;
}

// Appends `piece` (which starts where `whole` ends) to `whole`: the junction knot once, with the
// piece's first control (ZOH: the control that acts from there on).
void appendPiece(Trajectory& whole, const Trajectory& piece) {
  if (whole.t.empty()) {
    whole = piece;
    return;
  }
  const double offset = whole.t.back();
  whole.t.pop_back();
  whole.states.pop_back();
  whole.controls.pop_back();
  whole.reactions.pop_back();
  for (std::size_t k = 0; k < piece.t.size(); ++k) {
    whole.t.push_back(offset + piece.t[k]);
    whole.states.push_back(piece.states[k]);
    whole.controls.push_back(piece.controls[k]);
    whole.reactions.push_back(piece.reactions[k]);
  }
}

// The segments found so far; a segment that finds nothing sends the search back to plan the one
// before it again with another seed (a few times per run): the state a waypoint was reached in
// can be a dead end (inside a gate, moving at a wall).
constexpr int kMaxBacktracks = 3;
// A segment whose tree is still its start alone after this many iterations starts in a dead end
// (every control leaves a rule at once: e.g. too fast to keep pointing at the target): it
// backtracks at once instead of spending its share of the time. Such retries cost little and
// have their own count.
constexpr unsigned long kDeadEndIterations = 20000;
constexpr int kMaxDeadEndBacktracks = 10;

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The budgets of one segment's search.
struct SegmentBudget {
  double time_limit;
  unsigned long max_iterations, seed;
  KinodynamicOptions options;
};

// What is left of the budgets, shared equally by the `left` segments still to plan: time a
// segment does not use goes to the later ones. A segment with no retry to fall back on (the
// first, or the retries used up) may use all of the time left: ending at its share would end the
// run with no solution, and a segment before a waypoint stops at its first solution anyway.
SegmentBudget segmentBudget(const KinodynamicOptions& options, std::size_t k, std::size_t segments,
                            bool can_backtrack, unsigned long iterations, unsigned long attempt,
                            std::chrono::steady_clock::time_point start) {
  const std::size_t left = segments - k;
  SegmentBudget budget;
  budget.time_limit = can_backtrack
                          ? secondsSince(start) + (options.time_limit - secondsSince(start)) / left
                          : options.time_limit;
  const unsigned long used = std::min(iterations, options.max_iterations);
  budget.max_iterations =
      options.max_iterations > 0 ? std::max(1ul, (options.max_iterations - used) / left) : 0;
  // Segment 0 keeps the run's own seed: a map without waypoints plans exactly as before.
  budget.seed = options.seed + 7919ul * k + 104729ul * attempt;
  // A segment before a waypoint stops at its first solution: the refinement retimes it anyway,
  // and the time SST would spend improving it is what the later segments lack.
  budget.options = options;
  if (k + 1 < segments) {
    budget.options.improvement_ratio = 0;
    budget.options.min_improvement_iterations = 0;
  }
  return budget;
}

// The search of segment k; a segment after a waypoint that cannot start from the state reached
// there names the waypoint. After a guide's point it is a dead end (the guide is no task: the
// search backtracks).
SegmentSearch searchSegmentAt(std::size_t k, const Map& segment_map, const SegmentBudget& budget,
                              bool guided, std::chrono::steady_clock::time_point start,
                              const std::string& planner_name, unsigned long iterations) {
  const std::optional<ko::PositionBox> box =
      guided ? std::optional<ko::PositionBox>(guidedSegmentBox(segment_map, budget.options))
             : std::nullopt;
  try {
    return searchSegment(segment_map, budget.options, box ? &*box : nullptr, budget.seed,
                         budget.time_limit, budget.max_iterations, start, planner_name,
                         static_cast<double>(iterations), k > 0 ? kDeadEndIterations : 0);
  } catch (const InputError& e) {
    if (k == 0) throw;
    if (guided) {
      SegmentSearch dead_end;
      dead_end.dead_end = true;
      return dead_end;
    }
    throw InputError("waypoints[" + std::to_string(k - 1) + "]",
                     std::string("the next segment cannot start from the state reached there (") +
                         e.what() + ")");
  }
}

// The run ends at segment k, which found nothing.
void recordFailure(const Map& map, const Map& segment_map, const SegmentSearch& search,
                   std::size_t k, unsigned long iterations, double planning_time,
                   KinodynamicResult& result) {
  result.planning_time = planning_time;
  result.iterations = iterations;
  result.first_solution_iteration = 0;
  result.first_solution_time = 0;
  result.failed_segment = k;
  if (search.approximate) {
    result.approximate = true;
    result.goal_error = goalError(*map.vehicle, segment_map.goal, search.approximate_end);
  }
}

// The found segments joined into the run's trajectory (the waypoints' passage times unless the
// segments are a guide's).
void recordSolution(const Map& map, const KinodynamicOptions& options,
                    const std::vector<SegmentSearch>& found, bool guided, unsigned long iterations,
                    std::chrono::steady_clock::time_point start, KinodynamicResult& result) {
  Trajectory whole;
  std::vector<double> passage_times;
  for (std::size_t k = 0; k < found.size(); ++k) {
    appendPiece(whole, found[k].trajectory);
    if (k + 1 < found.size() && !guided) passage_times.push_back(whole.t.back());
    result.segments += found[k].controls;
    result.margins.include(found[k].margins);
  }
  result.planning_time = secondsSince(start);
  result.iterations = iterations;
  result.trajectory = std::move(whole);
  result.trajectory.map = map.name;
  result.trajectory.waypoint_times = passage_times;
  for (std::size_t k = 1; k < result.trajectory.states.size(); ++k)
    result.path_length +=
        (result.trajectory.states[k].head<2>() - result.trajectory.states[k - 1].head<2>()).norm();
  result.goal_error = goalError(*map.vehicle, map.goal, result.trajectory.states.back());
  result.status = KinodynamicStatus::kSolved;
  result.trajectory.planner = result.planner;
  result.trajectory.seed = options.seed;
  result.trajectory.planning_time = result.planning_time;
}

}  // namespace

void checkStartInVelocityBox(const Map& map) {
  ko::checkStartInVelocityBox(map);
}

KinodynamicResult planKinodynamic(const Map& map, const KinodynamicOptions& options) {
  KinodynamicResult result;
  result.planner = canonicalPlannerName(options.planner);
  OmplWarningsWhileSearching quiet;
  const auto start = std::chrono::steady_clock::now();
  const bool guided = !options.guide.empty() && map.waypoints.empty();
  const Map guided_map = guided ? guidedMap(map, options) : Map{};
  const Map& route = guided ? guided_map : map;  // the segments' ends
  const std::size_t segments = segmentCount(route);
  // A guide's many short segments may each need a retry.
  const int max_backtracks =
      guided ? std::max(kMaxBacktracks, static_cast<int>(segments)) : kMaxBacktracks;
  PlanarState start_state;
  start_state << map.start.x, map.start.y, map.start.theta, map.start.v;
  std::vector<SegmentSearch> found;
  std::vector<unsigned long> attempts(segments, 0);
  int backtracks = 0, dead_end_backtracks = 0;
  unsigned long iterations = 0;
  result.goal_distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < segments;) {
    const PlanarState from = k == 0 ? start_state : found[k - 1].trajectory.states.back();
    const Map segment_map = segmentMap(route, k, from);
    const bool can_backtrack = k > 0 && backtracks < max_backtracks;
    SegmentBudget budget =
        segmentBudget(options, k, segments, can_backtrack, iterations, attempts[k], start);
    if (guided && can_backtrack && options.guide_segment_iterations > 0)
      budget.max_iterations = budget.max_iterations > 0 ? std::min(budget.max_iterations,
                                                                   options.guide_segment_iterations)
                                                        : options.guide_segment_iterations;
    SegmentSearch search =
        searchSegmentAt(k, segment_map, budget, guided, start, result.planner, iterations);
    if (search.first_solution_iteration > 0 && k + 1 == segments) {
      result.first_solution_iteration = iterations + search.first_solution_iteration;
      result.first_solution_time = search.first_solution_time;
    }
    iterations += search.iterations;
    result.stopped_by_time_limit = result.stopped_by_time_limit || search.stopped_by_time;
    result.goal_distance = search.goal_distance;
    if (search.dead_end) ++result.dead_ends;
    const bool retry =
        search.dead_end ? dead_end_backtracks < kMaxDeadEndBacktracks : backtracks < max_backtracks;
    if (!search.solved && k > 0 && retry && secondsSince(start) < options.time_limit) {
      ++(search.dead_end ? dead_end_backtracks : backtracks);
      --k;
      ++attempts[k];
      found.pop_back();
      continue;
    }
    if (!search.solved) {
      recordFailure(map, segment_map, search, k, iterations, secondsSince(start), result);
      return result;
    }
    found.push_back(std::move(search));
    ++k;
  }
  recordSolution(map, options, found, guided, iterations, start, result);
  return result;
}

}  // namespace omniplan
