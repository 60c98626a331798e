#pragma once
// planTrajectory's candidate scheduler (docs/planning.md §1.2–§1.4). The steps, in order:
// search (every OMPL candidate queued, the geometric routes' first pass beside them), refine
// each verified search of a new homotopy class as its search ends, refine the screened
// candidates, and run again the searches a fallback cap cut short. Each candidate has its own
// slot; decisions use the results alone, so a fixed seed gives the same result whatever `jobs`.
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

#include "omniplan/planner/geometric_routes.hpp"
#include "omniplan/planner/plan.hpp"

namespace omniplan {

class CandidateScheduler {
 public:
  // The candidates are laid out in `candidates` (the searches', then one per geometric route).
  CandidateScheduler(const Map& map, const PlanOptions& options,
                     const std::vector<GeometricRoute>& geometric,
                     std::vector<RouteCandidate>& candidates);
  // Runs every step; the candidates hold the outcomes. Rethrows a task's exception.
  void run();

 private:
  using Clock = std::chrono::steady_clock;

  void searchAndRefine();      // the searches, the first passes, the verified searches' classes
  void refineScreened();       // screening's second pass (§1.4)
  void rerunCappedSearches();  // without the fallback cap, when no geometric route is kept (§1.3)
  void refineBesideFailedRoutes();  // a search of a failed geometric route's class (§1.3)

  void search(RouteCandidate& candidate);
  void refine(RouteCandidate& candidate);
  void screen(RouteCandidate& candidate);
  void firstPass(RouteCandidate& candidate) { screening_ ? screen(candidate) : refine(candidate); }
  // A verified search's class: the first candidate of the same signature among the geometric
  // routes and the earlier searches (then it is not refined again).
  void assignClass(RouteCandidate& candidate, std::size_t k);

  // The searches' guide: the first geometric route's (a grid route's), else none.
  const std::vector<Eigen::Vector2d>& guide() const {
    static const std::vector<Eigen::Vector2d> none;
    return geometric_.empty() ? none : geometric_.front().guide;
  }
  // s left of the refinements' budget, which starts with the first refinement or screening;
  // announces a refinement that has time through PlanOptions::refinement_started.
  double refinementTimeLeft(bool announce);
  // The refinement's start: a geometric candidate's route, else its search's trajectory.
  static const Trajectory& routeOf(const RouteCandidate& candidate) {
    return candidate.geometric ? candidate.route : candidate.search.trajectory;
  }
  // `task`, catching its exception into failure_ (and waking the waiting thread).
  std::function<void()> guarded(std::function<void()> task);
  void rethrowFailure();
  // `callback`, called under turn_ when the tasks run on several threads.
  template <typename Callback>
  Callback inTurn(Callback callback) {
    if (!callback || threads_ <= 1) return callback;
    return Callback([this, callback](const auto&... arguments) {
      std::lock_guard<std::mutex> lock(turn_);
      callback(arguments...);
    });
  }

  const Map& map_;
  const PlanOptions& o_;
  const std::vector<GeometricRoute>& geometric_;
  std::vector<RouteCandidate>& candidates_;
  std::vector<Eigen::Vector2d> centres_;  // of the obstacles, for the homotopy signatures
  std::size_t searches_ = 0;              // the OMPL candidates, first in candidates_
  int threads_ = 1;
  bool screening_ = false;
  // turn_ guards every shared field below and the progress calls.
  std::mutex turn_;
  std::condition_variable searched_;
  std::vector<char> search_done_;
  std::exception_ptr failure_;  // of a task on a worker (a bug, or bad input)
  std::optional<Clock::time_point> refinement_start_;  // of the first refinement
  // The searches' clock: from the first one's start; the reruns without the fallback cap
  // continue it from where the first searches ended, not counting the refinements between.
  Clock::time_point search_start_;
  Clock::time_point searches_end_;
};

}  // namespace omniplan
