#include "omniplan/profile/path_profile_io.hpp"

#include <filesystem>

#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

namespace omniplan {

using nlohmann::json;
namespace jf = json_fields;
namespace fs = std::filesystem;
namespace ranges = input_ranges;

namespace {

// The keys of a path file and of its limits (other keys are refused; a new one goes here and in
// docs/formats.md §5).
const jf::KeyList kPathKeys = {"name", "description", "vehicle", "samples", "closed", "limits"};
const jf::KeyList kPathLimitsKeys =
    ranges::limitsKeys({"voltage", "reaction_margin", "friction"});  // and the motion caps

// A pose (x, y, θ) within the accepted coordinates and angles.
Vec3 pose(const json& value, const std::string& path) {
  const Vec3 p = jf::vec3(value, path);
  ranges::inRange(p(0), -ranges::kMaxCoordinate, ranges::kMaxCoordinate, jf::index(path, 0), "m");
  ranges::inRange(p(1), -ranges::kMaxCoordinate, ranges::kMaxCoordinate, jf::index(path, 1), "m");
  ranges::inRange(p(2), -ranges::kMaxAngle, ranges::kMaxAngle, jf::index(path, 2), "rad");
  return p;
}

std::shared_ptr<const Vehicle> pathVehicle(const json& value, const std::string& base_dir) {
  const std::string field = "path.vehicle";
  if (value.is_object()) return std::make_shared<const Vehicle>(vehicleFromJson(value, field));
  if (!value.is_string())
    throw InputError(field, "must be a vehicle file path or a vehicle object");
  fs::path file = value.get<std::string>();
  if (file.is_relative()) file = fs::path(base_dir) / file;
  const std::string name = file.lexically_normal().string();
  try {
    return std::make_shared<const Vehicle>(loadVehicle(name));
  } catch (const InputError& e) {
    // loadVehicle names fields "vehicle.<x>": put them under path.vehicle and name the file.
    const std::string what = e.what();
    const std::string reason = what.substr(e.field().empty() ? 0 : e.field().size() + 2);
    const std::string sub = e.field().size() > 7 ? e.field().substr(7) : "";
    throw InputError(field + sub, sub.empty() ? reason : reason + " (vehicle file '" + name + "')");
  }
}

}  // namespace

PathProblem pathProblemFromJson(const json& j, const std::string& base_dir) {
  const std::string root = "path";
  jf::requireObject(j, root);
  jf::requireKnownKeys(j, root, kPathKeys);
  PathProblem problem;
  problem.name = jf::has(j, "name") ? jf::string(j["name"], "path.name") : "path";
  if (jf::has(j, "description")) jf::string(j["description"], "path.description");
  problem.vehicle = pathVehicle(jf::member(j, root, "vehicle"), base_dir);
  const json& samples = jf::member(j, root, "samples");
  jf::requireArray(samples, "path.samples", 0);
  for (std::size_t k = 0; k < samples.size(); ++k)
    problem.samples.push_back(pose(samples[k], jf::index("path.samples", k)));
  if (jf::has(j, "closed")) problem.closed = jf::boolean(j["closed"], "path.closed");
  if (jf::has(j, "limits")) {
    const json& limits = j["limits"];
    jf::requireObject(limits, "path.limits");
    jf::requireKnownKeys(limits, "path.limits", kPathLimitsKeys);
    if (jf::has(limits, "voltage") && !limits["voltage"].is_null())
      problem.limits.voltage_limit = ranges::voltageLimit(
          jf::number(limits["voltage"], "path.limits.voltage"), "path.limits.voltage", false);
    if (jf::has(limits, "reaction_margin"))
      problem.limits.reaction_margin = ranges::reactionMargin(
          jf::number(limits["reaction_margin"], "path.limits.reaction_margin"), *problem.vehicle,
          "path.limits.reaction_margin");
    if (jf::has(limits, "friction") && !limits["friction"].is_null())
      problem.limits.friction = ranges::friction(
          jf::number(limits["friction"], "path.limits.friction"), "path.limits.friction");
    ranges::readMotionCaps(limits, "path.limits", problem.limits);
  }
  // Checked here so the message names the file's field (Path::fromPoses checks the rest).
  if (problem.samples.size() < 4)
    throw InputError("path.samples",
                     "needs at least 4 poses, has " + std::to_string(problem.samples.size()));
  return problem;
}

PathProblem loadPathProblem(const std::string& file) {
  const json j = jf::readFile(file, "path");
  if (j.is_object() && j.contains("states")) {
    const Trajectory trajectory = readTrajectoryFile(file);
    // Constant voltages per segment (the kinodynamic stage): the path's curvature and heading
    // rate jump at every join, which a path profile can neither traverse nor replay
    // (docs/profiles.md §4).
    if (trajectory.control_interpolation == ControlInterpolation::ZeroOrderHold)
      throw InputError(
          "trajectory.control_interpolation",
          "zero_order_hold controls (a plan --no-refine trajectory) change the voltage "
          "at every segment join, so the path has kinks a profile cannot time; give a "
          "refined trajectory or a path file");
    PathProblem problem;
    problem.name = trajectory.map.empty() ? "trajectory" : trajectory.map;
    problem.vehicle = std::make_shared<const Vehicle>(trajectory.vehicle);
    problem.from_trajectory = true;
    for (const PlanarState& state : trajectory.states) {
      const Vec3 pose = state.head<3>();
      // A trajectory may hold still for a knot or two; the path keeps one sample there.
      if (problem.samples.empty() || (pose - problem.samples.back()).norm() > 1e-9)
        problem.samples.push_back(pose);
    }
    problem.limits.voltage_limit = trajectory.voltage_limit;
    problem.limits.reaction_margin = trajectory.reaction_margin;
    if (problem.samples.size() < 4)
      throw InputError("trajectory.states", "needs at least 4 distinct poses to define a path");
    return problem;
  }
  return pathProblemFromJson(j, fs::path(file).parent_path().string());
}

}  // namespace omniplan
