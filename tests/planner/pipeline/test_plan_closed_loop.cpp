// plan's closed-loop hook (docs/feedback.md §5): a refinement that fails the closed-loop robust
// verification is no answer, whatever its duration; one that passes it is.
#include <catch2/catch.hpp>
#include <vector>

#include "omniplan/planner/plan.hpp"

using namespace omniplan;

namespace {

RouteCandidate refinedCandidate(int index, double duration) {
  RouteCandidate c;
  c.index = index;
  c.search.status = KinodynamicStatus::kSolved;
  c.search.trajectory.t = {0, 2 * duration};
  c.search_verification.emplace();
  c.search_verification->passed = true;
  c.refinement.emplace();
  c.refinement->success = true;
  c.refinement->verification.passed = true;
  c.refinement->trajectory.t = {0, duration};
  return c;
}

ClosedLoopReport closedLoop(bool passed) {
  ClosedLoopReport r;
  r.passed = passed;
  r.runs.resize(3);
  r.failed = passed ? 0 : 1;
  return r;
}

}  // namespace

TEST_CASE("plan: a refinement that fails the closed loop is not kept", "[pipeline][closed_loop]") {
  std::vector<RouteCandidate> candidates = {refinedCandidate(0, 5.0), refinedCandidate(1, 3.0)};
  REQUIRE(bestCandidate(candidates) == 1);
  candidates[1].closed_loop = closedLoop(false);  // the fastest fails in closed loop
  CHECK(bestCandidate(candidates) == 0);
  candidates[0].closed_loop = closedLoop(true);
  CHECK(bestCandidate(candidates) == 0);
  candidates[1].closed_loop = closedLoop(true);  // both pass: the fastest again
  CHECK(bestCandidate(candidates) == 1);
  // None passes: no refinement is kept; what is left is the fastest search trajectory (2 × 3 s),
  // which plan refuses under an uncertainty block as for the open-loop corners.
  candidates[0].closed_loop = closedLoop(false);
  candidates[1].closed_loop = closedLoop(false);
  candidates[0].search.trajectory.t = {0, 7.0};
  CHECK(bestCandidate(candidates) == 1);
  candidates[1].search.trajectory.t = {0, 8.0};
  CHECK(bestCandidate(candidates) == 0);  // a search trajectory, not a refinement: by duration
}
