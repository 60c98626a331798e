// The `plan` pipeline (docs/planning.md §1): search, verify, refine a verified trajectory, keep
// the search's when the refinement fails; outputs only for a verified result.
#include "omniplan/planner/plan.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "omniplan/core/map_io.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/report/report.hpp"

namespace omniplan {
namespace fs = std::filesystem;
namespace {

// `path` can be written by a rename into its folder: it is not a folder, and the nearest
// existing folder on its way is a folder we may write into.
void checkWritable(const std::string& path, const std::string& field) {
  if (path.empty()) return;
  auto refuse = [&](const std::string& why) {
    throw InputError(field, "cannot write '" + path + "': " + why);
  };
  std::error_code ec;
  const fs::path target = fs::absolute(path, ec);
  if (ec) refuse(ec.message());
  if (fs::is_directory(target, ec)) refuse("it is a folder");
  fs::path folder = target.parent_path();
  while (!fs::exists(folder, ec)) {
    if (ec || folder == folder.parent_path()) refuse("no existing folder on its way");
    folder = folder.parent_path();
  }
  if (!fs::is_directory(folder, ec)) refuse("'" + folder.string() + "' is not a folder");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    refuse("'" + folder.string() + "' is not writable");
}

std::string fixed(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", value);
  return buffer;
}

std::string noSolutionMessage(const KinodynamicResult& search, const PlanOptions& o) {
  std::ostringstream m;
  m << "no solution within " << o.time_limit << " s (" << search.planner << ", seed " << o.seed
    << ", " << search.iterations << " iterations";
  const GoalError& e = search.goal_error;
  if (search.approximate)
    m << "; closest approach " << fixed(e.position) << " m, " << fixed(e.theta) << " rad, "
      << fixed(e.speed) << " m/s from the goal";
  m << ")";
  return m.str();
}

}  // namespace

ReactionConstraintKind reactionConstraintFromName(const std::string& name) {
  if (name == "exact") return ReactionConstraintKind::Exact;
  if (name == "ball") return ReactionConstraintKind::Ball;
  throw InputError("--condition",
                   "must be 'exact' (Theorem 1) or 'ball' (Theorem 2), not '" + name + "'");
}

std::string reactionConstraintName(ReactionConstraintKind kind) {
  return kind == ReactionConstraintKind::Ball ? "ball" : "exact";
}

void validate(const PlanOptions& o) {
  if (!(std::isfinite(o.time_limit) && o.time_limit > 0))
    throw InputError("--time-limit", "must be a positive number of seconds");
  if (o.intervals < 2) throw InputError("--nodes", "must be at least 2");
  if (!(std::isfinite(o.refine_time_limit) && o.refine_time_limit > 0))
    throw InputError("--refine-time-limit", "must be a positive number of seconds");
  if (!(o.verification.state_deviation_tolerance >= 0))  // NaN too
    throw InputError("--deviation-tolerance", "must be a number >= 0");
  canonicalPlannerName(o.planner);
}

PlanResult planTrajectory(const Map& map_in, const PlanOptions& o) {
  validate(o);
  // `--uncertainty` replaces the map's block (docs/robust.md §1); the search stays nominal.
  const Map map = o.uncertainty ? withUncertainty(map_in, *o.uncertainty, "--uncertainty") : map_in;
  PlanResult result;
  result.map_name = map.name;
  result.map_file = map.source;

  KinodynamicOptions search;
  search.planner = o.planner;
  search.time_limit = o.time_limit;
  search.seed = o.seed;
  search.max_iterations = o.max_iterations;
  search.progress = o.search_progress;
  result.search = planKinodynamic(map, search);
  if (result.search.status != KinodynamicStatus::kSolved) {
    result.status = PlanStatus::kNoSolution;
    result.message = noSolutionMessage(result.search, o);
    return result;
  }

  // Built-in verification of the search's own trajectory: dense adaptive replay.
  Trajectory& kinodynamic = result.search.trajectory;
  result.search_verification = verifyTrajectory(map, kinodynamic, o.verification);
  kinodynamic.verification = result.search_verification->toJson();
  result.trajectory = kinodynamic;
  result.verification = *result.search_verification;

  if (result.verification.passed && o.refine) {
    RefinementOptions refine;
    refine.intervals = o.intervals;
    refine.condition = o.condition;
    refine.linear_solver = o.linear_solver;
    refine.initial_guess = o.initial_guess;
    refine.time_limit = o.refine_time_limit;
    refine.verification = o.verification;
    refine.progress = o.refinement_progress;
    if (o.refinement_started) o.refinement_started();
    result.refinement = refineTrajectory(map, kinodynamic, refine);
    const RefinementResult& refined = *result.refinement;
    if (refined.success) {
      result.trajectory = refined.trajectory;
      result.verification = refined.verification;
      // verification: the figures and, under "refinement", the rounds (set by refineTrajectory)
      result.trajectory.planner = kinodynamic.planner;
      result.trajectory.seed = kinodynamic.seed;
      result.trajectory.planning_time = kinodynamic.planning_time;
    } else {
      result.warning = "refinement failed (" + refined.ipopt_status +
                       (refined.message.empty() ? "" : ": " + refined.message) +
                       "); keeping the kinodynamic trajectory";
    }
  }
  result.status =
      result.verification.passed ? PlanStatus::kVerified : PlanStatus::kVerificationFailed;
  if (!result.verification.passed)
    result.message = "the trajectory failed verification; nothing was written";
  return result;
}

void checkPlanOutputs(const PlanOutputs& outputs) {
  checkWritable(outputs.trajectory_file, "--out");
  checkWritable(outputs.report_file, "--report");
}

bool writePlanOutputs(const Map& map, const PlanResult& result, const PlanOutputs& outputs) {
  if (result.status != PlanStatus::kVerified) return false;
  if (!outputs.trajectory_file.empty())
    writeTrajectoryFile(outputs.trajectory_file, result.trajectory);
  if (!outputs.report_file.empty())
    writeReport(outputs.report_file, map, result.trajectory, result.verification);
  return true;
}

}  // namespace omniplan
