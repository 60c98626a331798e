// planTrajectory, its outputs and its summary: the `plan` job as a library call.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "omniplan/core/map_io.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/planner/plan.hpp"
#include "omniplan/planner/plan_summary.hpp"
#include "omniplan/report/report.hpp"
#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using namespace omniplan;
using omniplan::test::readText;

namespace {

const Map& tinyMap() {
  static const Map map = loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/kinodynamic/tiny.json");
  return map;
}

// Small and quick: seed 3 on the tiny map is solved and refined with K = 30 in seconds.
PlanOptions quickOptions() {
  PlanOptions o;
  o.seed = 3;
  o.time_limit = 120;  // SST ends on its own improvement budget long before this
  o.intervals = 30;
  o.geometric_routes = 0;  // the searches' candidates only (test_geometric_routes.cpp: the others)
  // No clock may cut a refinement (a loaded machine would change the result): Ipopt's own
  // iteration cap per solve (RefinementOptions::max_iterations) is the only bound.
  o.refine_time_limit = 1e6;
  return o;
}

// Every candidate's search and refinement ended on its own, none stopped by a time limit or
// an iteration cap: the result is the same on any machine.
void requireNoLimitReached(const PlanResult& r) {
  for (const RouteCandidate& candidate : r.candidates) {
    INFO("candidate " << candidate.index);
    REQUIRE_FALSE(candidate.search.stopped_by_time_limit);
    if (!candidate.refinement) continue;
    CHECK(candidate.refinement->message.find("time limit") == std::string::npos);
    std::vector<RefinementRound> solves = candidate.refinement->rounds;
    if (candidate.refinement->coarse_start) solves.push_back(*candidate.refinement->coarse_start);
    for (const RefinementRound& solve : solves) {
      INFO("K = " << solve.intervals << ": " << solve.ipopt_status);
      CHECK(solve.status != SolveStatus::kTimeLimit);
      CHECK(solve.status != SolveStatus::kIterationLimit);
    }
  }
}

const PlanResult& refinedRun() {
  static const PlanResult result = planTrajectory(tinyMap(), quickOptions());
  return result;
}

// The search's trajectory fails a replay-vs-stored tolerance of 0 (RK4 vs the adaptive replay).
PlanOptions failingOptions() {
  PlanOptions o = quickOptions();
  o.verification.state_deviation_tolerance = 0;
  return o;
}

const PlanResult& failedRun() {
  static const PlanResult result = planTrajectory(tinyMap(), failingOptions());
  return result;
}

// The trajectory file without the fields that hold wall-clock times.
nlohmann::json withoutTimes(const Trajectory& trajectory) {
  nlohmann::json j = trajectoryToJson(trajectory);
  j.erase("planning_time");
  if (j["verification"].contains("refinement"))
    j["verification"]["refinement"].erase("refine_time");
  return j;
}

fs::path scratch(const std::string& name) {
  return omniplan::test::temporaryPath("omniplan_pipeline_" + name, "");
}

}  // namespace

TEST_CASE("planTrajectory: search, verify, refine, and the refined trajectory keeps its origin",
          "[pipeline]") {
  const PlanResult& r = refinedRun();
  REQUIRE(r.status == PlanStatus::kVerified);
  CHECK(r.message.empty());
  CHECK(r.warning.empty());
  REQUIRE(r.search.status == KinodynamicStatus::kSolved);
  REQUIRE(r.search_verification);
  CHECK(r.search_verification->passed);
  CHECK(r.search.trajectory.verification.at("passed") == true);
  REQUIRE(r.refinement);
  CHECK(r.refinement->success());
  CHECK(r.trajectory.stage == "refined");
  CHECK(r.verification.passed);
  CHECK(r.trajectory.duration() < r.search.trajectory.duration());
  CHECK(r.trajectory.planner == "SST");
  CHECK(r.trajectory.seed == 3);
  CHECK(r.trajectory.planning_time == r.search.planning_time);
  CHECK(r.map_name == tinyMap().name);
  // The kept trajectory, replayed again, passes with the figures the result holds.
  const VerificationReport again = verifyTrajectory(tinyMap(), r.trajectory);
  CHECK(again.passed);
  CHECK(again.min_reaction_margin == Approx(r.verification.min_reaction_margin).margin(1e-12));
}

TEST_CASE("planTrajectory is deterministic for a fixed seed", "[pipeline]") {
  const PlanResult again = planTrajectory(tinyMap(), quickOptions());
  REQUIRE(again.status == PlanStatus::kVerified);
  REQUIRE_FALSE(again.search.stopped_by_time_limit);
  requireNoLimitReached(refinedRun());
  requireNoLimitReached(again);
  REQUIRE(again.refinement);
  REQUIRE(again.refinement->success());
  CHECK(withoutTimes(again.trajectory) == withoutTimes(refinedRun().trajectory));
  CHECK(withoutTimes(again.search.trajectory) == withoutTimes(refinedRun().search.trajectory));
  PlanOptions other = quickOptions();
  other.seed = 4;
  other.refine = false;
  const PlanResult another = planTrajectory(tinyMap(), other);
  REQUIRE(another.status == PlanStatus::kVerified);
  CHECK(another.trajectory.controls != refinedRun().search.trajectory.controls);
}

TEST_CASE("planTrajectory: a failed verification and no solution are statuses", "[pipeline]") {
  const PlanResult& failed = failedRun();
  CHECK(failed.status == PlanStatus::kVerificationFailed);
  CHECK(failed.message == "the trajectory failed verification; nothing was written");
  CHECK_FALSE(failed.refinement);  // only a verified trajectory is refined
  CHECK_FALSE(failed.verification.passed);
  REQUIRE_FALSE(failed.verification.violations.empty());
  CHECK(failed.verification.violations.front().what == ViolationKind::kDeviation);
  // The same search as the verified run: the tolerance changed only the verdict.
  CHECK(withoutTimes(failed.search.trajectory)["controls"] ==
        withoutTimes(refinedRun().search.trajectory)["controls"]);

  PlanOptions budget;
  budget.max_iterations = 300;
  budget.refine = false;
  const Map walled = loadMap(std::string(OMNIPLAN_TEST_DATA_DIR) + "/kinodynamic/walled_goal.json");
  const PlanResult none = planTrajectory(walled, budget);
  CHECK(none.status == PlanStatus::kNoSolution);
  CHECK(none.search.status == KinodynamicStatus::kNoSolution);
  // The cap ended the search, not the 30 s: the message names the cap.
  CHECK(none.message.rfind("no solution within --max-iterations 300 (SST, seed 1, 300 ", 0) == 0);
  CHECK_FALSE(none.search_verification);
  CHECK_FALSE(none.refinement);

  PlanOptions bad = budget;
  bad.intervals = 1;
  CHECK_THROWS_WITH(planTrajectory(walled, bad), "intervals: must be at least 2");
  bad = budget;
  bad.planner = "RRTstar";
  CHECK_THROWS_AS(planTrajectory(walled, bad), InputError);
}

TEST_CASE("writePlanOutputs writes a verified result only, checkPlanOutputs refuses early",
          "[pipeline]") {
  const fs::path dir = scratch("outputs");
  fs::create_directories(dir);
  const PlanOutputs outputs{(dir / "sub" / "trajectory.json").string(),
                            (dir / "sub" / "report.svg").string()};
  CHECK_NOTHROW(checkPlanOutputs(outputs));
  CHECK_FALSE(fs::exists(dir / "sub"));  // the check creates nothing

  // Failed: nothing written, existing files untouched.
  fs::create_directories(dir / "sub");
  for (const auto& file : {outputs.trajectory_file, outputs.report_file})
    std::ofstream(file) << "an earlier result\n";
  CHECK_FALSE(writePlanOutputs(tinyMap(), failedRun(), outputs));
  for (const auto& file : {outputs.trajectory_file, outputs.report_file})
    CHECK(readText(file) == "an earlier result\n");

  // Verified: both, and nothing else in the folder (no temporary file left).
  REQUIRE(writePlanOutputs(tinyMap(), refinedRun(), outputs));
  CHECK(trajectoryToJson(readTrajectoryFile(outputs.trajectory_file)) ==
        trajectoryToJson(refinedRun().trajectory));
  CHECK(readText(outputs.report_file) == trajectoryReportSvg(tinyMap(), refinedRun().trajectory,
                                                             refinedRun().verification,
                                                             planReportOptions(refinedRun())));
  // With the route table: one row per candidate, the chosen one marked.
  REQUIRE(refinedRun().candidates.size() == 4);
  CHECK(readText(outputs.report_file).find("homotopy signature") != std::string::npos);
  CHECK(readText(outputs.report_file).find("verified (chosen)") != std::string::npos);
  CHECK(readText(outputs.report_file).find("same homotopy class as candidate 0") !=
        std::string::npos);
  CHECK(std::distance(fs::directory_iterator(dir / "sub"), fs::directory_iterator()) == 2);

  // A regular file used as a folder, and a folder used as a file.
  const std::string not_a_folder = outputs.trajectory_file + "/x.json";
  CHECK_THROWS_WITH(checkPlanOutputs({not_a_folder, ""}),
                    "trajectory_file: cannot write '" + not_a_folder + "': '" +
                        outputs.trajectory_file + "' is not a folder");
  CHECK_THROWS_WITH(checkPlanOutputs({"", (dir / "sub").string()}),
                    "report_file: cannot write '" + (dir / "sub").string() + "': it is a folder");
  CHECK_NOTHROW(checkPlanOutputs({"", ""}));
  fs::remove_all(dir);
}

TEST_CASE("the report is drawn with its own verification: PASSED, and FAILED", "[pipeline]") {
  const std::string passed =
      trajectoryReportSvg(tinyMap(), refinedRun().trajectory, refinedRun().verification);
  CHECK(passed.find("verification PASSED") != std::string::npos);
  CHECK(passed.find("verification FAILED") == std::string::npos);
  const std::string failed =
      trajectoryReportSvg(tinyMap(), failedRun().trajectory, failedRun().verification);
  CHECK(failed.find("verification FAILED") != std::string::npos);
  CHECK(failed.find("verification PASSED") == std::string::npos);
  CHECK(failed.find("deviation") != std::string::npos);  // the worst violation is listed
}

TEST_CASE("readPlanSummary reads what toJson writes (plan --json)", "[pipeline][summary]") {
  const PlanOptions options = quickOptions();
  const PlanOutputs outputs{"t.json", "r.svg"};
  SECTION("verified, refined") {
    const PlanResult& r = refinedRun();
    const nlohmann::json j = toJson(r, options, outputs);
    CHECK(j.at("out") == "t.json");
    CHECK(j.at("report") == "r.svg");
    CHECK(j.at("stage") == "refined");
    CHECK(j.at("seed") == 3);
    CHECK(j.at("refinement").at("condition") == "exact");
    // Through text, as the benchmark reads it from a subprocess.
    const PlanSummary s = readPlanSummary(nlohmann::json::parse(j.dump(2)));
    CHECK(s.solved);
    CHECK_FALSE(s.approximate);
    CHECK(s.time == r.search.first_solution_time);
    CHECK(s.kinodynamic_duration == r.search.trajectory.duration());
    CHECK(s.path_length == r.search.path_length);
    CHECK(s.segments == static_cast<long>(r.search.segments));
    CHECK(s.min_margin_kinodynamic == r.search_verification->min_reaction_margin);
    CHECK(s.kinodynamic_verified);
    CHECK(s.refinement_ran);
    CHECK(s.refinement_success);
    CHECK(s.ipopt_status == r.refinement->ipopt_status);
    CHECK(s.refinement_time == r.refinement->solve_time);
    CHECK(s.refined_duration == r.trajectory.duration());
    CHECK(s.min_margin_refined == r.verification.min_reaction_margin);
    CHECK(s.refined_verified);
  }
  SECTION("verification failed: no files, not refined") {
    const nlohmann::json j = toJson(failedRun(), failingOptions(), outputs);
    CHECK(j.at("out").is_null());
    CHECK(j.at("report").is_null());
    CHECK(j.at("verification").at("passed") == false);
    const PlanSummary s = readPlanSummary(j);
    CHECK(s.solved);
    CHECK_FALSE(s.kinodynamic_verified);
    CHECK_FALSE(s.refinement_ran);
    CHECK(s.ipopt_status == "not run");
    CHECK(std::isnan(s.refined_duration));
  }
  SECTION("the refinement failed: its status and reason, the search's trajectory kept") {
    PlanResult r = refinedRun();
    r.refinement->status = RefinementStatus::kIterationLimit;
    r.refinement->ipopt_status = "Maximum_Iterations_Exceeded";
    r.refinement->message = "Ipopt failed: Maximum_Iterations_Exceeded";
    r.trajectory = r.search.trajectory;
    r.verification = *r.search_verification;
    const nlohmann::json j = toJson(r, options, outputs);
    CHECK(j.at("stage") == "kinodynamic");
    CHECK_FALSE(j.at("refinement").contains("duration"));
    const PlanSummary s = readPlanSummary(j);
    CHECK(s.refinement_ran);
    CHECK_FALSE(s.refinement_success);
    CHECK(s.ipopt_status == "Maximum_Iterations_Exceeded");
    CHECK(s.refinement_message == "Ipopt failed: Maximum_Iterations_Exceeded");
    CHECK(std::isnan(s.refined_duration));
  }
  SECTION("no solution: the search time, nothing else") {
    PlanResult r;
    r.search.planner = "SST";
    r.search.approximate = true;
    r.search.planning_time = 10.25;
    const nlohmann::json j = toJson(r, options, outputs);
    CHECK_FALSE(j.contains("out"));
    CHECK_FALSE(j.contains("stage"));
    const PlanSummary s = readPlanSummary(j);
    CHECK_FALSE(s.solved);
    CHECK(s.approximate);
    CHECK(s.time == 10.25);
    CHECK(std::isnan(s.kinodynamic_duration));
    CHECK_FALSE(s.refinement_ran);
  }
  SECTION("malformed: the member is named") {
    nlohmann::json j = toJson(refinedRun(), options, outputs);
    j["refinement"]["duration"] = "6.5";
    CHECK_THROWS_WITH(readPlanSummary(j), "duration: not a number");
    j = toJson(refinedRun(), options, outputs);
    j["planner"].erase("duration");
    CHECK_THROWS_WITH(readPlanSummary(j), "summary.planner.duration: missing for a solved run");
    CHECK_THROWS_WITH(readPlanSummary(nlohmann::json::array()), "summary: not a JSON object");
  }
}
