// planTrajectory's candidate scheduler (plan_scheduler.hpp).
#include "plan_scheduler.hpp"

#include <algorithm>
#include <thread>

#include "omniplan/planner/homotopy.hpp"
#include "plan_feedback.hpp"
#include "plan_internal.hpp"
#include "task_queue.hpp"

namespace omniplan {
namespace {

using Clock = std::chrono::steady_clock;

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
  refine.nodes_from_route = o.nodes_from_route;
  refine.coarse_intervals = o.coarse_intervals;
  refine.condition = o.condition;
  refine.linear_solver = o.linear_solver;
  refine.initial_guess = o.initial_guess;
  refine.time_limit = time_limit;
  refine.verification = o.verification;
  refine.progress = o.refinement_progress;
  return refine;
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

}  // namespace

CandidateScheduler::CandidateScheduler(const Map& map, const PlanOptions& options,
                                       const std::vector<GeometricRoute>& geometric,
                                       std::vector<RouteCandidate>& candidates)
    : map_(map), o_(options), geometric_(geometric), candidates_(candidates) {
  centres_ = obstacleCentres(map_);
  // Routes are there for the refinement: without it, one search (today's --no-refine). Beside
  // geometric routes the searches are the fallback (and their seeds' own classes).
  searches_ = static_cast<std::size_t>(!o_.refine           ? 1
                                       : geometric_.empty() ? o_.routes
                                                            : o_.searches_with_geometric);
  // No reallocation under the threads: the searches' candidates, then the geometric ones.
  candidates_.resize(searches_ + geometric_.size());
  threads_ =
      std::min(static_cast<int>(candidates_.size()), o_.jobs > 0 ? o_.jobs : hardwareThreads());
  screening_ = o_.refine && o_.screen_intervals >= 2 && geometric_.size() >= 2;
  search_done_.assign(candidates_.size(), 0);
}

void CandidateScheduler::run() {
  search_start_ = Clock::now();
  searches_end_ = search_start_;
  searchAndRefine();
  if (screening_) refineScreened();
  rerunCappedSearches();
  refineBesideFailedRoutes();
}

std::function<void()> CandidateScheduler::guarded(std::function<void()> task) {
  return [this, task = std::move(task)] {
    try {
      task();
    } catch (...) {
      {
        std::lock_guard<std::mutex> lock(turn_);
        if (!failure_) failure_ = std::current_exception();
      }
      searched_.notify_all();
    }
  };
}

void CandidateScheduler::rethrowFailure() {
  if (failure_) std::rethrow_exception(failure_);
}

void CandidateScheduler::searchAndRefine() {
  TaskQueue tasks(threads_ > 1 ? threads_ : 0);
  for (std::size_t k = 0; k < searches_; ++k) {
    RouteCandidate& candidate = candidates_[k];
    candidate.index = static_cast<int>(k);
    candidate.seed = o_.seed + k;
    // A guided search is no fallback: it has the whole budget (docs/grids.md §7).
    if (!geometric_.empty() && guide().empty())
      candidate.search_cap = o_.geometric_search_iterations;
    tasks.push(guarded([this, k] {
      search(candidates_[k]);
      {
        std::lock_guard<std::mutex> lock(turn_);
        search_done_[k] = 1;
        searches_end_ = std::max(searches_end_, Clock::now());
      }
      searched_.notify_all();
    }));
  }
  // The geometric routes are refined as the searches run (each is its own class).
  for (std::size_t j = 0; j < geometric_.size(); ++j) {
    RouteCandidate& candidate = candidates_[searches_ + j];
    candidate.index = static_cast<int>(searches_ + j);
    candidate.geometric = true;
    candidate.search.planner = canonicalPlannerName(o_.planner);
    candidate.signature = geometric_[j].signature;
    candidate.route = geometricRouteTrajectory(map_, geometric_[j]);
    tasks.push(guarded([this, &candidate] { firstPass(candidate); }));
  }
  // In seed order, as each search is done: the first verified candidate of each homotopy class
  // not already among the geometric routes is refined (ahead of the searches still queued).
  for (std::size_t k = 0; k < searches_; ++k) {
    {
      std::unique_lock<std::mutex> lock(turn_);
      searched_.wait(lock, [&] { return search_done_[k] != 0 || failure_; });
      if (failure_) break;
    }
    RouteCandidate& candidate = candidates_[k];
    if (!candidate.skipped.empty()) continue;
    assignClass(candidate, k);
    if (candidate.same_class_as < 0)
      tasks.push(guarded([this, &candidate] { firstPass(candidate); }), /*front=*/true);
  }
  tasks.finish();
  rethrowFailure();
}

void CandidateScheduler::search(RouteCandidate& candidate) {
  const double left = o_.time_limit - secondsSince(search_start_);  // the searches' budget
  if (!(left > 0)) {
    candidate.search.planner = canonicalPlannerName(o_.planner);
    candidate.search.stopped_by_time_limit = true;
    candidate.skipped = kNoSearchTime;
    return;
  }
  KinodynamicOptions options = searchOptions(o_, candidate.seed, left);
  if (candidate.search_cap > 0 &&
      (options.max_iterations == 0 || candidate.search_cap < options.max_iterations))
    options.max_iterations = candidate.search_cap;
  else
    candidate.search_cap = 0;  // --max-iterations is the tighter cap
  options.progress = inTurn(options.progress);
  options.guide = guide();
  candidate.search = planKinodynamic(map_, options);
  if (candidate.search.status != KinodynamicStatus::kSolved) {
    candidate.skipped = candidate.search_cap > 0 && !candidate.search.stopped_by_time_limit
                            ? "no solution within the fallback search's " +
                                  std::to_string(candidate.search_cap) + " iterations"
                            : "no solution";
    return;
  }
  Trajectory& route = candidate.search.trajectory;
  candidate.search_verification = verifyTrajectory(map_, route, o_.verification);
  route.verification = candidate.search_verification->toJson();
  candidate.signature = homotopySignature(routeToGoal(route, map_), centres_);
  if (!candidate.search_verification->passed)
    candidate.skipped = "the search's trajectory failed verification";
  else if (!o_.refine)
    candidate.skipped = "--no-refine";
}

double CandidateScheduler::refinementTimeLeft(bool announce) {
  std::lock_guard<std::mutex> lock(turn_);
  if (!refinement_start_) refinement_start_ = Clock::now();
  const double left = o_.refine_time_limit - secondsSince(*refinement_start_);
  if (announce && left > 0 && o_.refinement_started) o_.refinement_started();
  return left;
}

void CandidateScheduler::refine(RouteCandidate& candidate) {
  const double left = refinementTimeLeft(/*announce=*/true);
  if (!(left > 0)) {
    candidate.skipped = "the refinement time limit was used up";
    return;
  }
  RefinementOptions options = refinementOptions(o_, left);
  options.progress = inTurn(options.progress);
  candidate.refinement = refineTrajectory(map_, routeOf(candidate), options);
  // With an uncertainty block: the closed-loop check, and re-refinements with raised margins.
  refineUntilClosedLoopHolds(map_, o_, candidate, [&](const Map& tightened) {
    RefinementOptions again =
        refinementOptions(o_, o_.refine_time_limit - secondsSince(*refinement_start_));
    again.progress = options.progress;
    if (!(again.time_limit > 0)) {
      RefinementResult none;
      none.message = "the refinement time limit was used up";
      return none;
    }
    return refineTrajectory(tightened, routeOf(candidate), again);
  });
}

// Screening (§1.4): one coarse solve, no mesh rounds, its T whether or not it verifies.
void CandidateScheduler::screen(RouteCandidate& candidate) {
  const double left = refinementTimeLeft(/*announce=*/false);  // the refinements' budget
  if (!(left > 0)) {
    candidate.skipped = "the refinement time limit was used up";
    return;
  }
  RefinementOptions options = refinementOptions(o_, left);
  options.intervals = o_.screen_intervals;
  options.max_mesh_rounds = 0;
  options.progress = nullptr;
  const RefinementResult coarse = refineTrajectory(map_, routeOf(candidate), options);
  candidate.screened = true;
  if (!coarse.rounds.empty() && coarse.rounds.front().status == SolveStatus::kConverged)
    candidate.screen_duration = coarse.rounds.front().duration;
}

void CandidateScheduler::assignClass(RouteCandidate& candidate, std::size_t k) {
  for (std::size_t other_index : classRepresentatives(k, searches_, candidates_.size())) {
    const RouteCandidate& other = candidates_[other_index];
    if ((other.geometric || (other.search_verification && other.search_verification->passed)) &&
        other.signature == candidate.signature) {
      candidate.same_class_as = static_cast<int>(other_index);
      candidate.skipped =
          "same homotopy class as candidate " + std::to_string(candidate.same_class_as);
      return;
    }
  }
}

// Refined: the screened candidates within the margin of the least coarse T, the shortest first;
// the other screened ones only when none of those is kept.
void CandidateScheduler::refineScreened() {
  double least = kNoDuration;
  for (const RouteCandidate& c : candidates_)
    if (c.screen_duration) least = std::min(least, *c.screen_duration);
  std::vector<RouteCandidate*> close, far;
  for (RouteCandidate& c : candidates_)
    if (c.screened)
      (c.screen_duration && *c.screen_duration <= (1 + o_.screen_margin) * least ? close : far)
          .push_back(&c);
  auto refineAll = [&](std::vector<RouteCandidate*> group) {
    std::stable_sort(group.begin(), group.end(),
                     [](const RouteCandidate* a, const RouteCandidate* b) {
                       return a->screen_duration.value_or(kNoDuration) <
                              b->screen_duration.value_or(kNoDuration);
                     });
    TaskQueue phase(threads_ > 1 ? threads_ : 0);
    for (RouteCandidate* c : group) phase.push(guarded([this, c] { refine(*c); }));
    phase.finish();
    rethrowFailure();
  };
  refineAll(close);
  if (std::none_of(candidates_.begin(), candidates_.end(), keepsRefinement)) return refineAll(far);
  for (RouteCandidate* c : far)
    c->skipped = c->screen_duration ? "screened out: T " + fixed(*c->screen_duration) +
                                          " s at K = " + std::to_string(o_.screen_intervals) +
                                          ", above " + fixed((1 + o_.screen_margin) * least) + " s"
                                    : "screened out: the coarse solve at K = " +
                                          std::to_string(o_.screen_intervals) + " failed";
}

// No geometric refinement kept: a search cut by the fallback cap runs again with the full
// budget, on this thread, in seed order (a decision on the results alone: deterministic).
void CandidateScheduler::rerunCappedSearches() {
  const bool geometric_kept = std::any_of(candidates_.begin() + static_cast<long>(searches_),
                                          candidates_.end(), keepsRefinement);
  if (geometric_kept) return;
  search_start_ = Clock::now() - (searches_end_ - search_start_);
  for (std::size_t k = 0; k < searches_; ++k) {
    RouteCandidate& candidate = candidates_[k];
    if (candidate.search_cap == 0 || candidate.search.status == KinodynamicStatus::kSolved ||
        candidate.search.stopped_by_time_limit)
      continue;
    if (!(o_.time_limit - secondsSince(search_start_) > 0)) {  // the capped result stands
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
}

// No refinement kept: a verified search skipped as the class of a geometric route whose
// refinement failed is refined from its own trajectory, in seed order, on this thread.
void CandidateScheduler::refineBesideFailedRoutes() {
  if (std::any_of(candidates_.begin(), candidates_.end(), keepsRefinement)) return;
  for (std::size_t k = 0; k < searches_; ++k) {
    RouteCandidate& candidate = candidates_[k];
    if (candidate.same_class_as < static_cast<int>(searches_) || candidate.refinement) continue;
    const RouteCandidate& route = candidates_[static_cast<std::size_t>(candidate.same_class_as)];
    if (!route.geometric || route.refined()) continue;
    candidate.skipped.clear();
    refine(candidate);
    if (keepsRefinement(candidate)) return;
  }
}

}  // namespace omniplan
