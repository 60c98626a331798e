#pragma once
// The jobs of `omniplan circle` and `omniplan profile` (docs/profiles.md §3, §4): solve, verify
// every profile by re-simulating its voltages, and write the outputs, as planTrajectory and
// writePlanOutputs do for `plan`. Only verified profiles are written; after any other outcome
// nothing is, and existing files at the output paths are left as they were.
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "omniplan/profile/circle_profile.hpp"
#include "omniplan/profile/path_profile.hpp"
#include "omniplan/profile/path_profile_io.hpp"
#include "omniplan/profile/verified_profile.hpp"

namespace omniplan {

enum class ProfileJobStatus {
  kVerified,            // every profile passed its replay; the outputs were written
  kNoProfile,           // no profile exists (`message`)
  kVerificationFailed,  // a profile failed its replay (`message`); nothing was written
};

// Where the outputs go ("" for none).
struct ProfileJobOutputs {
  std::string json_file;    // the JSON object the job's result holds
  std::string report_file;  // the SVG report
};

// Before the work: InputError::option("json_file" / "report_file", "cannot write '<path>': ...")
// when an output cannot be written (checkOutputPath). Creates nothing.
void checkProfileJobOutputs(const ProfileJobOutputs& outputs);

struct CircleJobInput {
  CircleSpec spec;
  ProfileLimits limits;
  CircleAnalysisOptions analysis;
  std::optional<double> laps;  // also the minimum-time rest-to-rest profile for this many laps
  LapProfileOptions lap_options;
  ProfileJobOutputs outputs;
};

struct CircleJobResult {
  ProfileJobStatus status = ProfileJobStatus::kNoProfile;
  std::string message;  // why not kVerified, one line
  CircleAnalysis analysis;
  std::optional<ProfileVerification> speedup_check;  // the replay of analysis.speedup
  std::optional<LapProfile> laps;                    // with input.laps
  std::optional<ProfileVerification> lap_check;      // the replay of laps->profile
  nlohmann::json json;                               // the `circle --json` object (kVerified)
};

// A profile too long (or a speed-up too slow) to run in time is refused as
// InputError::option("radius", ...).
CircleJobResult circleJob(const Vehicle& vehicle, const CircleJobInput& input);

struct ProfileJobResult {
  ProfileJobStatus status = ProfileJobStatus::kNoProfile;
  std::string message;  // why not kVerified, one line
  std::optional<Path> path;
  VerifiedPathProfile verified;
  std::map<std::string, double> binding_time;  // s during which each row binds ("none": none)
  nlohmann::json json;                         // the `profile --json` object (kVerified)
};

// The profile along the problem's path with the problem's limits (solveVerifiedPathProfile).
ProfileJobResult profileJob(const PathProblem& problem, const ProfileJobOutputs& outputs);

}  // namespace omniplan
