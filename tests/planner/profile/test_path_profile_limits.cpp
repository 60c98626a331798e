// Motion limits along a path (docs/profiles.md §2.7): the limit rows against the path geometry,
// closed-form rest-to-rest times (trapezoids), and the replay catching a profile over a cap.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "omniplan/dynamics/model.hpp"
#include "omniplan/profile/path_profile.hpp"
#include "omniplan/profile/path_profile_io.hpp"
#include "planner/profile/profile_fixtures.hpp"
#include "test_support/random_vehicle.hpp"
#include "test_support/run_cli.hpp"

using namespace omniplan;
using test::limitsWith;
using test::paperVehicle;
using test::sCurvePoses;

namespace {

ProfileLimits allCaps(double voltage) {
  ProfileLimits limits = limitsWith(voltage, 1.0, 0.8);
  limits.max_speed = 0.4;
  limits.max_yaw_rate = 1.5;
  limits.max_acceleration = 0.8;
  limits.max_yaw_acceleration = 3.0;
  return limits;
}

}  // namespace

TEST_CASE("motion limit rows equal the caps minus the path's own rates", "[profile][limits]") {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 8; ++trial) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(trial));
    const ProfileLimits limits = allCaps(20.0);
    const ProfileConstraintSet set(vehicle, limits);
    REQUIRE(set.count() == 15 + 1 + 2 + kAccelerationFacets + 2);
    PathPoint point;
    point.pose = Vec3(0.1, -0.2, test::uniform(rng, -3, 3));
    point.d1 = test::randomDirection(rng);
    point.d2 = 2.0 * test::randomDirection(rng);
    const PathVelocityMap map = pathVelocityMap(vehicle, point);
    const PhaseConstraints rows = set.coefficients(map);
    for (int sample = 0; sample < 5; ++sample) {
      const double rate = test::uniform(rng, 0, 3), accel = test::uniform(rng, -5, 5);
      const Vec3 U = pathControls(vehicle, map, rate, accel);
      // The rates from the geometry alone: (ẋ, ẏ, θ̇) = p′ ṡ, (ẍ, ÿ, θ̈) = p′ s̈ + p″ ṡ²; the
      // acceleration of S in the platform frame is R(θ)ᵀ (ẍ, ÿ).
      const Vec3 pose_rate = point.d1 * rate;
      const Vec3 pose_accel = point.d1 * accel + point.d2 * rate * rate;
      const double c = std::cos(point.pose(2)), s = std::sin(point.pose(2));
      const Eigen::Vector2d a_body(c * pose_accel(0) + s * pose_accel(1),
                                   -s * pose_accel(0) + c * pose_accel(1));
      std::vector<double> expected = {0.16 - pose_rate.head<2>().squaredNorm(), 1.5 - pose_rate(2),
                                      1.5 + pose_rate(2)};
      for (int f = 0; f < kAccelerationFacets; ++f) {
        const double angle = 2 * M_PI * f / kAccelerationFacets;
        expected.push_back(0.8 * std::cos(M_PI / kAccelerationFacets) -
                           (std::cos(angle) * a_body(0) + std::sin(angle) * a_body(1)));
      }
      expected.push_back(3.0 - pose_accel(2));
      expected.push_back(3.0 + pose_accel(2));
      for (std::size_t j = 0; j < expected.size(); ++j) {
        const int k = 15 + static_cast<int>(j);
        INFO(set.name(k));
        REQUIRE(rows.rows[k].value(accel, rate) == Approx(expected[j]).margin(1e-8));
      }
      std::array<double, kMaxProfileConstraints> direct{};
      set.values(map.e * rate, U, direct);
      for (int k = 0; k < set.count(); ++k)
        REQUIRE(rows.rows[k].value(accel, rate) ==
                Approx(direct[k]).margin(1e-9 * (1 + std::abs(direct[k]))));
    }
  }
}

TEST_CASE("speed and acceleration caps give the trapezoid time on a straight line",
          "[profile][limits]") {
  const Vehicle& vehicle = paperVehicle();
  std::vector<Vec3> line;
  for (int k = 0; k < 2001; ++k) line.emplace_back(2.0 * k / 2000, 0, 0);
  const Path path = Path::fromPoses(line, false, vehicle.lambda());
  ProfileLimits limits = limitsWith(24.0, 1.0);
  limits.max_speed = 0.3;
  limits.max_acceleration = 0.5;
  const ProfileResult result = PathProfiler(vehicle, path, limits).solve();
  REQUIRE(result.status == ProfileStatus::kSolved);
  // Moving along the platform's x axis, the binding facet is the one normal to it:
  // a_eff = a_max cos(π/M). Rest to rest: L/v + v/a_eff.
  const double a_eff = 0.5 * std::cos(M_PI / kAccelerationFacets);
  const double expected = 2.0 / 0.3 + 0.3 / a_eff;
  REQUIRE(result.profile.duration() == Approx(expected).epsilon(2e-3));
  const ProfileVerification check = verifyProfile(vehicle, limits, result.profile);
  REQUIRE(check.passed);
  REQUIRE(check.max_speed <= 0.3 * 1.01);
  REQUIRE(check.max_speed >= 0.3 * 0.99);  // the cap binds
  REQUIRE(check.max_acceleration <= 0.5 * 1.01);
}

TEST_CASE("yaw rate and yaw acceleration caps give the trapezoid time of a spin",
          "[profile][limits]") {
  const Vehicle& vehicle = paperVehicle();
  std::vector<Vec3> spin;
  for (int k = 0; k < 3001; ++k) spin.emplace_back(0, 0, 3.0 * k / 3000);
  const Path path = Path::fromPoses(spin, false, vehicle.lambda());
  ProfileLimits limits = limitsWith(24.0, 1.0);
  limits.max_yaw_rate = 1.0;
  limits.max_yaw_acceleration = 2.0;
  const ProfileResult result = PathProfiler(vehicle, path, limits).solve();
  REQUIRE(result.status == ProfileStatus::kSolved);
  REQUIRE(result.profile.duration() == Approx(3.0 / 1.0 + 1.0 / 2.0).epsilon(2e-3));
  const ProfileVerification check = verifyProfile(vehicle, limits, result.profile);
  REQUIRE(check.passed);
  REQUIRE(check.max_yaw_rate <= 1.01);
  REQUIRE(check.max_yaw_rate >= 0.99);
  REQUIRE(check.max_yaw_acceleration <= 2.0 * 1.01);
}

TEST_CASE("an S-curve profile honours every cap, and the replay catches one that does not",
          "[profile][limits]") {
  const Vehicle& vehicle = paperVehicle();
  const Path path = Path::fromPoses(sCurvePoses(800), false, vehicle.lambda());
  const ProfileLimits capped = allCaps(24.0);
  ProfileLimits free = capped;
  free.max_speed = free.max_yaw_rate = free.max_acceleration = free.max_yaw_acceleration = {};
  const SpeedProfile fast = PathProfiler(vehicle, path, free).solve().profile;
  const ProfileResult slow = PathProfiler(vehicle, path, capped).solve();
  REQUIRE(slow.status == ProfileStatus::kSolved);
  REQUIRE(slow.profile.duration() > fast.duration());
  const ProfileVerification check = verifyProfile(vehicle, capped, slow.profile);
  INFO("peaks: speed " << check.max_speed << ", yaw rate " << check.max_yaw_rate << ", accel "
                       << check.max_acceleration << ", yaw accel " << check.max_yaw_acceleration);
  REQUIRE(check.passed);
  REQUIRE(check.max_speed <= *capped.max_speed * 1.01);
  REQUIRE(check.max_yaw_rate <= *capped.max_yaw_rate * 1.01);
  REQUIRE(check.max_acceleration <= *capped.max_acceleration * 1.01);
  REQUIRE(check.max_yaw_acceleration <= *capped.max_yaw_acceleration * 1.01);
  // The profile planned without the caps exceeds them, and its replay says so.
  const ProfileVerification over = verifyProfile(vehicle, capped, fast);
  REQUIRE(over.max_speed > *capped.max_speed * 1.01);
  REQUIRE_FALSE(over.motion_limits_held);
  REQUIRE_FALSE(over.passed);
  REQUIRE(verifyProfile(vehicle, free, fast).passed);
}

TEST_CASE("path files carry the caps, and bad caps name their field", "[profile][limits]") {
  const std::string dir = OMNIPLAN_SOURCE_DIR "/maps/paths";
  nlohmann::json j = nlohmann::json::parse(test::readText(dir + "/s_curve.json"));
  j["limits"]["max_speed"] = 0.5;
  j["limits"]["max_yaw_rate"] = nullptr;  // null: no cap
  j["limits"]["max_acceleration"] = 2.0;
  const PathProblem problem = pathProblemFromJson(j, dir);
  REQUIRE(problem.limits.max_speed == 0.5);
  REQUIRE_FALSE(problem.limits.max_yaw_rate);
  REQUIRE(problem.limits.max_acceleration == 2.0);
  REQUIRE_FALSE(problem.limits.max_yaw_acceleration);
  j["limits"]["max_yaw_acceleration"] = -1;
  REQUIRE_THROWS_WITH(pathProblemFromJson(j, dir),
                      "path.limits.max_yaw_acceleration: must be a positive number");
  j["limits"].erase("max_yaw_acceleration");
  j["limits"]["max_jerk"] = 1;
  REQUIRE_THROWS_WITH(pathProblemFromJson(j, dir), Catch::Contains("path.limits.max_jerk"));
  ProfileLimits bad;
  bad.max_speed = 0.0;
  REQUIRE_THROWS_WITH(ProfileConstraintSet(paperVehicle(), bad),
                      "limits.max_speed: must be a positive number");
}
