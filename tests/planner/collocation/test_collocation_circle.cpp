// Cross-check of two independent optimisers: the collocation refinement held on the
// tangent-heading circle, and the exact phase-plane lap profile (circle_profile.hpp), find the
// same minimum rest-to-rest lap time.
#include <catch2/catch.hpp>
#include <cmath>

#include "omniplan/collocation/collocation_circle.hpp"
#include "omniplan/profile/circle_profile.hpp"
#include "planner/profile/profile_fixtures.hpp"

using namespace omniplan;

TEST_CASE("collocation on the tangent-heading circle finds the lap profile's minimum time",
          "[planner][collocation][circle]") {
  const Vehicle& vehicle = test::paperVehicle();
  CircleLapOptions options;
  options.radius = 1.0;
  options.laps = 1.0;
  options.limits.voltage = 48;
  options.limits.reaction_margin = 1.0;
  options.refinement.intervals = 60;
  const RefinementResult laps = refineCircleLaps(vehicle, options);
  INFO(laps.ipopt_status << " " << laps.message);
  REQUIRE(laps.success());
  REQUIRE(laps.verification.passed);

  // The collocation may stop inside the goal tolerance: compare at the orbit angle it reached
  // (the course, which equals the orbit angle on this circle).
  const double reached = laps.trajectory.states.back()(2);
  const double reached_laps = reached / (2 * 3.14159265358979323846);
  CHECK(reached_laps == Approx(1.0).margin(0.01));
  CircleSpec spec;
  spec.radius = options.radius;
  spec.heading = CircleHeading::Tangent;
  const double profile_time =
      minimumLapTime(vehicle, spec, test::limitsWith(48.0, 1.0), reached_laps);
  const double collocation_time = laps.trajectory.duration();
  INFO("collocation " << collocation_time << " s, profile " << profile_time << " s for "
                      << reached_laps << " laps");
  CHECK(std::abs(collocation_time - profile_time) <= 0.01 * profile_time);
  // The profile is the exact optimum of the (slightly looser) continuous problem.
  CHECK(collocation_time >= profile_time * (1 - 1e-3));
}
