// The choice among plan's candidates (docs/planning.md §1.2): which trajectory is the answer,
// and the result's status, message and warning. Decided on the results alone.
#include <algorithm>
#include <sstream>

#include "plan_feedback.hpp"
#include "plan_internal.hpp"

namespace omniplan {
namespace {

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

// No search solved: why there is no answer. Refinements that verified but were not robust say
// so; otherwise the first search's limit, and how many seeds found nothing.
void explainNoAnswer(PlanResult& result, const PlanOptions& o, bool robust_required) {
  const std::vector<RouteCandidate>& candidates = result.candidates;
  result.search = candidates.front().search;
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
}

// The result's search: a geometric candidate ran none, so the fastest verified search (the
// fallback), else the first search's, which found nothing (the warning says so).
const RouteCandidate& resultSearch(PlanResult& result, const RouteCandidate& chosen) {
  const std::vector<RouteCandidate>& candidates = result.candidates;
  const int fallback = chosen.geometric ? fastestVerifiedSearch(candidates, false) : chosen.index;
  const RouteCandidate& searched = candidates[static_cast<std::size_t>(std::max(fallback, 0))];
  result.search = searched.search;
  result.search_verification = searched.search_verification;
  if (fallback < 0)
    result.warning = "no OMPL search succeeded (" + searched.search.planner + ", seed " +
                     std::to_string(searched.seed) + ": " + searched.skipped +
                     "); the trajectory is the refinement of a " + chosen.route.planner +
                     " route, not of an OMPL one (docs/planning.md §1.3)";
  return searched;
}

// The chosen candidate's trajectory (its refinement's when `refined`, else its search's) and
// verification into the result.
void takeTrajectory(PlanResult& result, const PlanOptions& o, const RouteCandidate& c,
                    const Trajectory& kinodynamic, bool refined) {
  if (refined) {
    result.trajectory = c.refinement->trajectory;
    result.verification = c.refinement->verification;
    // verification: the figures and, under "refinement", the rounds (set by refineTrajectory)
    result.trajectory.planner = c.geometric ? c.route.planner : kinodynamic.planner;
    result.trajectory.seed = c.geometric ? o.seed : kinodynamic.seed;
    result.trajectory.planning_time = kinodynamic.planning_time;
    return;
  }
  // A search's trajectory: `refined` needs one when the kept candidate is geometric.
  result.trajectory = kinodynamic;
  result.verification = *c.search_verification;
  // The first refinement that ran and failed says why none is kept.
  for (const RouteCandidate& other : result.candidates)
    if (other.refinement && !other.refinement->success()) {
      const RefinementResult& failed = *other.refinement;
      result.warning = "refinement failed (" + failed.ipopt_status +
                       (failed.message.empty() ? "" : ": " + failed.message) +
                       "); keeping the kinodynamic trajectory";
      break;
    }
}

}  // namespace

bool keepsRefinement(const RouteCandidate& c) {
  return c.refined() && (!c.refinement->robust || c.refinement->robust->passed()) &&
         (!c.closed_loop || c.closed_loop->passed);
}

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
  if (chosen < 0) return explainNoAnswer(result, o, robust_required);

  RouteCandidate& c = candidates[static_cast<std::size_t>(chosen)];
  c.chosen = true;
  result.chosen = chosen;
  const RouteCandidate& searched = resultSearch(result, c);
  // A search not refined because its class was (a geometric route's): that class's refinement.
  const RouteCandidate& refined_for = !c.refinement && c.same_class_as >= 0
                                          ? candidates[static_cast<std::size_t>(c.same_class_as)]
                                          : c;
  result.refinement = refined_for.refinement;
  takeTrajectory(result, o, c, searched.search.trajectory, refined);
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

}  // namespace omniplan
