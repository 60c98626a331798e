// Links against the installed omniplan::profile alone (no OMPL, no Ipopt) and prints the
// minimum time along a path file.
#include <cstdio>
#include <omniplan/profile/path_profile.hpp>
#include <omniplan/profile/path_profile_io.hpp>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const omniplan::PathProblem problem = omniplan::loadPathProblem(argv[1]);
  const omniplan::Vehicle& vehicle = *problem.vehicle;
  const omniplan::Path path =
      omniplan::Path::fromPoses(problem.samples, problem.closed, vehicle.lambda(), "path.samples");
  const omniplan::PathProfiler profiler(vehicle, path, problem.limits);
  const omniplan::ProfileResult result = profiler.solve();
  if (result.status != omniplan::ProfileStatus::kSolved) return 3;
  std::printf("%.6f\n", result.profile.duration());
  return result.profile.duration() > 0 ? 0 : 1;
}
