// Cost of the adaptive simulator: ns per accepted integrator step on the paper's Example I
// (and Example II), without events and with the nine no-overturn events; median over
// repetitions.
#include <string>

#include "omniplan/constraints/scenario.hpp"
#include "omniplan/dynamics/model.hpp"
#include "timing.hpp"

using namespace omniplan;
using namespace omniplan::timing;

namespace {

void measureScenario(const std::string& file, const std::string& label) {
  const Scenario scenario = loadScenario(file);
  const ControlLaw control = scenarioControlLaw(scenario);
  const SimulationOptions options = scenarioSimulationOptions(scenario);

  std::size_t steps = 0;
  const Summary plain = measureEach(
      [&] {
        const auto r = simulate(*scenario.vehicle, scenario.initial, 0.0, control, {}, options);
        steps = r.steps;
        doNotOptimize(r.states.back());
      },
      15);
  Summary per_step = plain;
  for (double* x : {&per_step.median, &per_step.min, &per_step.max})
    *x /= static_cast<double>(steps);
  printValue(label + ": accepted steps", static_cast<double>(steps), "");
  printFigure(label + ": simulate, no events", plain, 1e3, "ms");
  printFigure(label + ": per step, no events", per_step, 1e9, "ns");

  std::size_t steps_events = 0;
  const Summary with_events = measureEach(
      [&] {
        const auto r = runScenario(scenario);
        steps_events = r.simulation.steps;
        doNotOptimize(r.events);
      },
      15);
  Summary per_step_events = with_events;
  for (double* x : {&per_step_events.median, &per_step_events.min, &per_step_events.max})
    *x /= static_cast<double>(steps_events);
  printFigure(label + ": runScenario, 9 events", with_events, 1e3, "ms");
  printFigure(label + ": per step, 9 events", per_step_events, 1e9, "ns");
}

}  // namespace

int main() {
  const std::string dir = std::string(OMNIPLAN_SOURCE_DIR) + "/benchmarks/paper/";
  measureScenario(dir + "example1.json", "Example I");
  measureScenario(dir + "example2.json", "Example II");

  // One right-hand-side evaluation (the dopri5 step costs 6 of them plus the interpolation).
  const Vehicle vehicle(paperSymmetricParams());
  SimState state;
  state << 0.1, 0.2, 0.3, 0.3, -0.5, 0.2, 0, 0, 0;
  const Vec3 U(-20, 30, -12);
  const Summary rhs = measurePerCall([&] {
    state(3) += 1e-12;  // keeps the call from being hoisted
    doNotOptimize(stateDerivative(vehicle, state, U));
  });
  printFigure("stateDerivative", rhs, 1e9, "ns");
  return 0;
}
