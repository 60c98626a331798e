#pragma once
// Outputs of the profile tools (docs/profiles.md §3.1, §4): the JSON other tools read, and a
// self-contained SVG report (phase plane, reactions, voltages).
#include <nlohmann/json.hpp>
#include <string>

#include "omniplan/profile/circle_profile.hpp"
#include "omniplan/profile/path_profile.hpp"

namespace omniplan {

// Infinite or NaN numbers become null.
nlohmann::json finiteOrNull(double value);

nlohmann::json limitsToJson(const ProfileLimits& limits);
// {"t", "s", "rate", "accel", "poses", "controls", "reactions", "max_rate"} arrays.
nlohmann::json speedProfileToJson(const SpeedProfile& profile);
nlohmann::json verificationToJson(const ProfileVerification& verification);

// The `omniplan circle --json` object: max_steady_rate, accel_interval_at_rest, time_to_95,
// time_to_99, uniform, interval_table, … and with laps min_time, profile, verification.
// `speedup_check` is the replay of analysis.speedup, `lap_check` that of laps->profile.
nlohmann::json circleToJson(const CircleAnalysis& analysis,
                            const ProfileVerification& speedup_check, const LapProfile* laps,
                            const ProfileVerification* lap_check);

// SVG reports. `laps`/`verification` may be null (analysis only).
std::string circleReportSvg(const CircleAnalysis& analysis, const std::string& vehicle_name,
                            const LapProfile* laps, const ProfileVerification* verification);
std::string pathProfileReportSvg(const std::string& title, const Path& path,
                                 const SpeedProfile& profile, const ProfileLimits& limits,
                                 const ProfileVerification& verification);

}  // namespace omniplan
