// The `plan` pipeline (docs/planning.md §1): search, verify, refine a verified trajectory, keep
// the search's when the refinement fails; outputs only for a verified result.
#include "omniplan/planner/plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "omniplan/core/map_io.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/planner/geometric_routes.hpp"
#include "omniplan/planner/homotopy.hpp"
#include "omniplan/report/report.hpp"
#include "plan_feedback.hpp"

namespace omniplan {
namespace {

std::string fixed(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", value);
  return buffer;
}

using Clock = std::chrono::steady_clock;

const char* const kNoSearchTime = "the search time limit was used up";

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

int hardwareThreads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// The route's positions, ending at the goal itself: every route's loop then closes by the same
// straight line goal → start, so an obstacle on that line gets the same treatment in all.
std::vector<Eigen::Vector2d> routeToGoal(const Trajectory& trajectory, const Map& map) {
  std::vector<Eigen::Vector2d> route;
  route.reserve(trajectory.states.size() + 1);
  for (const PlanarState& s : trajectory.states) route.push_back(s.head<2>());
  route.emplace_back(map.goal.x, map.goal.y);
  return route;
}

KinodynamicOptions searchOptions(const PlanOptions& o, unsigned long seed, double time_limit) {
  KinodynamicOptions search;
  search.planner = o.planner;
  search.time_limit = time_limit;
  search.seed = seed;
  search.max_iterations = o.max_iterations;
  search.progress = o.search_progress;
  if (o.improvement_iterations >= 0) {  // the same budget for every candidate
    search.improvement_ratio = 0;
    search.min_improvement_iterations = static_cast<unsigned long>(o.improvement_iterations);
  }
  return search;
}

RefinementOptions refinementOptions(const PlanOptions& o, double time_limit) {
  RefinementOptions refine;
  refine.intervals = o.intervals;
  refine.coarse_intervals = o.coarse_intervals;
  refine.condition = o.condition;
  refine.linear_solver = o.linear_solver;
  refine.initial_guess = o.initial_guess;
  refine.time_limit = time_limit;
  refine.verification = o.verification;
  refine.progress = o.refinement_progress;
  return refine;
}

// Runs the tasks pushed on `threads` worker threads (those pushed to the front first); with 0
// threads, each at once on the calling thread. finish() waits for all of them.
class TaskQueue {
 public:
  explicit TaskQueue(int threads) {
    for (int k = 0; k < threads; ++k) workers_.emplace_back([this] { serve(); });
  }
  ~TaskQueue() { finish(); }
  TaskQueue(const TaskQueue&) = delete;
  TaskQueue& operator=(const TaskQueue&) = delete;

  void push(std::function<void()> task, bool front = false) {
    if (workers_.empty()) return task();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (front)
        pending_.push_front(std::move(task));
      else
        pending_.push_back(std::move(task));
    }
    wake_.notify_one();
  }

  void finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    wake_.notify_all();
    for (std::thread& worker : workers_)
      if (worker.joinable()) worker.join();
  }

 private:
  void serve() {
    for (;;) {
      std::function<void()> task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return closed_ || !pending_.empty(); });
        if (pending_.empty()) return;
        task = std::move(pending_.front());
        pending_.pop_front();
      }
      task();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> pending_;
  bool closed_ = false;
};

// The candidate's refined trajectory is an answer: verified (refined()) and, with an uncertainty
// block, held at every corner vehicle of the box and in the closed-loop robust verification.
bool keepsRefinement(const RouteCandidate& c) {
  return c.refined() && (!c.refinement->robust || c.refinement->robust->passed()) &&
         (!c.closed_loop || c.closed_loop->passed);
}

constexpr double kNoDuration = std::numeric_limits<double>::infinity();

// The candidate of the smallest duration_of (kNoDuration: not a choice), the lower index on a tie.
template <typename DurationOf>
int fastestCandidate(const std::vector<RouteCandidate>& candidates, DurationOf duration_of) {
  int best = -1;
  double best_duration = kNoDuration;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const double d = duration_of(candidates[k]);
    if (d < best_duration) {  // strict: the lower index wins a tie
      best = static_cast<int>(k);
      best_duration = d;
    }
  }
  return best;
}

// The fastest search trajectory that passed verification (of a candidate whose refinement ran,
// when `tried`); -1 when none.
int fastestVerifiedSearch(const std::vector<RouteCandidate>& candidates, bool tried) {
  return fastestCandidate(candidates, [tried](const RouteCandidate& c) {
    return c.search.status == KinodynamicStatus::kSolved && c.search_verification &&
                   c.search_verification->passed && (!tried || c.refinement)
               ? c.search.trajectory.duration()
               : kNoDuration;
  });
}

// bestCandidate, else the first solved search (its verification failed).
void choose(PlanResult& result, const PlanOptions& o, bool robust_required) {
  std::vector<RouteCandidate>& candidates = result.candidates;
  int chosen = bestCandidate(candidates);
  const bool refined = chosen >= 0 && keepsRefinement(candidates[static_cast<std::size_t>(chosen)]);
  if (chosen < 0)
    for (const RouteCandidate& c : candidates)
      if (c.search.status == KinodynamicStatus::kSolved) {
        chosen = c.index;
        break;
      }

  if (chosen < 0) {  // no search solved
    result.search = candidates.front().search;
    // Refinements verified but none robust: that is why there is no answer, not the search.
    if (robust_required)
      for (const RouteCandidate& c : candidates)
        if (!robustRejection(c).empty()) {
          result.status = PlanStatus::kVerificationFailed;
          result.message = closedLoopFailure(candidates);
          if (result.message.empty())
            result.message =
                "no refined trajectory held at every corner vehicle of the "
                "uncertainty box (docs/robust.md §4): " +
                robustRejection(c) + "; nothing was written";
          return;
        }
    result.status = PlanStatus::kNoSolution;
    result.message = noSolutionMessage(candidates.front(), o);
    std::size_t searched = 0;  // the searches that ran, in seed order
    while (searched < candidates.size() && !candidates[searched].geometric &&
           candidates[searched].skipped != kNoSearchTime)
      ++searched;
    if (searched > 1)
      result.message += "; none with seeds " + std::to_string(o.seed + 1) + "–" +
                        std::to_string(o.seed + searched - 1) + " either";
    return;
  }
  RouteCandidate& c = candidates[static_cast<std::size_t>(chosen)];
  c.chosen = true;
  result.chosen = chosen;
  // A geometric candidate ran no search: the result's is the fastest verified one (the fallback),
  // else the first search's, which found nothing (the result says so).
  const int fallback = c.geometric ? fastestVerifiedSearch(candidates, false) : chosen;
  const RouteCandidate& searched = candidates[static_cast<std::size_t>(std::max(fallback, 0))];
  result.search = searched.search;
  result.search_verification = searched.search_verification;
  if (fallback < 0)
    result.warning = "no OMPL search succeeded (" + searched.search.planner + ", seed " +
                     std::to_string(searched.seed) + ": " + searched.skipped +
                     "); the trajectory is the refinement of a visibility-graph route, not of "
                     "an OMPL one (docs/planning.md §1.3)";
  // A search not refined because its class was (a geometric route's): that class's refinement.
  const RouteCandidate& refined_for = !c.refinement && c.same_class_as >= 0
                                          ? candidates[static_cast<std::size_t>(c.same_class_as)]
                                          : c;
  result.refinement = refined_for.refinement;
  const Trajectory& kinodynamic = searched.search.trajectory;
  if (refined) {
    result.trajectory = c.refinement->trajectory;
    result.verification = c.refinement->verification;
    // verification: the figures and, under "refinement", the rounds (set by refineTrajectory)
    result.trajectory.planner = c.geometric ? c.route.planner : kinodynamic.planner;
    result.trajectory.seed = c.geometric ? o.seed : kinodynamic.seed;
    result.trajectory.planning_time = kinodynamic.planning_time;
  } else {  // a search's trajectory: `refined` needs one when the kept candidate is geometric
    result.trajectory = kinodynamic;
    result.verification = *c.search_verification;
    // The first refinement that ran and failed says why none is kept.
    for (const RouteCandidate& other : candidates)
      if (other.refinement && !other.refinement->success()) {
        const RefinementResult& failed = *other.refinement;
        result.warning = "refinement failed (" + failed.ipopt_status +
                         (failed.message.empty() ? "" : ": " + failed.message) +
                         "); keeping the kinodynamic trajectory";
        break;
      }
  }
  result.status =
      result.verification.passed ? PlanStatus::kVerified : PlanStatus::kVerificationFailed;
  if (!result.verification.passed)
    result.message = "the trajectory failed verification; nothing was written";
  // The search is nominal: with an uncertainty block only a robust refinement is an answer.
  if (robust_required && !refined) {
    result.status = PlanStatus::kVerificationFailed;
    result.message =
        "no refined trajectory held at every corner vehicle of the uncertainty box (docs/robust.md "
        "§4); the nominal search's trajectory is not robust, so nothing was written";
    const std::string closed_loop = closedLoopFailure(candidates);
    if (!closed_loop.empty()) result.message = closed_loop;
  }
}

// The candidates a search's candidate k may share a class with, in the order they are looked up:
// the geometric routes (refined from the start), then the earlier searches.
std::vector<std::size_t> classRepresentatives(std::size_t k, std::size_t searches,
                                              std::size_t candidates) {
  std::vector<std::size_t> order;
  for (std::size_t j = searches; j < candidates; ++j) order.push_back(j);
  for (std::size_t j = 0; j < k; ++j) order.push_back(j);
  return order;
}

ReportCandidate reportRow(const RouteCandidate& c) {
  ReportCandidate row;
  row.index = c.index;
  row.seed = c.seed;
  row.signature = c.signature;
  row.search_time = c.search.planning_time;
  if (c.search.status == KinodynamicStatus::kSolved)
    row.kinodynamic_duration = c.search.trajectory.duration();
  if (c.refined()) row.refined_duration = c.refinement->trajectory.duration();
  row.outcome = c.refined()
                    ? (c.geometric ? "verified (visibility-graph route, not OMPL)" : "verified")
                : c.refinement ? "refinement failed (" + c.refinement->ipopt_status + ")"
                               : c.skipped;
  row.chosen = c.chosen;
  return row;
}
}  // namespace

std::string noSolutionMessage(const RouteCandidate& first, const PlanOptions& o) {
  const KinodynamicResult& search = first.search;
  std::ostringstream m;
  // The limit that ended the search: an iteration cap when it was reached, else the time.
  if (first.search_cap > 0 && search.iterations >= first.search_cap)
    m << "no solution within the fallback search's cap of " << first.search_cap
      << " iterations (--geometric-search-iterations)";
  else if (o.max_iterations > 0 && search.iterations >= o.max_iterations)
    m << "no solution within --max-iterations " << o.max_iterations;
  else
    m << "no solution within " << o.time_limit << " s";
  m << " (" << search.planner << ", seed " << o.seed << ", " << search.iterations << " iterations";
  const GoalError& e = search.goal_error;
  if (search.approximate)
    m << "; closest approach " << fixed(e.position) << " m, " << fixed(e.theta) << " rad, "
      << fixed(e.speed) << " m/s from the goal";
  m << ")";
  return m.str();
}

int bestCandidate(const std::vector<RouteCandidate>& candidates) {
  const int refined = fastestCandidate(candidates, [](const RouteCandidate& c) {
    return keepsRefinement(c) ? c.refinement->trajectory.duration() : kNoDuration;
  });
  if (refined >= 0) return refined;
  // The kinodynamic trajectory of a candidate whose refinement ran (and failed) first, so that
  // the result reports that refinement; then of any.
  const int tried = fastestVerifiedSearch(candidates, true);
  return tried >= 0 ? tried : fastestVerifiedSearch(candidates, false);
}

ReactionConstraintKind reactionConstraintFromName(const std::string& name) {
  if (name == "exact") return ReactionConstraintKind::Exact;
  if (name == "ball") return ReactionConstraintKind::Ball;
  throw InputError::option("condition",
                           "must be 'exact' (Theorem 1) or 'ball' (Theorem 2), not '" + name + "'");
}

std::string reactionConstraintName(ReactionConstraintKind kind) {
  return kind == ReactionConstraintKind::Ball ? "ball" : "exact";
}

void validate(const PlanOptions& o) {
  if (!(std::isfinite(o.time_limit) && o.time_limit > 0))
    throw InputError::option("time_limit", "must be a positive number of seconds");
  if (o.intervals < 2) throw InputError::option("intervals", "must be at least 2");
  if (!(std::isfinite(o.refine_time_limit) && o.refine_time_limit > 0))
    throw InputError::option("refine_time_limit", "must be a positive number of seconds");
  if (o.routes < 1) throw InputError::option("routes", "must be at least 1");
  if (o.geometric_routes < 0)
    throw InputError::option("geometric_routes", "must be 0 (none) or more");
  if (o.searches_with_geometric < 1)
    throw InputError::option("searches_with_geometric", "must be at least 1");
  if (o.jobs < 0) throw InputError::option("jobs", "must be 0 (one per core) or more");
  if (o.coarse_intervals < 0 || o.coarse_intervals == 1)
    throw InputError::option("coarse_intervals", "must be 0 (no coarse start) or at least 2");
  if (o.screen_intervals < 0 || o.screen_intervals == 1)
    throw InputError::option("screen_intervals", "must be 0 (no screening) or at least 2");
  if (!(std::isfinite(o.screen_margin) && o.screen_margin >= 0))
    throw InputError::option("screen_margin", "must be a number >= 0");
  if (o.closed_loop_rounds < 0) throw InputError::option("closed_loop_rounds", "must be 0 or more");
  if (o.improvement_iterations < -1)
    throw InputError::option("improvement_iterations",
                             "must be -1 (the search's own rule) or more");
  if (!(o.verification.state_deviation_tolerance >= 0))  // NaN too
    throw InputError::option("verification.state_deviation_tolerance", "must be a number >= 0");
  canonicalPlannerName(o.planner);
}

PlanResult planTrajectory(const Map& map_in, const PlanOptions& o) {
  validate(o);
  // `--uncertainty` replaces the map's block (docs/robust.md §1); the search stays nominal.
  const Map map = o.uncertainty
                      ? withUncertainty(map_in, *o.uncertainty, InputField::option("uncertainty"))
                      : map_in;
  PlanResult result;
  result.map_name = map.name;
  result.map_file = map.source;
  const std::vector<Eigen::Vector2d> centres = obstacleCentres(map);
  // Routes are there for the refinement: without it, one search (today's --no-refine).
  GeometricRouteOptions geometric_options;
  geometric_options.routes = o.geometric_routes;
  const std::vector<GeometricRoute> geometric = o.refine && o.geometric_routes > 0
                                                    ? geometricRoutes(map, geometric_options)
                                                    : std::vector<GeometricRoute>{};
  // Beside geometric routes the searches are the fallback (and their seeds' own classes).
  const int routes = !o.refine ? 1 : geometric.empty() ? o.routes : o.searches_with_geometric;
  std::vector<RouteCandidate>& candidates = result.candidates;
  // No reallocation under the threads: the searches' candidates, then the geometric ones.
  candidates.resize(static_cast<std::size_t>(routes) + geometric.size());

  // Searches and refinements run as tasks on `threads` workers (on the calling thread when
  // one). Every candidate's slot is its own; `turn` guards the rest, and the progress calls.
  const int threads =
      std::min(static_cast<int>(candidates.size()), o.jobs > 0 ? o.jobs : hardwareThreads());
  std::mutex turn;
  std::condition_variable searched;
  std::vector<char> search_done(candidates.size(), 0);
  std::optional<Clock::time_point> refinement_start;  // of the first refinement
  // The searches' clock: from the first one's start; the reruns without the fallback cap (below)
  // continue it from where the first searches ended, not counting the refinements between.
  Clock::time_point search_start = Clock::now();
  Clock::time_point searches_end = search_start;
  auto inTurn = [&](auto callback) {
    using Callback = decltype(callback);
    return callback && threads > 1 ? Callback([&turn, callback](const auto&... arguments) {
      std::lock_guard<std::mutex> lock(turn);
      callback(arguments...);
    })
                                   : callback;
  };

  auto search = [&](RouteCandidate& candidate) {
    const double left = o.time_limit - secondsSince(search_start);  // the searches' budget
    if (!(left > 0)) {
      candidate.search.planner = canonicalPlannerName(o.planner);
      candidate.search.stopped_by_time_limit = true;
      candidate.skipped = kNoSearchTime;
      return;
    }
    KinodynamicOptions options = searchOptions(o, candidate.seed, left);
    if (candidate.search_cap > 0 &&
        (options.max_iterations == 0 || candidate.search_cap < options.max_iterations))
      options.max_iterations = candidate.search_cap;
    else
      candidate.search_cap = 0;  // --max-iterations is the tighter cap
    options.progress = inTurn(options.progress);
    candidate.search = planKinodynamic(map, options);
    if (candidate.search.status != KinodynamicStatus::kSolved) {
      candidate.skipped = candidate.search_cap > 0 && !candidate.search.stopped_by_time_limit
                              ? "no solution within the fallback search's " +
                                    std::to_string(candidate.search_cap) + " iterations"
                              : "no solution";
      return;
    }
    Trajectory& route = candidate.search.trajectory;
    candidate.search_verification = verifyTrajectory(map, route, o.verification);
    route.verification = candidate.search_verification->toJson();
    candidate.signature = homotopySignature(routeToGoal(route, map), centres);
    if (!candidate.search_verification->passed)
      candidate.skipped = "the search's trajectory failed verification";
    else if (!o.refine)
      candidate.skipped = "--no-refine";
  };

  auto refine = [&](RouteCandidate& candidate) {
    double left;  // s of the refinements' budget, which starts with the first refinement
    {
      std::lock_guard<std::mutex> lock(turn);
      if (!refinement_start) refinement_start = Clock::now();
      left = o.refine_time_limit - secondsSince(*refinement_start);
      if (left > 0 && o.refinement_started) o.refinement_started();
    }
    if (!(left > 0)) {
      candidate.skipped = "the refinement time limit was used up";
      return;
    }
    RefinementOptions options = refinementOptions(o, left);
    options.progress = inTurn(options.progress);
    candidate.refinement = refineTrajectory(
        map, candidate.geometric ? candidate.route : candidate.search.trajectory, options);
    // With an uncertainty block: the closed-loop check, and re-refinements with raised margins.
    refineUntilClosedLoopHolds(map, o, candidate, [&](const Map& tightened) {
      RefinementOptions again =
          refinementOptions(o, o.refine_time_limit - secondsSince(*refinement_start));
      again.progress = options.progress;
      if (!(again.time_limit > 0)) {
        RefinementResult none;
        none.message = "the refinement time limit was used up";
        return none;
      }
      return refineTrajectory(
          tightened, candidate.geometric ? candidate.route : candidate.search.trajectory, again);
    });
  };

  // Screening (§1.4): one coarse solve, no mesh rounds, its T whether or not it verifies.
  const bool screening = o.refine && o.screen_intervals >= 2 && geometric.size() >= 2;
  auto screen = [&](RouteCandidate& candidate) {
    double left;  // of the same budget as the refinements
    {
      std::lock_guard<std::mutex> lock(turn);
      if (!refinement_start) refinement_start = Clock::now();
      left = o.refine_time_limit - secondsSince(*refinement_start);
    }
    if (!(left > 0)) {
      candidate.skipped = "the refinement time limit was used up";
      return;
    }
    RefinementOptions options = refinementOptions(o, left);
    options.intervals = o.screen_intervals;
    options.max_mesh_rounds = 0;
    options.progress = nullptr;
    const RefinementResult coarse = refineTrajectory(
        map, candidate.geometric ? candidate.route : candidate.search.trajectory, options);
    candidate.screened = true;
    if (!coarse.rounds.empty() && coarse.rounds.front().status == SolveStatus::kConverged)
      candidate.screen_duration = coarse.rounds.front().duration;
  };
  auto firstPass = [&](RouteCandidate& candidate) {
    if (screening)
      screen(candidate);
    else
      refine(candidate);
  };

  TaskQueue tasks(threads > 1 ? threads : 0);
  std::exception_ptr failure;  // of a task on a worker (a bug, or bad input): rethrown here
  auto guarded = [&](auto task) {
    return [&failure, &turn, &searched, task] {
      try {
        task();
      } catch (...) {
        {
          std::lock_guard<std::mutex> lock(turn);
          if (!failure) failure = std::current_exception();
        }
        searched.notify_all();
      }
    };
  };
  const std::size_t searches = static_cast<std::size_t>(routes);
  for (std::size_t k = 0; k < searches; ++k) {
    RouteCandidate& candidate = candidates[k];
    candidate.index = static_cast<int>(k);
    candidate.seed = o.seed + k;
    if (!geometric.empty()) candidate.search_cap = o.geometric_search_iterations;
    tasks.push(guarded([&, k] {
      search(candidates[k]);
      {
        std::lock_guard<std::mutex> lock(turn);
        search_done[k] = 1;
        searches_end = std::max(searches_end, Clock::now());
      }
      searched.notify_all();
    }));
  }
  // The geometric routes are refined as the searches run (each is its own class).
  for (std::size_t j = 0; j < geometric.size(); ++j) {
    RouteCandidate& candidate = candidates[searches + j];
    candidate.index = static_cast<int>(searches + j);
    candidate.geometric = true;
    candidate.search.planner = canonicalPlannerName(o.planner);
    candidate.signature = geometric[j].signature;
    candidate.route = geometricRouteTrajectory(map, geometric[j]);
    tasks.push(guarded([&firstPass, &candidate] { firstPass(candidate); }));
  }
  // A verified search's class: the first candidate of the same signature among the geometric
  // routes and the earlier searches (then it is not refined again).
  auto assignClass = [&](RouteCandidate& candidate, std::size_t k) {
    for (std::size_t other_index : classRepresentatives(k, searches, candidates.size())) {
      const RouteCandidate& other = candidates[other_index];
      if ((other.geometric || (other.search_verification && other.search_verification->passed)) &&
          other.signature == candidate.signature) {
        candidate.same_class_as = static_cast<int>(other_index);
        candidate.skipped =
            "same homotopy class as candidate " + std::to_string(candidate.same_class_as);
        return;
      }
    }
  };
  // In seed order, as each search is done: the first verified candidate of each homotopy class
  // not already among the geometric routes is refined (ahead of the searches still queued).
  for (std::size_t k = 0; k < searches; ++k) {
    {
      std::unique_lock<std::mutex> lock(turn);
      searched.wait(lock, [&] { return search_done[k] != 0 || failure; });
      if (failure) break;
    }
    RouteCandidate& candidate = candidates[k];
    if (!candidate.skipped.empty()) continue;
    assignClass(candidate, k);
    if (candidate.same_class_as < 0)
      tasks.push(guarded([&firstPass, &candidate] { firstPass(candidate); }), /*front=*/true);
  }
  tasks.finish();
  if (failure) std::rethrow_exception(failure);
  if (screening) {
    // Refined: the screened candidates within the margin of the least coarse T, the shortest
    // first; the other screened ones only when none of those is kept.
    double least = kNoDuration;
    for (const RouteCandidate& c : candidates)
      if (c.screen_duration) least = std::min(least, *c.screen_duration);
    std::vector<RouteCandidate*> close, far;
    for (RouteCandidate& c : candidates)
      if (c.screened)
        (c.screen_duration && *c.screen_duration <= (1 + o.screen_margin) * least ? close : far)
            .push_back(&c);
    auto refineAll = [&](std::vector<RouteCandidate*> group) {
      std::stable_sort(group.begin(), group.end(),
                       [](const RouteCandidate* a, const RouteCandidate* b) {
                         return a->screen_duration.value_or(kNoDuration) <
                                b->screen_duration.value_or(kNoDuration);
                       });
      TaskQueue phase(threads > 1 ? threads : 0);
      for (RouteCandidate* c : group) phase.push(guarded([&refine, c] { refine(*c); }));
      phase.finish();
      if (failure) std::rethrow_exception(failure);
    };
    refineAll(close);
    if (std::none_of(candidates.begin(), candidates.end(), keepsRefinement))
      refineAll(far);
    else
      for (RouteCandidate* c : far)
        c->skipped =
            c->screen_duration
                ? "screened out: T " + fixed(*c->screen_duration) +
                      " s at K = " + std::to_string(o.screen_intervals) + ", above " +
                      fixed((1 + o.screen_margin) * least) + " s"
                : "screened out: the coarse solve at K = " + std::to_string(o.screen_intervals) +
                      " failed";
  }
  // No geometric refinement kept: a search cut by the fallback cap runs again with the full
  // budget, on this thread, in seed order (a decision on the results alone: deterministic).
  const bool geometric_kept = std::any_of(candidates.begin() + static_cast<long>(searches),
                                          candidates.end(), keepsRefinement);
  if (!geometric_kept) search_start = Clock::now() - (searches_end - search_start);
  for (std::size_t k = 0; k < searches && !geometric_kept; ++k) {
    RouteCandidate& candidate = candidates[k];
    if (candidate.search_cap == 0 || candidate.search.status == KinodynamicStatus::kSolved ||
        candidate.search.stopped_by_time_limit)
      continue;
    if (!(o.time_limit - secondsSince(search_start) > 0)) {  // the capped search's result stands
      candidate.skipped += "; no search time left to run it again without the cap";
      continue;
    }
    candidate.search_cap = 0;
    candidate.skipped.clear();
    search(candidate);
    if (!candidate.skipped.empty()) continue;
    assignClass(candidate, k);
    if (candidate.same_class_as < 0) refine(candidate);
  }
  choose(result, o, !map.uncertainty.empty());
  addFeedback(map, o, result);  // the gains of a refined trajectory, its closed-loop check
  return result;
}

ReportOptions planReportOptions(const PlanResult& result) {
  ReportOptions report;
  if (result.closed_loop) report.closed_loop = &*result.closed_loop;  // the band, the tracking
  if (result.candidates.size() > 1)
    for (const RouteCandidate& c : result.candidates) report.candidates.push_back(reportRow(c));
  return report;
}

void checkPlanOutputs(const PlanOutputs& outputs) {
  checkOutputPath(outputs.trajectory_file, InputField::option("trajectory_file"));
  checkOutputPath(outputs.report_file, InputField::option("report_file"));
}

bool writePlanOutputs(const Map& map, const PlanResult& result, const PlanOutputs& outputs) {
  if (result.status != PlanStatus::kVerified) return false;
  if (!outputs.trajectory_file.empty())
    writeTrajectoryFile(outputs.trajectory_file, result.trajectory);
  if (!outputs.report_file.empty())
    writeReport(outputs.report_file, map, result.trajectory, result.verification,
                planReportOptions(result));
  return true;
}

}  // namespace omniplan
