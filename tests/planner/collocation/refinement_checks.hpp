#pragma once
// Independent yardsticks for refined trajectories (header-only): the time-optimal path-speed
// profile (omniplan::profile) along a trajectory's own route, and initial routes through given
// waypoints.
#include <algorithm>
#include <cmath>
#include <vector>

#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/profile/path_profile.hpp"
#include "test_collocation_support.hpp"

namespace omniplan::test {

// The map's limits as profile limits (same ε, U_max and μ).
inline ProfileLimits profileLimitsOf(const Map& map) {
  ProfileLimits limits;
  limits.voltage_limit = map.limits.voltage;
  limits.reaction_margin = map.limits.reaction_margin;
  limits.friction = map.limits.friction;
  return limits;
}

// Poses (x, y, θ) of a trajectory, densified by cubic Hermite interpolation in t between knots
// (pose rates from the stored pseudovelocities), `per_interval` samples per knot interval.
// Poses closer than `min_spacing` (m and rad alike) to the last kept one are dropped: the spline
// of Path::fromPoses needs distinct poses, and near rest consecutive samples nearly coincide.
inline std::vector<Vec3> densePoses(const Vehicle& vehicle, const Trajectory& tr,
                                    int per_interval = 8, double min_spacing = 1e-4) {
  std::vector<Vec3> poses{tr.states.front().head<3>()};
  auto keep = [&](const Vec3& pose, bool last) {
    if ((pose - poses.back()).norm() >= min_spacing)
      poses.push_back(pose);
    else if (last)
      poses.back() = pose;  // the route ends exactly at the last knot
  };
  for (std::size_t k = 0; k + 1 < tr.t.size(); ++k) {
    const double h = tr.t[k + 1] - tr.t[k];
    if (!(h > 0)) continue;
    const Vec3 p0 = tr.states[k].head<3>(), p1 = tr.states[k + 1].head<3>();
    const Vec3 d0 = h * poseRate(vehicle, p0(2), Vec3(tr.states[k].tail<3>()));
    const Vec3 d1 = h * poseRate(vehicle, p1(2), Vec3(tr.states[k + 1].tail<3>()));
    for (int j = 1; j <= per_interval; ++j) {
      const double s = double(j) / per_interval, s2 = s * s, s3 = s2 * s;
      const Vec3 pose = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * d0 +
                        (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * d1;
      keep(pose, k + 2 == tr.t.size() && j == per_interval);
    }
  }
  return poses;
}

// Minimum rest-to-rest time along poses (Path::fromPoses, yaw scale Λ) under the map's limits.
inline double profileDuration(const Map& map, const std::vector<Vec3>& poses) {
  const Path path = Path::fromPoses(poses, false, map.vehicle->lambda());
  const ProfileResult result = PathProfiler(*map.vehicle, path, profileLimitsOf(map)).solve();
  REQUIRE(result.status == ProfileStatus::kSolved);
  return result.profile.duration();
}

// The route of a trajectory as stored (knot poses, no densification).
inline std::vector<Vec3> knotPoses(const Trajectory& tr) {
  std::vector<Vec3> poses;
  for (const PlanarState& state : tr.states) poses.push_back(state.head<3>());
  return poses;
}

// A slow "kinodynamic" trajectory along the polyline start → waypoints → goal, `knots_per_leg`
// knots per leg, the course turned linearly to the goal's. Only its route matters to the
// default (retimed) first guess; the controls are zero.
inline Trajectory polylineTrajectory(const Map& map, const std::vector<Eigen::Vector2d>& waypoints,
                                     double duration, int knots_per_leg = 20) {
  std::vector<Eigen::Vector2d> corners{Eigen::Vector2d(map.start.x, map.start.y)};
  corners.insert(corners.end(), waypoints.begin(), waypoints.end());
  corners.emplace_back(map.goal.x, map.goal.y);
  Trajectory tr = kinodynamicTrajectoryOn(map);
  const int legs = static_cast<int>(corners.size()) - 1, knots = legs * knots_per_leg + 1;
  for (int k = 0; k < knots; ++k) {
    const int leg = std::min(k / knots_per_leg, legs - 1);
    const double a = double(k - leg * knots_per_leg) / knots_per_leg, s = double(k) / (knots - 1);
    const Eigen::Vector2d position = (1 - a) * corners[leg] + a * corners[leg + 1];
    PlanarState state;
    state << position, map.start.theta + s * (map.goal.theta - map.start.theta), Vec3::Zero();
    if (k == 0) state.tail<3>() = map.start.v;
    tr.t.push_back(s * duration);
    tr.states.push_back(state);
    tr.controls.push_back(Vec3::Zero());
    tr.reactions.push_back(reactions(*map.vehicle, Vec3(state.tail<3>()), Vec3::Zero()));
  }
  return tr;
}

}  // namespace omniplan::test
