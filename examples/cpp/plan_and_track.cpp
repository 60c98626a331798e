// Plans a map, writes the trajectory file, and runs the file's tracking controller at 100 Hz
// against a simulated vehicle 10 % heavier than the plan's: what a robot's software does with
// omniplan. Usage: plan_and_track MAP.json [OUT.json], e.g. the shipped
// maps/robust/open_field.json, whose uncertainty block covers the heavier vehicle (a nominal
// plan sits on N_i = ε and tips it). Exit 0 when the plan is verified and the perturbed vehicle
// keeps every wheel on the ground.
#include <cstdio>
#include <string>

#include "omniplan/core/map_io.hpp"
#include "omniplan/core/tracking_controller.hpp"
#include "omniplan/core/trajectory_sampler.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/simulate.hpp"
#include "omniplan/planner/plan.hpp"

namespace {

struct Tracking {
  double max_position_error = 0;  // m
  double min_reaction = 1e9;      // N, min over the loop's steps and the wheels
  int steps = 0;
};

// The controller at `rate` Hz against `vehicle`: each command held for one period, the state
// measured exactly at each step (the vehicle's centre of mass is the plan's).
Tracking track(const omniplan::Trajectory& trajectory, const omniplan::Vehicle& vehicle,
               double rate) {
  using namespace omniplan;
  const double period = 1 / rate;
  const TrajectorySampler sampler(trajectory);
  const TrackingController controller(trajectory, period);
  SimState state = SimState::Zero();
  state.head<6>() = trajectory.states.front();
  SimulationOptions hold;
  Tracking out;
  for (double t = sampler.startTime(); t < sampler.endTime(); t += period) {
    const Vec3 U = controller.voltages(t, state.head<6>());
    const Vec3 N = reactions(vehicle, state.segment<3>(3), U);
    out.min_reaction = std::min(out.min_reaction, N.minCoeff());
    hold.t_end = t + period;
    hold.sample_interval = period;
    state = simulate(vehicle, state, t, constantControl(U), {}, hold).states.back();
    const Eigen::Vector2d reference = sampler.sample(t + period).state.head<2>();
    out.max_position_error = std::max(out.max_position_error, (state.head<2>() - reference).norm());
    ++out.steps;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: plan_and_track MAP.json [OUT.json]\n");
    return 2;
  }
  try {
    const omniplan::Map map = omniplan::loadMap(argv[1]);
    omniplan::PlanOptions options;
    options.seed = 1;
    const omniplan::PlanResult result = omniplan::planTrajectory(map, options);
    if (result.status != omniplan::PlanStatus::kVerified) {
      std::fprintf(stderr, "no verified plan: %s\n", result.message.c_str());
      return 3;
    }
    const std::string out = argc == 3 ? argv[2] : "trajectory.json";
    omniplan::writePlanOutputs(map, result, {out, ""});
    const omniplan::Trajectory& tr = result.trajectory;
    std::printf("plan: %s, %s, %.3f s, %zu knots, min N_i - eps %.4f N; written to %s\n",
                map.name.c_str(), tr.stage.c_str(), tr.duration(), tr.t.size(),
                result.verification.min_reaction_margin, out.c_str());

    omniplan::VehicleParams heavier = tr.vehicle;
    heavier.mass *= 1.1;
    const Tracking run = track(tr, omniplan::Vehicle(heavier), 100);
    std::printf(
        "100 Hz controller, mass +10 %%: %d steps, max position error %.2f mm, min N_i %.3f N\n",
        run.steps, 1e3 * run.max_position_error, run.min_reaction);
    if (run.min_reaction > 0) return 0;
    std::fprintf(stderr,
                 "a wheel lifts (N_i < 0): plan with an uncertainty block that covers the vehicle "
                 "(a map's \"uncertainty\", e.g. maps/robust/*.json)\n");
    return 4;
  } catch (const omniplan::InputError& e) {
    std::fprintf(stderr, "plan_and_track: %s\n", e.what());
    return 1;
  }
}
