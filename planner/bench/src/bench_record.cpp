// A run's record from its process result and its `plan --json` summary.
#include <ompl/base/PlannerStatus.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "omniplan/bench/bench.hpp"
#include "omniplan/planner/plan_summary.hpp"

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

// The log's "status" enum is OMPL's own list of PlannerStatus::StatusType.
using Status = ompl::base::PlannerStatus;

// The fields the log takes from a `plan --json` summary (read by the pipeline's own reader).
// plan refines only a search trajectory that passed its own verification, so a solved run whose
// search trajectory failed it is "verification failed", not "refinement failed".
void recordPlanSummary(const PlanSummary& s, RunRecord& record) {
  record.approximate = s.approximate;
  record.solved = s.solved || s.approximate;
  record.planner_status = s.solved        ? Status::EXACT_SOLUTION
                          : s.approximate ? Status::APPROXIMATE_SOLUTION
                                          : Status::TIMEOUT;
  record.time = s.time;
  record.kinodynamic_duration = s.kinodynamic_duration;
  record.solution_length = s.path_length;
  record.solution_segments = s.segments;
  record.min_margin_kinodynamic = s.min_margin_kinodynamic;
  record.ipopt_status = s.ipopt_status;
  record.refinement_time = s.refinement_time;
  if (s.refinement_success) {
    record.refined_duration = s.refined_duration;
    record.min_margin_refined = s.min_margin_refined;
  }
  record.verification_passed = s.refinement_ran && s.refined_verified;
  if (!s.solved)
    record.outcome = Outcome::NoSolution;
  else if (!s.kinodynamic_verified)
    record.outcome = Outcome::VerificationFailed;
  else if (!s.refinement_ran)  // plan --no-refine: nothing failed
    record.outcome = Outcome::NotRefined;
  else if (!s.refinement_success)
    record.outcome = Outcome::RefinementFailed;
  else if (!s.refined_verified)
    record.outcome = Outcome::VerificationFailed;
  else
    record.outcome = Outcome::Verified;
}

}  // namespace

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
  PlanSummary read;
  try {
    read = readPlanSummary(summary);
  } catch (const std::exception& e) {
    r.outcome = Outcome::InvalidOutput;
    r.planner_status = Status::UNKNOWN;
    r.message = std::string("malformed summary: ") + e.what();
    return r;
  }
  recordPlanSummary(read, r);
  if (r.outcome != Outcome::Verified) {
    r.message = outcomeName(r.outcome);
    // Why the refinement failed is in the summary; plan's last stderr line says the rest.
    const std::string why =
        r.outcome == Outcome::RefinementFailed ? read.refinement_message : std::string();
    if (!why.empty())
      r.message += ": " + why;
    else if (!stderr_line.empty())
      r.message += ": " + stderr_line;
  }
  return r;
}

}  // namespace omniplan::bench
