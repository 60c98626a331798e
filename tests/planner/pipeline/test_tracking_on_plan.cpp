// The tracking controller on a robot's loop: stepped at 1 kHz along a refined plan (voltages held
// for each 1 ms step, the exact vehicle simulated between steps), it tracks the reference to 1 mm
// and ends at the goal; the sampler reads the same reference the controller tracks.
#include <catch2/catch.hpp>

#include "omniplan/core/map_io.hpp"
#include "omniplan/core/tracking_controller.hpp"
#include "omniplan/core/trajectory_sampler.hpp"
#include "omniplan/planner/plan.hpp"

using namespace omniplan;

TEST_CASE("controller at 1 kHz along a refined plan tracks to 1 mm with the exact vehicle",
          "[controller][pipeline]") {
  const Map map = loadMap(resolveMapFile("open_field"));
  PlanOptions options;
  options.jobs = 1;
  const PlanResult result = planTrajectory(map, options);
  REQUIRE(result.status == PlanStatus::kVerified);
  REQUIRE(result.trajectory.stage == "refined");
  const Trajectory& tr = result.trajectory;
  constexpr double kStep = 1e-3;  // s: the loop's period
  const TrajectorySampler sampler(tr);
  const TrackingController controller(tr, kStep);
  const Vehicle vehicle(tr.vehicle);

  SimState state = SimState::Zero();
  state.head<6>() = tr.states.front();
  SimulationOptions hold;
  double max_error = 0, t = tr.t.front();
  std::size_t steps = 0, saturated = 0;
  while (t < tr.t.back()) {
    const TrackingCommand command = controller.command(t, state.head<6>());
    saturated += command.saturated ? 1 : 0;
    const double next = std::min(t + kStep, tr.t.back());
    hold.t_end = next;
    hold.sample_interval = next - t;
    state = simulate(vehicle, state, t, constantControl(command.voltages), {}, hold).states.back();
    t = next;
    ++steps;
    max_error = std::max(max_error, (state.head<2>() - sampler.sample(t).state.head<2>()).norm());
  }
  INFO("steps " << steps << ", max position error " << max_error << " m, saturated " << saturated);
  CHECK(steps >= static_cast<std::size_t>(tr.duration() / kStep));
  CHECK(max_error <= 1e-3);
  CHECK((state.head<2>() - Eigen::Vector2d(map.goal.x, map.goal.y)).norm() <=
        map.goal.position_tolerance);
}
