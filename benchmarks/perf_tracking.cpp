// Per-call cost of the controller interfaces (docs/feedback.md §7) on the refined open_field plan:
// TrajectorySampler::sample, TrackingController::command without and with a loop period (the
// mean U_ff), at random times with a measured state off the reference; medians over repetitions.
#include <cstdio>
#include <random>
#include <vector>

#include "omniplan/core/map_io.hpp"
#include "omniplan/core/tracking_controller.hpp"
#include "omniplan/core/trajectory_sampler.hpp"
#include "omniplan/planner/plan.hpp"
#include "timing.hpp"

using namespace omniplan;
using namespace omniplan::timing;

int main() {
  PlanOptions options;
  options.jobs = 1;
  const PlanResult result =
      planTrajectory(loadMap(std::string(OMNIPLAN_SOURCE_DIR) + "/maps/open_field.json"), options);
  if (result.status != PlanStatus::kVerified || !result.trajectory.feedback) {
    std::fprintf(stderr, "perf_tracking: open_field did not give a refined plan\n");
    return 1;
  }
  const Trajectory& tr = result.trajectory;
  const TrajectorySampler sampler(tr);
  const TrackingController law(tr), at_1khz(tr, 1e-3);
  constexpr unsigned kCount = 1024;  // power of two: the index wraps with a mask
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> time(tr.t.front(), tr.t.back()), error(-0.01, 0.01);
  std::vector<double> times;
  std::vector<Vec6> measured;
  for (unsigned j = 0; j < kCount; ++j) {
    times.push_back(time(rng));
    Vec6 x = sampler.sample(times.back()).state;
    for (int i = 0; i < 6; ++i) x(i) += error(rng);
    measured.push_back(x);
  }
  unsigned k = 0;
  auto next = [&k] { return (k++) & (kCount - 1); };
  std::printf("open_field refined plan: %zu knots, %.3f s\n", tr.t.size(), tr.duration());
  printFigure("TrajectorySampler::sample",
              measurePerCall([&] { doNotOptimize(sampler.sample(times[next()])); }), 1e9, "ns");
  printFigure("TrackingController::command (period 0)", measurePerCall([&] {
                const unsigned i = next();
                doNotOptimize(law.command(times[i], measured[i]));
              }),
              1e9, "ns");
  printFigure("TrackingController::command (period 1 ms)", measurePerCall([&] {
                const unsigned i = next();
                doNotOptimize(at_1khz.command(times[i], measured[i]));
              }),
              1e9, "ns");
  printFigure("TrackingController::voltages (period 0)", measurePerCall([&] {
                const unsigned i = next();
                doNotOptimize(law.voltages(times[i], measured[i]));
              }),
              1e9, "ns");
  return 0;
}
