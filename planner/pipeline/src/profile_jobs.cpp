#include "omniplan/planner/profile_jobs.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <initializer_list>
#include <sstream>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/dynamics/simulate.hpp"
#include "omniplan/report/profile_report.hpp"

namespace omniplan {
namespace {

// verifyProfile, with a profile too long to replay (more samples or steps than allowed)
// refused as out of the options' range.
ProfileVerification replayChecked(const Vehicle& vehicle, const ProfileLimits& limits,
                                  const SpeedProfile& profile) {
  try {
    return verifyProfile(vehicle, limits, profile);
  } catch (const SimulationError& e) {
    throw InputError::option("radius", "the profile takes " +
                                           fmt::format("{:.6g}", profile.duration()) +
                                           " s, too long to verify by replay (" + e.what() + ")");
  }
}

// Why a replay failed, as the subcommands print it.
std::string replayFailure(const std::string& what, const ProfileVerification& check,
                          const std::string& more) {
  std::ostringstream m;
  m << "the " << what
    << " failed verification by re-simulation (min N - eps = " << check.min_reaction_margin
    << " N, max |U| = " << check.max_voltage << " V" << more << "); nothing was written";
  return m.str();
}

void writeOutputs(const ProfileJobOutputs& outputs, const nlohmann::json& json,
                  const std::string& report_svg) {
  if (!outputs.json_file.empty())
    writeFileAtomically(outputs.json_file, json.dump(1) + "\n", InputField::option("json_file"));
  if (!outputs.report_file.empty())
    writeFileAtomically(outputs.report_file, report_svg, InputField::option("report_file"));
}

}  // namespace

void checkProfileJobOutputs(const ProfileJobOutputs& outputs) {
  checkOutputPath(outputs.json_file, InputField::option("json_file"));
  checkOutputPath(outputs.report_file, InputField::option("report_file"));
}

CircleJobResult circleJob(const Vehicle& vehicle, const CircleJobInput& input) {
  CircleJobResult r;
  try {
    r.analysis = analyzeCircle(vehicle, input.spec, input.limits, input.analysis);
  } catch (const SimulationError& e) {  // a speed-up too slow to run in time
    throw InputError::option("radius", std::string(e.what()) + ": too slow to analyse");
  }
  if (r.analysis.status != ProfileStatus::kSolved) {
    r.message = r.analysis.message;
    return r;
  }
  // Every profile output is verified by re-simulating its voltages: the speed-up too.
  r.speedup_check = replayChecked(vehicle, input.limits, r.analysis.speedup);
  if (input.laps) {
    r.laps = minimumTimeLaps(vehicle, input.spec, input.limits, *input.laps, input.lap_options);
    if (r.laps->status != ProfileStatus::kSolved) {
      r.message = r.laps->message;
      return r;
    }
    r.lap_check = replayChecked(vehicle, input.limits, r.laps->profile);
  }
  const LapProfile* laps = r.laps ? &*r.laps : nullptr;
  const ProfileVerification* lap_check = r.lap_check ? &*r.lap_check : nullptr;
  const ProfileVerification* speedup_check = &*r.speedup_check;
  for (const ProfileVerification* c : {speedup_check, lap_check})
    if (c && !c->passed) {
      r.status = ProfileJobStatus::kVerificationFailed;
      r.message = replayFailure(c == speedup_check ? "speed-up profile" : "lap profile", *c, "");
      return r;
    }
  r.json = circleToJson(r.analysis, *r.speedup_check, laps, lap_check);
  r.json["vehicle"] = vehicle.params().name;
  if (input.laps) r.json["laps"] = *input.laps;
  r.status = ProfileJobStatus::kVerified;
  writeOutputs(input.outputs, r.json,
               input.outputs.report_file.empty()
                   ? std::string()
                   : circleReportSvg(r.analysis, vehicle.params().name, laps, lap_check));
  return r;
}

ProfileJobResult profileJob(const PathProblem& problem, const ProfileJobOutputs& outputs) {
  ProfileJobResult r;
  const Vehicle& vehicle = *problem.vehicle;
  r.path = Path::fromPoses(problem.samples, problem.closed, vehicle.lambda(),
                           problem.from_trajectory ? "trajectory.states" : "path.samples");
  const Path& path = *r.path;
  r.verified = solveVerifiedPathProfile(vehicle, path, problem.limits,
                                        problem.from_trajectory ? "trajectory" : "path");
  const ProfileResult& solved = r.verified.solved;
  if (solved.status != ProfileStatus::kSolved) {
    r.message = solved.message;
    return r;
  }
  const SpeedProfile& profile = solved.profile;
  const ProfileVerification& check = r.verified.check;
  if (!check.passed) {
    r.status = ProfileJobStatus::kVerificationFailed;
    r.message = replayFailure("profile", check,
                              check.motion_limits_held ? "" : ", a motion limit exceeded");
    return r;
  }
  // Time share of each binding constraint (by knot intervals).
  for (std::size_t k = 0; k + 1 < profile.t.size(); ++k)
    r.binding_time[profile.active[k] >= 0 ? r.verified.constraint_names[profile.active[k]]
                                          : "none"] += profile.t[k + 1] - profile.t[k];
  r.json = {{"name", problem.name},
            {"vehicle", vehicle.params().name},
            {"samples", path.size()},
            {"closed", problem.closed},
            {"length", path.length()},
            {"limits", limitsToJson(problem.limits)},
            {"method", "discrete reachability"},
            {"min_time", profile.duration()},
            {"peak_rate", *std::max_element(profile.rate.begin(), profile.rate.end())},
            {"binding_time", r.binding_time},
            {"profile", speedProfileToJson(profile)},
            {"verification", verificationToJson(check)},
            {"reaction_margin_added", r.verified.margin_added}};
  r.status = ProfileJobStatus::kVerified;
  writeOutputs(outputs, r.json,
               outputs.report_file.empty()
                   ? std::string()
                   : pathProfileReportSvg("Time-optimal speed profile: " + problem.name + " (" +
                                              vehicle.params().name + ")",
                                          path, profile, problem.limits, check));
  return r;
}

}  // namespace omniplan
