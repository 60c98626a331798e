// A run's record from its process result and its `plan --json` summary.
#include <ompl/base/PlannerStatus.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "omniplan/bench/bench.hpp"

namespace omniplan::bench {
namespace {

std::string signalName(int signal) {
  const char* name = ::strsignal(signal);
  return "signal " + std::to_string(signal) + (name ? std::string(" (") + name + ")" : "");
}

std::string lastLine(const std::string& text) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) t.pop_back();
  const auto newline = t.find_last_of('\n');
  return newline == std::string::npos ? t : t.substr(newline + 1);
}

std::string shortNumber(double value) {  // 10, not 10.000000
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

double numberOr(const nlohmann::json& object, const char* key, double fallback) {
  if (!object.is_object() || !object.contains(key)) return fallback;
  const auto& v = object.at(key);
  if (v.is_number()) return v.get<double>();
  if (v.is_null()) return fallback;
  throw std::runtime_error(std::string(key) + ": not a number");
}

bool boolOr(const nlohmann::json& object, const char* key, bool fallback) {
  if (!object.is_object() || !object.contains(key)) return fallback;
  const auto& v = object.at(key);
  if (!v.is_boolean()) throw std::runtime_error(std::string(key) + ": not a boolean");
  return v.get<bool>();
}

const nlohmann::json& memberOrNull(const nlohmann::json& object, const char* key) {
  static const nlohmann::json null;
  return object.is_object() && object.contains(key) ? object.at(key) : null;
}

// The log's "status" enum is OMPL's own list of PlannerStatus::StatusType.
using Status = ompl::base::PlannerStatus;

}  // namespace

// The `plan --json` summary (docs/formats.md §7.4), the fields the benchmark needs:
//   planner: {solved, approximate, first_solution_time, planning_time, duration,
//             path_length, segments, min_reaction_margin, verification: {passed}}
//   refinement: {ran, success, ipopt_status, message, duration, solve_time,
//                min_reaction_margin, verification_passed}
// plan refines only a planner trajectory that passed its own verification, so a solved run
// whose planner trajectory failed it is "verification failed", not "refinement failed".
void readPlanSummary(const nlohmann::json& summary, RunRecord& record) {
  if (!summary.is_object()) throw std::runtime_error("summary: not a JSON object");
  const auto& planner = memberOrNull(summary, "planner");
  if (!planner.is_object()) throw std::runtime_error("summary.planner: missing");
  const bool exact = boolOr(planner, "solved", false);
  record.approximate = !exact && boolOr(planner, "approximate", false);
  record.solved = exact || record.approximate;
  record.planner_status = exact                ? Status::EXACT_SOLUTION
                          : record.approximate ? Status::APPROXIMATE_SOLUTION
                                               : Status::TIMEOUT;
  record.time = exact ? numberOr(planner, "first_solution_time", kNaN)
                      : numberOr(planner, "planning_time", kNaN);
  if (exact) {
    record.kinodynamic_duration = numberOr(planner, "duration", kNaN);
    record.solution_length = numberOr(planner, "path_length", kNaN);
    record.solution_segments = static_cast<long>(numberOr(planner, "segments", -1));
    record.min_margin_kinodynamic = numberOr(planner, "min_reaction_margin", kNaN);
  }
  const bool kinodynamic_failed_verification =
      exact && !boolOr(memberOrNull(planner, "verification"), "passed", true);
  const auto& refinement = memberOrNull(summary, "refinement");
  const bool refined = refinement.is_object() && boolOr(refinement, "ran", true);
  if (refined) {
    record.ipopt_status = refinement.value("ipopt_status", std::string("other"));
    record.refinement_time = numberOr(refinement, "solve_time", kNaN);
    if (boolOr(refinement, "success", false) || refinement.contains("duration")) {
      record.refined_duration = numberOr(refinement, "duration", kNaN);
      record.min_margin_refined = numberOr(refinement, "min_reaction_margin", kNaN);
    }
    record.verification_passed = boolOr(refinement, "verification_passed", false);
  }
  if (!exact)
    record.outcome = Outcome::NoSolution;
  else if (kinodynamic_failed_verification)
    record.outcome = Outcome::VerificationFailed;
  else if (!refined || !std::isfinite(record.refined_duration))
    record.outcome = Outcome::RefinementFailed;
  else if (!record.verification_passed)
    record.outcome = Outcome::VerificationFailed;
  else
    record.outcome = Outcome::Verified;
  // A success claim needs the numbers that back it.
  if (exact && !std::isfinite(record.kinodynamic_duration))
    throw std::runtime_error("summary.planner.duration: missing for a solved run");
  if (record.outcome == Outcome::Verified && !std::isfinite(record.min_margin_refined))
    throw std::runtime_error("summary.refinement.min_reaction_margin: missing");
}

RunRecord recordFromProcess(const RunSpec& spec, const ProcessResult& process, double time_limit) {
  RunRecord r;
  r.map = spec.map;
  r.planner = spec.planner;
  r.seed = spec.seed;
  r.memory_mb = process.max_rss_mb;
  r.wall_time = process.started ? process.wall_time : kNaN;
  r.exit_code = process.exit_code;
  const std::string stderr_line = lastLine(process.err_tail);
  if (!process.started) {
    r.outcome = Outcome::Error;
    r.planner_status = Status::ABORT;
    r.message = process.error;
    return r;
  }
  if (process.timed_out) {
    r.outcome = Outcome::Timeout;
    r.planner_status = Status::UNKNOWN;
    r.message = "killed by the watchdog after " + std::to_string(std::lround(process.wall_time)) +
                " s (time limit " + shortNumber(time_limit) + " s)";
    return r;
  }
  if (process.signal != 0) {
    r.outcome = Outcome::Crashed;
    r.planner_status = Status::CRASH;
    r.message =
        "died on " + signalName(process.signal) + (stderr_line.empty() ? "" : ": " + stderr_line);
    return r;
  }
  nlohmann::json summary;
  try {
    summary = nlohmann::json::parse(process.out);
  } catch (const std::exception&) {
    r.outcome = process.exit_code == 0 ? Outcome::InvalidOutput : Outcome::Error;
    r.planner_status = process.exit_code == 0 ? Status::UNKNOWN : Status::ABORT;
    r.message = process.exit_code == 0 ? "exit 0 without a JSON summary on stdout"
                                       : "exit " + std::to_string(process.exit_code) +
                                             (stderr_line.empty() ? "" : ": " + stderr_line);
    return r;
  }
  const RunRecord before = r;
  try {
    readPlanSummary(summary, r);
  } catch (const std::exception& e) {
    r = before;  // nothing half-read
    r.outcome = Outcome::InvalidOutput;
    r.planner_status = Status::UNKNOWN;
    r.message = std::string("malformed summary: ") + e.what();
    return r;
  }
  if (r.outcome != Outcome::Verified) {
    r.message = outcomeName(r.outcome);
    // Why the refinement failed is in the summary; plan's last stderr line says the rest.
    const auto& refinement = memberOrNull(summary, "refinement");
    const std::string why = r.outcome == Outcome::RefinementFailed && refinement.is_object() &&
                                    refinement.contains("message") &&
                                    refinement.at("message").is_string()
                                ? refinement.at("message").get<std::string>()
                                : std::string();
    if (!why.empty())
      r.message += ": " + why;
    else if (!stderr_line.empty())
      r.message += ": " + stderr_line;
  }
  return r;
}

}  // namespace omniplan::bench
