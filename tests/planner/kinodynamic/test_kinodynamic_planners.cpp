// planKinodynamic end to end: every planner's trajectories pass the dense verification on a map
// where the quick route would tip the vehicle; determinism; no solution; planner names.
#include <catch2/catch.hpp>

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

  int solved = 0;
  for (const std::string& name : kinodynamicPlannerNames()) {
    KinodynamicOptions options;
    options.planner = name;
    options.seed = 2;
    options.time_limit = 2.5;
    const KinodynamicResult result = planKinodynamic(map, options);
    INFO(name << ": solved " << (result.status == KinodynamicStatus::kSolved) << " after "
              << result.iterations << " iterations");
    if (result.status != KinodynamicStatus::kSolved) continue;
    ++solved;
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
  CHECK(solved >= 1);
}

TEST_CASE("same seed, same trajectory; another seed, another", "[kinodynamic]") {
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

TEST_CASE("a goal behind walls gives no solution within the time limit", "[kinodynamic]") {
  const Map map = testMap("walled_goal.json");
  KinodynamicOptions options;
  options.time_limit = 1.0;
  const KinodynamicResult result = planKinodynamic(map, options);
  CHECK(result.status == KinodynamicStatus::kNoSolution);
  CHECK(result.stopped_by_time_limit);
  CHECK(result.trajectory.t.empty());
  CHECK(result.planning_time < 2.0);
}

TEST_CASE("planner names", "[kinodynamic]") {
  CHECK(canonicalPlannerName("sst") == "SST");
  CHECK(canonicalPlannerName("Kpiece1") == "KPIECE1");
  try {
    canonicalPlannerName("RRTstar");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) ==
          "--planner: unknown planner 'RRTstar' (SST, RRT, KPIECE1, EST, PDST)");
  }
  KinodynamicOptions bad;
  bad.time_limit = -1;
  CHECK_THROWS_AS(planKinodynamic(testMap("tiny.json"), bad), InputError);
}
