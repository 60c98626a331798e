#pragma once
// Path files for `omniplan profile` (docs/formats.md §5): poses sampled along a path, the vehicle
// and the limits. A trajectory file is accepted too: its states' poses become the samples.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "omniplan/profile/path_profile.hpp"

namespace omniplan {

struct PathProblem {
  std::string name;
  std::shared_ptr<const Vehicle> vehicle;
  std::vector<Vec3> samples;  // (x, y, θ)
  bool closed = false;        // the path returns from the last sample to the first
  ProfileLimits limits;       // voltage ∞ (none), ε = 0, no friction unless the file says
  bool from_trajectory = false;
};

// {"name"?, "vehicle": file (relative to the path file's folder) or object, "samples":
// [[x, y, θ], …], "closed"?, "limits"?: {"voltage"?: V or null, "reaction_margin"?: N,
// "friction"?: μ or null, "max_speed"?, "max_yaw_rate"?, "max_acceleration"?,
// "max_yaw_acceleration"?: a positive cap or null}}. Errors name the field under "path", e.g.
// "path.samples[3]: ...".
PathProblem pathProblemFromJson(const nlohmann::json& j, const std::string& base_dir);
// Reads a path file, or a trajectory file (recognised by its "states").
PathProblem loadPathProblem(const std::string& file);

}  // namespace omniplan
