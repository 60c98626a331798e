// planKinodynamic end to end: each planner solves, with a trajectory that passes the dense
// verification, a map where the quick route would tip the vehicle; determinism; no solution
// within an iteration budget; planner names.
#include <catch2/catch.hpp>

#include <map>
#include <string>

#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"

using namespace omniplan;

namespace {
Map testMap(const char* name) {
  return loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/kinodynamic/" + name);
}
}  // namespace

TEST_CASE("every planner's trajectories keep N_i >= eps, on a map where full voltage tips over",
          "[kinodynamic][planners]") {
  const Map map = testMap("high_margin.json");  // ε = 6 N, U_max = 40 V, μ = 1
  const ReactionCondition reaction(*map.vehicle, map.limits.reaction_margin);
  // The quickest start towards the goal (+x) is full voltage along v̇1: it would tip the vehicle.
  Vec3 flat_out;
  for (int i = 0; i < 3; ++i) flat_out(i) = map.vehicle->Cv()(0, i) > 0 ? 40.0 : -40.0;
  REQUIRE(reaction.minValue(Vec3::Zero(), flat_out) < -3.0);

  // A seed per planner on which it solves this map within a few thousand iterations (measured:
  // SST first solution at iteration 3686, RRT 13, KPIECE1 110, EST 38, PDST 31). The iteration
  // budget, not the wall clock, bounds the search, so every planner's outcome is deterministic.
  const std::map<std::string, unsigned long> seeds = {
      {"SST", 2}, {"RRT", 1}, {"KPIECE1", 1}, {"EST", 1}, {"PDST", 4}};
  REQUIRE(seeds.size() == kinodynamicPlannerNames().size());
  for (const std::string& name : kinodynamicPlannerNames()) {
    KinodynamicOptions options;
    options.planner = name;
    options.seed = seeds.at(name);
    options.time_limit = 600;  // never reached: the budget below ends a failing search
    options.max_iterations = 20000;
    options.min_improvement_iterations = 2000;  // SST: a short improvement phase
    options.improvement_ratio = 0;
    const KinodynamicResult result = planKinodynamic(map, options);
    INFO(name << ": solved " << (result.status == KinodynamicStatus::kSolved) << " after "
              << result.iterations << " iterations");
    REQUIRE(result.status == KinodynamicStatus::kSolved);
    CHECK_FALSE(result.stopped_by_time_limit);
    CHECK(result.iterations < options.max_iterations);
    const VerificationReport report = verifyTrajectory(map, result.trajectory);
    INFO(report.summaryText());
    CHECK(report.passed);
    CHECK(report.min_reaction_margin >= 0);
    CHECK(report.min_friction_margin >= 0);
    CHECK(result.margins.reaction >= -1e-9);  // slack already subtracted: N_i − ε ≥ 0.05 N
    CHECK(result.margins.friction >= -1e-9);
    CHECK(result.trajectory.stage == "kinodynamic");
    CHECK(result.trajectory.planner == name);
  }
}

TEST_CASE("same seed, same trajectory, another seed, another", "[kinodynamic]") {
  const Map map = testMap("tiny.json");
  KinodynamicOptions options;
  options.seed = 5;
  options.time_limit = 120;  // far more than needed: the iteration budget ends the search
  const KinodynamicResult a = planKinodynamic(map, options);
  const KinodynamicResult b = planKinodynamic(map, options);
  REQUIRE(a.status == KinodynamicStatus::kSolved);
  REQUIRE_FALSE(a.stopped_by_time_limit);
  REQUIRE_FALSE(b.stopped_by_time_limit);
  CHECK(a.iterations == b.iterations);
  CHECK(a.trajectory.t == b.trajectory.t);
  REQUIRE(a.trajectory.states.size() == b.trajectory.states.size());
  for (std::size_t k = 0; k < a.trajectory.states.size(); ++k) {
    REQUIRE(a.trajectory.states[k] == b.trajectory.states[k]);
    REQUIRE(a.trajectory.controls[k] == b.trajectory.controls[k]);
  }
  options.seed = 6;
  const KinodynamicResult c = planKinodynamic(map, options);
  REQUIRE(c.status == KinodynamicStatus::kSolved);
  CHECK(c.trajectory.controls != a.trajectory.controls);
}

TEST_CASE("SST keeps improving the duration after its first solution", "[kinodynamic]") {
  const Map map = testMap("tiny.json");
  KinodynamicOptions first;
  first.seed = 3;
  first.time_limit = 120;  // the iteration budgets end both searches
  first.min_improvement_iterations = 1;
  first.improvement_ratio = 0;
  KinodynamicOptions improved = first;
  improved.min_improvement_iterations = 40000;
  const KinodynamicResult a = planKinodynamic(map, first);
  const KinodynamicResult b = planKinodynamic(map, improved);
  REQUIRE(a.status == KinodynamicStatus::kSolved);
  REQUIRE(b.status == KinodynamicStatus::kSolved);
  // Identical up to the first solution (same seed), then only better durations are accepted.
  CHECK(a.first_solution_iteration == b.first_solution_iteration);
  CHECK(b.trajectory.duration() <= a.trajectory.duration());
  CHECK(b.iterations >= a.first_solution_iteration + 40000);
}

TEST_CASE("a goal behind walls gives no solution within the iteration budget", "[kinodynamic]") {
  const Map map = testMap("walled_goal.json");
  KinodynamicOptions options;
  options.time_limit = 120;  // far more than needed: the iteration budget ends the search
  options.max_iterations = 4000;
  const KinodynamicResult result = planKinodynamic(map, options);
  CHECK(result.status == KinodynamicStatus::kNoSolution);
  CHECK_FALSE(result.stopped_by_time_limit);
  CHECK(result.iterations == options.max_iterations);
  CHECK(result.trajectory.t.empty());
}

TEST_CASE("planner names", "[kinodynamic]") {
  CHECK(canonicalPlannerName("sst") == "SST");
  CHECK(canonicalPlannerName("Kpiece1") == "KPIECE1");
  try {
    canonicalPlannerName("RRTstar");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) ==
          "planner: unknown planner 'RRTstar' (SST, RRT, KPIECE1, EST, PDST)");
  }
  KinodynamicOptions bad;
  bad.time_limit = -1;
  CHECK_THROWS_AS(planKinodynamic(testMap("tiny.json"), bad), InputError);
}
