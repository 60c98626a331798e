// The `plan --json` summary (docs/formats.md §7.4): writer and reader.
#include "omniplan/planner/plan_summary.hpp"

#include <cmath>
#include <stdexcept>

#include "plan_feedback.hpp"

namespace omniplan {
namespace {

using json = nlohmann::json;

json fileOrNull(bool written, const std::string& path) {
  return written && !path.empty() ? json(path) : json();
}

const json& memberOrNull(const json& object, const char* key) {
  static const json null;
  return object.is_object() && object.contains(key) ? object.at(key) : null;
}

double numberOr(const json& object, const char* key, double fallback) {
  const json& v = memberOrNull(object, key);
  if (v.is_number()) return v.get<double>();
  if (v.is_null()) return fallback;
  throw std::runtime_error(std::string(key) + ": not a number");
}

bool boolOr(const json& object, const char* key, bool fallback) {
  const json& v = memberOrNull(object, key);
  if (v.is_null()) return fallback;
  if (!v.is_boolean()) throw std::runtime_error(std::string(key) + ": not a boolean");
  return v.get<bool>();
}

std::string stringOr(const json& object, const char* key, const std::string& fallback) {
  const json& v = memberOrNull(object, key);
  if (v.is_null()) return fallback;
  if (!v.is_string()) throw std::runtime_error(std::string(key) + ": not a string");
  return v.get<std::string>();
}

json numberOrNull(bool present, double value) {
  return present ? json(value) : json();
}

// The best of several routes: every candidate, in seed order (docs/formats.md §7.4).
json routesJson(const PlanResult& result, const PlanOptions& options) {
  json candidates = json::array();
  for (const RouteCandidate& c : result.candidates) {
    const bool solved = c.search.status == KinodynamicStatus::kSolved;
    const RefinementResult* refined = c.refinement ? &*c.refinement : nullptr;
    std::string failure = c.skipped;
    if (refined && !refined->success())
      failure = "refinement failed (" + refined->ipopt_status +
                (refined->message.empty() ? "" : ": " + refined->message) + ")";
    else if (failure.empty() && !c.chosen)  // refined and verified, but not robust
      failure = robustRejection(c);
    candidates.push_back(
        {{"index", c.index},
         {"source", c.geometric ? c.route.planner : "ompl"},
         {"seed", c.seed},
         {"solved", solved},
         {"search_time", c.search.planning_time},
         {"kinodynamic_duration", numberOrNull(solved, c.search.trajectory.duration())},
         {"signature", c.signature},
         {"search_verified", c.search_verification && c.search_verification->passed},
         {"same_class_as", c.same_class_as >= 0 ? json(c.same_class_as) : json()},
         {"screen_duration", c.screen_duration ? json(*c.screen_duration) : json()},
         {"refined", refined != nullptr},
         {"refine_time", numberOrNull(refined, refined ? refined->solve_time : 0)},
         {"refined_duration",
          numberOrNull(c.refined(), c.refined() ? refined->trajectory.duration() : 0)},
         {"verified", c.refined()},
         {"failure", failure},
         {"chosen", c.chosen}});
  }
  return {{"count", result.candidates.size()},
          {"jobs", options.jobs},
          {"chosen", result.chosen >= 0 ? json(result.chosen) : json()},
          {"candidates", candidates}};
}
}  // namespace

json toJson(const PlanResult& result, const PlanOptions& options, const PlanOutputs& outputs) {
  const KinodynamicResult& search = result.search;
  const bool solved = search.status == KinodynamicStatus::kSolved;
  json planner = {{"name", search.planner},
                  {"solved", solved},
                  {"approximate", search.approximate},
                  {"planning_time", search.planning_time},
                  {"iterations", search.iterations},
                  {"stopped_by_time_limit", search.stopped_by_time_limit}};
  if (solved) {
    planner["first_solution_time"] = search.first_solution_time;
    planner["duration"] = search.trajectory.duration();
    planner["path_length"] = search.path_length;
    planner["segments"] = search.segments;
  }
  if (result.search_verification) {
    planner["min_reaction_margin"] = result.search_verification->min_reaction_margin;
    planner["verification"] = result.search_verification->toJson();
  }
  json refinement = {{"ran", result.refinement.has_value()}};
  if (const auto& refined = result.refinement) {
    refinement["success"] = refined->success();
    refinement["ipopt_status"] = refined->ipopt_status;
    refinement["message"] = refined->message;
    refinement["solve_time"] = refined->solve_time;
    refinement["iterations"] = refined->iterations;
    refinement["mesh_rounds"] = refined->mesh_rounds;
    refinement["condition"] = reactionConstraintName(options.condition);
    refinement["linear_solver"] = refined->linear_solver;
    refinement["mumps_fallback"] = refined->mumps_fallback;
    if (refined->mumps_fallback) refinement["fallback_reason"] = refined->fallback_reason;
    refinement["verification_passed"] = refined->verification.passed;
    if (refined->success()) {
      refinement["duration"] = refined->trajectory.duration();
      refinement["min_reaction_margin"] = refined->verification.min_reaction_margin;
      refinement["active_fraction"] = refined->active_fraction;
    }
  }
  json j = {{"map", result.map_name},
            {"map_file", result.map_file},
            {"seed", options.seed},
            {"time_limit", options.time_limit},
            {"planner", planner},
            {"refinement", refinement},
            {"routes", routesJson(result, options)}};
  if (!result.warning.empty()) j["warning"] = result.warning;
  // A visibility-graph route's refinement is an answer even when no search solved (§1.3).
  if (!solved && result.status != PlanStatus::kVerified) return j;
  const bool written = result.status == PlanStatus::kVerified;
  j["stage"] = result.trajectory.stage;
  j["duration"] = result.trajectory.duration();
  j["verification"] = result.verification.toJson();
  if (result.closed_loop) {
    j["closed_loop"] = result.closed_loop->summaryJson();
    const auto& rounds = result.candidates[static_cast<std::size_t>(result.chosen)].retightening;
    if (!rounds.empty()) j["closed_loop"]["retightening"] = retighteningJson(rounds);
  }
  j["out"] = fileOrNull(written, outputs.trajectory_file);
  j["report"] = fileOrNull(written, outputs.report_file);
  return j;
}

// plan refines only a search trajectory that passed its own verification.
PlanSummary readPlanSummary(const json& summary) {
  if (!summary.is_object()) throw std::runtime_error("summary: not a JSON object");
  const json& planner = memberOrNull(summary, "planner");
  if (!planner.is_object()) throw std::runtime_error("summary.planner: missing");
  PlanSummary s;
  s.solved = boolOr(planner, "solved", false);
  s.approximate = !s.solved && boolOr(planner, "approximate", false);
  s.time = s.solved ? numberOr(planner, "first_solution_time", PlanSummary::kNaN)
                    : numberOr(planner, "planning_time", PlanSummary::kNaN);
  if (s.solved) {
    s.kinodynamic_duration = numberOr(planner, "duration", PlanSummary::kNaN);
    s.path_length = numberOr(planner, "path_length", PlanSummary::kNaN);
    s.segments = static_cast<long>(numberOr(planner, "segments", -1));
    s.min_margin_kinodynamic = numberOr(planner, "min_reaction_margin", PlanSummary::kNaN);
    const json& verification = memberOrNull(planner, "verification");
    if (!verification.is_object())
      throw std::runtime_error("summary.planner.verification: missing for a solved run");
    s.kinodynamic_verified = boolOr(verification, "passed", false);
  }
  const json& refinement = memberOrNull(summary, "refinement");
  s.refinement_ran = refinement.is_object() && boolOr(refinement, "ran", false);
  if (s.refinement_ran) {
    s.refinement_success = boolOr(refinement, "success", false);
    s.ipopt_status = stringOr(refinement, "ipopt_status", "other");
    s.refinement_message = stringOr(refinement, "message", "");
    s.refinement_time = numberOr(refinement, "solve_time", PlanSummary::kNaN);
    s.refined_duration = numberOr(refinement, "duration", PlanSummary::kNaN);
    s.min_margin_refined = numberOr(refinement, "min_reaction_margin", PlanSummary::kNaN);
    s.refined_verified = boolOr(refinement, "verification_passed", false);
  }
  const json& routes = memberOrNull(summary, "routes");
  if (routes.is_object()) {  // absent in summaries from before the best of several routes
    s.chosen = static_cast<int>(numberOr(routes, "chosen", -1));
    const json& candidates = memberOrNull(routes, "candidates");
    if (!candidates.is_array()) throw std::runtime_error("summary.routes.candidates: not an array");
    for (const json& c : candidates) {
      CandidateSummary cs;
      cs.index = static_cast<int>(numberOr(c, "index", -1));
      cs.seed = static_cast<unsigned long>(numberOr(c, "seed", 0));
      cs.source = stringOr(c, "source", "ompl");
      cs.signature = stringOr(c, "signature", "");
      cs.search_time = numberOr(c, "search_time", PlanSummary::kNaN);
      cs.kinodynamic_duration = numberOr(c, "kinodynamic_duration", PlanSummary::kNaN);
      cs.refine_time = numberOr(c, "refine_time", PlanSummary::kNaN);
      cs.refined_duration = numberOr(c, "refined_duration", PlanSummary::kNaN);
      cs.verified = boolOr(c, "verified", false);
      cs.failure = stringOr(c, "failure", "");
      cs.chosen = boolOr(c, "chosen", false);
      if (cs.verified && !std::isfinite(cs.refined_duration))
        throw std::runtime_error("summary.routes.candidates[" + std::to_string(cs.index) +
                                 "].refined_duration: missing for a verified candidate");
      s.candidates.push_back(cs);
    }
  }
  // A success claim needs the numbers that back it.
  if (s.solved && !std::isfinite(s.kinodynamic_duration))
    throw std::runtime_error("summary.planner.duration: missing for a solved run");
  if (s.refinement_success && !std::isfinite(s.refined_duration))
    throw std::runtime_error("summary.refinement.duration: missing for a successful refinement");
  if (s.refinement_success && s.refined_verified && !std::isfinite(s.min_margin_refined))
    throw std::runtime_error("summary.refinement.min_reaction_margin: missing");
  return s;
}

}  // namespace omniplan
