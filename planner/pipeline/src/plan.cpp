// The `plan` pipeline (docs/planning.md §1): search, verify, refine a verified trajectory, keep
// the search's when the refinement fails; outputs only for a verified result.
#include "omniplan/planner/plan.hpp"

#include <cmath>

#include "omniplan/core/map_io.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "omniplan/planner/geometric_routes.hpp"
#include "omniplan/planner/homotopy.hpp"
#include "omniplan/report/report.hpp"
#include "plan_feedback.hpp"
#include "plan_internal.hpp"
#include "plan_scheduler.hpp"

namespace omniplan {
namespace {

ReportCandidate reportRow(const RouteCandidate& c) {
  ReportCandidate row;
  row.index = c.index;
  row.seed = c.seed;
  row.signature = shortSignature(c.signature);  // the form `plan` prints
  row.search_time = c.search.planning_time;
  if (c.search.status == KinodynamicStatus::kSolved)
    row.kinodynamic_duration = c.search.trajectory.duration();
  if (c.refined()) row.refined_duration = c.refinement->trajectory.duration();
  row.outcome = c.refined()    ? (c.geometric ? "verified (" + c.route.planner + " route, not OMPL)"
                                              : "verified")
                : c.refinement ? "refinement failed (" + c.refinement->ipopt_status + ")"
                               : c.skipped;
  row.chosen = c.chosen;
  return row;
}
}  // namespace

ReactionConstraintKind reactionConstraintFromName(const std::string& name) {
  if (name == "exact") return ReactionConstraintKind::Exact;
  if (name == "ball") return ReactionConstraintKind::Ball;
  throw InputError::option("condition",
                           "must be 'exact' (Theorem 1) or 'ball' (Theorem 2), not '" + name + "'");
}

std::string reactionConstraintName(ReactionConstraintKind kind) {
  return kind == ReactionConstraintKind::Ball ? "ball" : "exact";
}

void validate(const PlanOptions& o) {
  if (!(std::isfinite(o.time_limit) && o.time_limit > 0))
    throw InputError::option("time_limit", "must be a positive number of seconds");
  if (o.intervals < 2) throw InputError::option("intervals", "must be at least 2");
  if (!(std::isfinite(o.refine_time_limit) && o.refine_time_limit > 0))
    throw InputError::option("refine_time_limit", "must be a positive number of seconds");
  if (o.routes < 1) throw InputError::option("routes", "must be at least 1");
  if (o.geometric_routes < 0)
    throw InputError::option("geometric_routes", "must be 0 (none) or more");
  if (o.searches_with_geometric < 1)
    throw InputError::option("searches_with_geometric", "must be at least 1");
  if (o.jobs < 0) throw InputError::option("jobs", "must be 0 (one per core) or more");
  if (o.coarse_intervals < 0 || o.coarse_intervals == 1)
    throw InputError::option("coarse_intervals", "must be 0 (no coarse start) or at least 2");
  if (o.screen_intervals < 0 || o.screen_intervals == 1)
    throw InputError::option("screen_intervals", "must be 0 (no screening) or at least 2");
  if (!(std::isfinite(o.screen_margin) && o.screen_margin >= 0))
    throw InputError::option("screen_margin", "must be a number >= 0");
  if (o.closed_loop_rounds < 0) throw InputError::option("closed_loop_rounds", "must be 0 or more");
  if (o.improvement_iterations < -1)
    throw InputError::option("improvement_iterations",
                             "must be -1 (the search's own rule) or more");
  if (!(o.verification.state_deviation_tolerance >= 0))  // NaN too
    throw InputError::option("verification.state_deviation_tolerance", "must be a number >= 0");
  canonicalPlannerName(o.planner);
}

PlanResult planTrajectory(const Map& map_in, const PlanOptions& o) {
  validate(o);
  // `--uncertainty` replaces the map's block (docs/robust.md §1); the search stays nominal.
  const Map map = o.uncertainty
                      ? withUncertainty(map_in, *o.uncertainty, InputField::option("uncertainty"))
                      : map_in;
  checkStartInVelocityBox(map);  // before the routes' refinements: a bad start costs nothing
  PlanResult result;
  result.map_name = map.name;
  result.map_file = map.source;
  // Routes are there for the refinement: without it, one search (today's --no-refine).
  GeometricRouteOptions geometric_options;
  geometric_options.routes = o.geometric_routes;
  const std::vector<GeometricRoute> geometric = o.refine && o.geometric_routes > 0
                                                    ? geometricRoutes(map, geometric_options)
                                                    : std::vector<GeometricRoute>{};
  CandidateScheduler(map, o, geometric, result.candidates).run();
  choose(result, o, !map.uncertainty.empty());
  addFeedback(map, o, result);  // the gains of a refined trajectory, its closed-loop check
  return result;
}

ReportOptions planReportOptions(const PlanResult& result) {
  ReportOptions report;
  if (result.closed_loop) report.closed_loop = &*result.closed_loop;  // the band, the tracking
  if (result.candidates.size() > 1)
    for (const RouteCandidate& c : result.candidates) report.candidates.push_back(reportRow(c));
  return report;
}

void checkPlanOutputs(const PlanOutputs& outputs) {
  checkOutputPath(outputs.trajectory_file, InputField::option("trajectory_file"));
  checkOutputPath(outputs.report_file, InputField::option("report_file"));
}

bool writePlanOutputs(const Map& map, const PlanResult& result, const PlanOutputs& outputs) {
  if (result.status != PlanStatus::kVerified) return false;
  if (!outputs.trajectory_file.empty())
    writeTrajectoryFile(outputs.trajectory_file, result.trajectory);
  if (!outputs.report_file.empty())
    writeReport(outputs.report_file, map, result.trajectory, result.verification,
                planReportOptions(result));
  return true;
}

}  // namespace omniplan
