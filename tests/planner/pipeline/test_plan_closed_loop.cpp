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
  c.refinement->status = RefinementStatus::kVerified;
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

namespace {

// A failed closed-loop report whose worst runs have these margins [N].
ClosedLoopReport shortfall(double reaction, double friction, double ratio = 0) {
  ClosedLoopReport r = closedLoop(false);
  r.runs[0].min_reaction_margin = 0.5;
  r.runs[1].min_reaction_margin = reaction;  // the worst reaction and friction in different runs
  r.runs[2].min_reaction_margin = 0.2;
  r.runs[2].min_friction_margin = friction;
  r.runs[0].max_friction_ratio = ratio;  // the largest |F|/N need not be the smallest margin's
  return r;
}

}  // namespace

TEST_CASE("plan: the re-tightening's margins grow from the closed-loop shortfall",
          "[pipeline][closed_loop]") {
  const double tol = 0.01, ctol = 0.001;
  const ClosedLoopRetightening none;
  // Reactions 1.2 N short, no μ: δ_N = 1.5 × 1.2 + 0.1, δ_μ stays 0.
  auto next = nextRetightening(shortfall(-1.2, 1.0), none, std::nullopt, tol, ctol);
  REQUIRE(next);
  CHECK(next->reaction_margin_raise == Approx(1.9));
  CHECK(next->friction_lowering == 0);
  // The next round adds to the previous margins.
  auto again = nextRetightening(shortfall(-0.2, 1.0), *next, std::nullopt, tol, ctol);
  REQUIRE(again);
  CHECK(again->reaction_margin_raise == Approx(1.9 + 0.3 + 0.1));
  // Friction short with μ = 1, a run needing |F|/N = 1.2: δ_μ = 1.5 × 0.2 + 0.02; the reactions
  // hold, δ_N stays.
  next = nextRetightening(shortfall(0.3, -2.0, 1.2), none, 1.0, tol, ctol);
  REQUIRE(next);
  CHECK(next->reaction_margin_raise == 0);
  CHECK(next->friction_lowering == Approx(0.32));
  // δ_μ never exceeds half of μ.
  next = nextRetightening(shortfall(0.3, -20.0, 3.0), none, 0.8, tol, ctol);
  REQUIRE(next);
  CHECK(next->friction_lowering == Approx(0.4));
  // With δ_μ at that cap, the friction shortfall raises the load instead: δ_N += 1.5 × 2 N / μ
  // + 0.1 (μ = 0.8), δ_μ stays at the cap.
  again = nextRetightening(shortfall(0.3, -2.0, 1.2), *next, 0.8, tol, ctol);
  REQUIRE(again);
  CHECK(again->reaction_margin_raise == Approx(1.5 * 2.0 / 0.8 + 0.1));
  CHECK(again->friction_lowering == Approx(0.4));
  // Within the tolerance neither is short: the run failed on tracking or the goal, no round.
  CHECK_FALSE(nextRetightening(shortfall(-0.005, -0.005), none, 1.0, tol, ctol));
  // A friction shortfall without μ in the map is no friction check (the margin is +∞ then).
  CHECK_FALSE(nextRetightening(shortfall(0.3, -2.0), none, std::nullopt, tol, ctol));
  // A run 4 mm into an obstacle: δ_c = 1.5 × 4 mm + 1 mm, the other margins stay; the next round
  // adds; δ_c never exceeds 5 cm; within the tolerance no round.
  ClosedLoopReport into = shortfall(0.3, 1.0);
  into.runs[1].min_clearance = -0.004;
  next = nextRetightening(into, none, 1.0, tol, ctol);
  REQUIRE(next);
  CHECK(next->clearance_raise == Approx(0.007));
  CHECK(next->reaction_margin_raise == 0);
  CHECK(next->friction_lowering == 0);
  again = nextRetightening(into, *next, 1.0, tol, ctol);
  REQUIRE(again);
  CHECK(again->clearance_raise == Approx(0.014));
  into.runs[1].min_clearance = -0.1;
  CHECK(nextRetightening(into, none, 1.0, tol, ctol)->clearance_raise == Approx(0.05));
  into.runs[1].min_clearance = -0.0005;
  CHECK_FALSE(nextRetightening(into, none, 1.0, tol, ctol));
}
