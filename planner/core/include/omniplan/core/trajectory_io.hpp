#pragma once
// The trajectory file (docs/formats.md §6): the contract between stages, tools and users.
#include <nlohmann/json.hpp>
#include <string>

#include "omniplan/core/trajectory.hpp"

namespace omniplan {

// Every field of the file, in its documented form.
nlohmann::json trajectoryToJson(const Trajectory& trajectory);
// Parses and validates; errors name the field under `path`, e.g. "trajectory.states[3]: ...".
Trajectory trajectoryFromJson(const nlohmann::json& j, const std::string& path = "trajectory");

// "A function that writes one takes a verified trajectory, and nothing else writes one":
// throws std::logic_error unless trajectory.verification["passed"] is true, and InputError when
// the file cannot be written. Atomic (temporary file + rename).
void writeTrajectoryFile(const std::string& path, const Trajectory& trajectory);
Trajectory readTrajectoryFile(const std::string& path);

// "zero_order_hold" / "linear", and back (InputError naming `path` for anything else).
std::string controlInterpolationName(ControlInterpolation interpolation);
ControlInterpolation controlInterpolationFromName(const std::string& name, const std::string& path);

// The LQR weights of a JSON object like the file's feedback.weights (docs/feedback.md §1): each
// member optional (defaults otherwise), each positive; errors name the member under `path`.
TrackingWeights trackingWeightsFromJson(const nlohmann::json& j, const std::string& path);

}  // namespace omniplan
