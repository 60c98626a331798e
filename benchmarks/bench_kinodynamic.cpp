// Kinodynamic planner benchmark (not a test): per map and planner, over seeds 1..N, the number
// of runs that found a trajectory, how many of those pass the built-in dense verification, the
// median time to the first solution and the median trajectory duration.
//
//   bench_kinodynamic [--maps slalom,pillar,...] [--planners SST,RRT,KPIECE1,EST,PDST]
//                     [--seeds N] [--time-limit S]
//
// Runs are in-process, one after the other: planKinodynamic re-seeds OMPL for every run, so a
// run's result depends on its seed only (unless its time limit was hit). The refinement stage is
// not part of this benchmark (see `omniplan bench`). First: the cost of one propagation step.
#include <algorithm>
#include <cmath>
#include <fmt/core.h>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "arguments.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "omniplan/kinodynamic/kinodynamic_model.hpp"
#include "timing.hpp"

using namespace omniplan;

namespace {

std::string cell(const std::vector<double>& values, int runs) {
  if (values.empty()) return "-";
  std::string s = fmt::format("{:.2f}", timing::median(values));
  if (static_cast<int>(values.size()) < runs) s += " (of " + std::to_string(values.size()) + ")";
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> maps = {"open_field", "pillar",    "slalom",
                                   "corridor",   "cluttered", "hairpin"};
  std::vector<std::string> planners = kinodynamicPlannerNames();
  int seeds = 5;
  double time_limit = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--maps")
      maps = bench_args::splitList(value);
    else if (flag == "--planners")
      planners = bench_args::splitList(value);
    else if (flag == "--seeds")
      seeds = std::atoi(value.c_str());
    else if (flag == "--time-limit")
      time_limit = std::atof(value.c_str());
    else {
      std::fprintf(stderr, "bench_kinodynamic: unknown option %s\n", flag.c_str());
      return 2;
    }
  }
  try {
    {
      // One OMPL propagation step: the state propagator's call, RK4 sub-steps with the margins
      // (reactions, voltages, clearance) at every sub-step end, as the validity check needs them.
      const Map map = loadMap(resolveMapFile(maps.front()));
      const KinodynamicOptions defaults;
      const KinodynamicModel model(map, defaults.substep);
      PlanarState state;
      state << map.start.x, map.start.y, map.start.theta, 0.3, -0.2, 0.1;
      const Vec3 U(6.0, -4.0, 2.0);
      MotionMargins margins;
      const timing::Summary step = timing::measurePerCall([&] {
        const PlanarState next = model.propagate(state, U, defaults.propagation_step, &margins);
        timing::doNotOptimize(next);
        timing::doNotOptimize(margins);
      });
      timing::printFigure(
          fmt::format("propagation step, {} ({:.3f} s, RK4 sub-steps of {:.3f} s, margins at each)",
                      maps.front(), defaults.propagation_step, defaults.substep),
          step, 1e9, "ns");
      std::printf("\n");
    }
    std::printf(
        "| map | planner | solved | verified | median time to first solution [s] | "
        "median duration [s] | median search time [s] |\n");
    std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
    std::fflush(stdout);
    for (const std::string& map_name : maps) {
      const Map map = loadMap(resolveMapFile(map_name));
      for (const std::string& planner : planners) {
        std::vector<double> first, duration, search;
        int solved = 0, verified = 0;
        for (int seed = 1; seed <= seeds; ++seed) {
          KinodynamicOptions options;
          options.planner = planner;
          options.seed = static_cast<unsigned long>(seed);
          options.time_limit = time_limit;
          const KinodynamicResult r = planKinodynamic(map, options);
          search.push_back(r.planning_time);
          bool passed = false;
          const bool solved_here = r.status == KinodynamicStatus::kSolved;
          if (solved_here) {
            ++solved;
            first.push_back(r.first_solution_time);
            duration.push_back(r.trajectory.duration());
            const VerificationReport v = verifyTrajectory(map, r.trajectory);
            passed = v.passed;
            verified += passed;
          }
          std::fprintf(stderr,
                       "%s %s seed %d: %s, first %.2f s, search %.2f s, duration %.2f s, "
                       "%lu iterations%s\n",
                       map.name.c_str(), r.planner.c_str(), seed,
                       solved_here ? (passed ? "verified" : "VERIFICATION FAILED") : "no solution",
                       r.first_solution_time, r.planning_time,
                       solved_here ? r.trajectory.duration() : 0.0, r.iterations,
                       r.stopped_by_time_limit ? " (time limit)" : "");
        }
        std::printf("| %s | %s | %d/%d | %d/%d | %s | %s | %s |\n", map.name.c_str(),
                    planner.c_str(), solved, seeds, verified, solved, cell(first, seeds).c_str(),
                    cell(duration, seeds).c_str(), cell(search, seeds).c_str());
        std::fflush(stdout);
      }
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "bench_kinodynamic: %s\n", e.what());
    return 1;
  }
  return 0;
}
