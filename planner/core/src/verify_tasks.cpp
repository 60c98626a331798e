#include "verify_tasks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "omniplan/constraints/heading_rule.hpp"
#include "omniplan/constraints/keep_in.hpp"
#include "omniplan/constraints/motion_limits.hpp"
#include "omniplan/dynamics/angles.hpp"

namespace omniplan {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double distanceTo(const MapWaypoint& w, const PlanarState& s) {
  return std::hypot(s(0) - w.x, s(1) - w.y);
}

// The replay sample of each waypoint's passage: the trajectory's own waypoint_times when it has
// one per waypoint (the knots the planner put them at), else found in the replay, in order: the
// closest approach during the first visit of the tolerance disk after the previous passage (or,
// when the disk is never entered, the closest approach after it).
std::vector<std::size_t> passageSamples(const Map& map, const Trajectory& tr,
                                        const Replay& replay) {
  const std::size_t n = replay.t.size();
  std::vector<std::size_t> samples;
  if (tr.waypoint_times.size() == map.waypoints.size()) {
    for (double t : tr.waypoint_times) {
      const auto it = std::lower_bound(replay.t.begin(), replay.t.end(), t - 1e-12);
      samples.push_back(std::min<std::size_t>(it - replay.t.begin(), n - 1));
    }
    return samples;
  }
  std::size_t from = 0;
  for (const MapWaypoint& w : map.waypoints) {
    std::size_t best = from;
    double best_distance = kInf;
    bool inside = false;
    for (std::size_t j = from; j < n; ++j) {
      const double d = distanceTo(w, replay.states[j]);
      if (inside && d > w.position_tolerance) break;  // the first visit is over
      if (d <= w.position_tolerance) inside = true;
      if (d < best_distance) {
        best_distance = d;
        best = j;
      }
    }
    samples.push_back(best);
    from = best;
  }
  return samples;
}

}  // namespace

void checkTasks(const Map& map, const Trajectory& tr, const Replay& replay,
                const VerificationOptions& options, VerificationReport& report,
                std::vector<Violation>& episodes) {
  const Vehicle& vehicle = *map.vehicle;
  report.tasks_checked = true;
  TaskFigures& figures = report.tasks;

  // Waypoints: in order, each within its tolerance, at rest where `stop`.
  const std::vector<std::size_t> passages = passageSamples(map, tr, replay);
  for (std::size_t k = 0; k < map.waypoints.size(); ++k) {
    const MapWaypoint& w = map.waypoints[k];
    const std::size_t j = passages[k];
    const double t = replay.t[j];
    const PlanarState& s = replay.states[j];
    figures.waypoint_times.push_back(t);
    const double position_excess = distanceTo(w, s) - w.position_tolerance;
    figures.max_waypoint_position_excess =
        std::max(figures.max_waypoint_position_excess, position_excess);
    if (position_excess > 0)
      episodes.push_back({t, ViolationKind::kWaypoint, position_excess, t, t});
    if (k > 0 && !(t > figures.waypoint_times[k - 1]))
      episodes.push_back({t, ViolationKind::kWaypointOrder, 1, t, t});
    if (w.theta) {
      const double theta_excess = angularDistance(s(2), *w.theta) - w.theta_tolerance;
      if (theta_excess > 0)
        episodes.push_back({t, ViolationKind::kWaypointTheta, theta_excess, t, t});
    }
    if (w.stop) {
      const double stop_excess =
          std::max(std::hypot(s(3), s(4)) - options.stop_speed_tolerance,
                   std::abs(s(5)) / vehicle.lambda() - options.stop_yaw_rate_tolerance);
      if (stop_excess > 0) episodes.push_back({t, ViolationKind::kWaypointStop, stop_excess, t, t});
    }
  }

  // Every sample: motion limits, the segment's heading rule and keep-in polygons. A sample at
  // a passage time belongs to the segment that ends there.
  const MotionLimits& limits = map.limits.motion;
  const double limit_tolerance[kMotionLimitKinds] = {
      options.speed_tolerance, options.yaw_rate_tolerance, options.acceleration_tolerance,
      options.yaw_acceleration_tolerance};
  const ViolationKind limit_kind[kMotionLimitKinds] = {
      ViolationKind::kSpeed, ViolationKind::kYawRate, ViolationKind::kAcceleration,
      ViolationKind::kYawAcceleration};
  std::vector<ViolationEpisodes> limit_tracks;
  for (int k = 0; k < kMotionLimitKinds; ++k) limit_tracks.emplace_back(limit_kind[k], &episodes);
  ViolationEpisodes heading_track(ViolationKind::kHeading, &episodes);
  ViolationEpisodes keep_in_track(ViolationKind::kKeepIn, &episodes);
  std::vector<KeepInCondition> keep_in;
  for (std::size_t s = 0; s < segmentCount(map); ++s)
    keep_in.emplace_back(vehicle.params().footprint_radius, segmentKeepIn(map, s));

  std::size_t segment = 0;
  for (std::size_t j = 0; j < replay.t.size(); ++j) {
    const double t = replay.t[j];
    while (segment < passages.size() && t > replay.t[passages[segment]]) ++segment;
    const PlanarState& s = replay.states[j];
    const Vec3 pose = s.head<3>(), v = s.tail<3>();
    const Vec3& U = replay.controls[j];
    for (int k = 0; k < kMotionLimitKinds; ++k) {
      const auto kind = static_cast<MotionLimitKind>(k);
      const double q = motionQuantity(vehicle, kind, v, U);
      if (q > figures.peak[k]) {
        figures.peak[k] = q;
        figures.peak_time[k] = t;
      }
      if (const std::optional<double> max = motionLimitValue(limits, kind))
        limit_tracks[k].sample(t, q - *max, limit_tolerance[k]);
    }
    const HeadingRule& rule = segmentHeading(map, segment);
    if (rule.kind != HeadingRuleKind::kFree) {
      const double excess = headingError(rule, pose, v) - rule.tolerance;
      if (excess > figures.max_heading_excess) {
        figures.max_heading_excess = excess;
        figures.max_heading_excess_time = t;
      }
      heading_track.sample(t, excess, options.heading_tolerance);
    }
    if (!keep_in[segment].empty()) {
      const double margin = keep_in[segment].value(s.head<2>()).value;
      if (margin < figures.min_keep_in_margin) {
        figures.min_keep_in_margin = margin;
        figures.min_keep_in_margin_time = t;
      }
      keep_in_track.sample(t, -margin, options.clearance_tolerance);
    }
  }
  for (ViolationEpisodes& track : limit_tracks) track.close();
  heading_track.close();
  keep_in_track.close();
}

}  // namespace omniplan
