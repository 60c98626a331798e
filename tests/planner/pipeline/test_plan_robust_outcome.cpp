// plan's outcome under an uncertainty block when refinements were verified but none held in the
// robust checks (docs/feedback.md §5): exit 4 with the closed-loop line, not "no solution", and
// each candidate's `failure` says why it was not kept.
#include <catch2/catch.hpp>
#include <string>

#include "omniplan/core/map_io.hpp"
#include "omniplan/planner/plan.hpp"
#include "omniplan/planner/plan_summary.hpp"
#include "test_support/run_cli.hpp"

using namespace omniplan;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

const char* const kRobustPost = "/pipeline/tiny_post_robust.json";

// No search solves (one iteration), one visibility-graph route, no re-tightening: its refinement
// verifies, holds at the corners open loop and fails the closed loop on friction.
PlanOptions closedLoopFailing() {
  PlanOptions o;
  o.seed = 1;
  o.intervals = 30;
  o.max_iterations = 1;
  o.geometric_routes = 1;
  o.closed_loop_rounds = 0;
  return o;
}

const std::string kClosedLoopLine =
    "the refined trajectory failed the closed-loop robust verification (docs/feedback.md §5): ";

}  // namespace

TEST_CASE("plan: verified refinements that all fail the closed loop are a verification failure",
          "[pipeline][closed_loop]") {
  const Map map = loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + kRobustPost);
  const PlanOptions o = closedLoopFailing();
  const PlanResult r = planTrajectory(map, o);
  REQUIRE(r.candidates.size() == 2);
  const RouteCandidate& route = r.candidates[1];
  REQUIRE(route.geometric);
  REQUIRE(route.refined());  // verified and held open loop at the corners ...
  REQUIRE(route.refinement->robust);
  REQUIRE(route.refinement->robust->passed());
  REQUIRE(route.closed_loop);  // ... but not in closed loop
  REQUIRE_FALSE(route.closed_loop->passed);
  CHECK(r.chosen == -1);
  CHECK(r.status == PlanStatus::kVerificationFailed);
  CHECK_THAT(r.message, StartsWith(kClosedLoopLine));
  CHECK_THAT(r.message, Contains(std::to_string(route.closed_loop->failed) + " of " +
                                 std::to_string(route.closed_loop->runs.size()) + " runs failed"));
  CHECK_THAT(r.message, Contains("friction by "));

  const nlohmann::json candidates = toJson(r, o, {})["routes"]["candidates"];
  CHECK(candidates[0]["failure"] == "no solution");
  CHECK(candidates[1]["verified"] == true);
  CHECK_THAT(candidates[1]["failure"].get<std::string>(),
             StartsWith("closed loop (docs/feedback.md §5): " +
                        std::to_string(route.closed_loop->failed) + " of "));
}

TEST_CASE("plan CLI: exit 4 and the closed-loop line when every refinement fails the closed loop",
          "[pipeline][closed_loop][cli]") {
  const auto out = test::temporaryPath("omniplan_robust_outcome", ".json");
  const test::CliResult r = test::runCli(
      "plan '" + std::string(OMNIPLAN_TEST_DATA_DIR) + kRobustPost +
      "' --seed 1 --nodes 30 --max-iterations 1 --geometric-routes 1 --closed-loop-rounds 0 "
      "--quiet --report '' --out '" +
      out.string() + "'");
  CHECK(r.exit_code == 4);
  CHECK_THAT(r.err, StartsWith("omniplan plan: " + kClosedLoopLine));
  CHECK(r.err.find('\n') == r.err.size() - 1);  // one line
  CHECK_FALSE(std::filesystem::exists(out));
  // The candidate list names why the verified refinement was not kept.
  CHECK_THAT(r.out, Contains(", verified; not kept: closed loop (docs/feedback.md §5): "));
}

TEST_CASE("plan: the no-solution message names the limit that ended the search", "[pipeline]") {
  RouteCandidate first;
  first.search.planner = "SST";
  first.search.iterations = 20000;
  PlanOptions o;
  o.seed = 1;
  // Ended by the fallback search's cap beside geometric routes: the cap, not the time.
  first.search_cap = 20000;
  CHECK_THAT(noSolutionMessage(first, o),
             StartsWith("no solution within the fallback search's cap of 20000 iterations "
                        "(--geometric-search-iterations) (SST, seed 1, 20000 iterations"));
  // Below its cap (the time ended it), and without one: the time limit.
  first.search_cap = 30000;
  CHECK_THAT(noSolutionMessage(first, o), StartsWith("no solution within 30 s (SST"));
  first.search_cap = 0;
  CHECK_THAT(noSolutionMessage(first, o), StartsWith("no solution within 30 s (SST"));
  o.max_iterations = 20000;
  CHECK_THAT(noSolutionMessage(first, o), StartsWith("no solution within --max-iterations 20000"));
}

TEST_CASE("plan --json: a refinement that failed the open-loop corner check says so",
          "[pipeline][summary]") {
  PlanResult r;
  r.candidates.resize(1);
  RouteCandidate& c = r.candidates[0];
  c.refinement.emplace();
  c.refinement->status = RefinementStatus::kVerified;
  c.refinement->verification.passed = true;
  c.refinement->trajectory.t = {0, 4.0};
  c.refinement->robust.emplace();
  c.refinement->robust->vehicles = 49;
  c.refinement->robust->min_reaction_margin = -0.25;
  c.refinement->robust->max_voltage = 30;
  c.refinement->robust->voltage_allowance = 40;
  const auto failure = [&r] {
    return toJson(r, PlanOptions{}, {})["routes"]["candidates"][0]["failure"].get<std::string>();
  };
  CHECK_THAT(failure(), StartsWith("open-loop corner check failed (docs/robust.md §4, 49 corner "
                                   "vehicles): min N_i - eps -0.25 N, max |U_i| 30.000 V of "
                                   "40.000 V"));
  c.refinement->robust->min_reaction_margin = 0.1;  // it passes: no failure to name
  CHECK(failure().empty());
}
