#pragma once
// A refined trajectory without a planner, for the tests of the closed loop, the sampler and the
// controller: the open-loop response of the paper's vehicle to smooth voltages, and a map around
// it.
#include <cmath>
#include <memory>

#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/simulate.hpp"

namespace omniplan::test_support {

// The open-loop response of the paper's vehicle to smooth voltages, knots every 50 ms, as a
// refined trajectory with linear controls; and an open map around it with its start and end.
struct Fixture {
  Trajectory trajectory;
  Map map;
};

inline Fixture motion() {
  Fixture f;
  Trajectory& tr = f.trajectory;
  tr.map = "test";
  tr.vehicle = paperSymmetricParams();
  tr.vehicle.com_offset = 0.01;
  tr.stage = "refined";
  tr.control_interpolation = ControlInterpolation::Linear;
  tr.reaction_margin = 1;
  tr.voltage_limit = 40;
  const Vehicle vehicle(tr.vehicle);
  for (int k = 0; k <= 50; ++k) {
    const double t = 0.05 * k;
    tr.t.push_back(t);
    // Ramps to rest at the end: U ∝ sin(π t / T) shapes.
    const double s = std::sin(kPi * t / 2.5);
    tr.controls.push_back(Vec3(8 * s * std::cos(1.1 * t), -6 * s, 5 * s * std::sin(2.3 * t)));
  }
  SimulationOptions open;
  open.t_end = tr.t.back();
  open.breakpoints = tr.t;
  const SimulationResult run =
      simulate(vehicle, SimState::Zero(), 0, tableControl(tr.t, tr.controls, false), {}, open);
  for (double t : tr.t) {
    const auto j = static_cast<std::size_t>(std::lround(t / open.sample_interval));
    tr.states.push_back(run.states[j].head<6>());
    tr.reactions.push_back(reactions(vehicle, run.states[j].segment<3>(3), run.controls[j]));
  }
  tr.feedback = computeFeedback(tr, TrackingWeights{}, 0);

  Map& m = f.map;
  m.name = "test";
  m.vehicle = std::make_shared<const Vehicle>(vehicle);
  m.bounds_min = Eigen::Vector2d(-20, -20);
  m.bounds_max = Eigen::Vector2d(20, 20);
  m.start = {tr.states[0](0), tr.states[0](1), tr.states[0](2), tr.states[0].tail<3>()};
  const PlanarState& end = tr.states.back();
  m.goal.x = end(0);
  m.goal.y = end(1);
  m.goal.theta = end(2);
  m.goal.stop = false;
  m.limits.voltage = 40;
  m.limits.reaction_margin = 1;
  return f;
}

}  // namespace omniplan::test_support
