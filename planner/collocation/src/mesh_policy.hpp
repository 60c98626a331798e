#pragma once
// What the next mesh round does after a refined trajectory failed verification
// (docs/planning.md §4): which intervals to bisect, how far to tighten the node margins, or
// whether to solve again from the first guess with every obstacle. A pure decision on the
// round's outcome, so it can be tested on hand-made verification reports.
#include <set>
#include <vector>

#include "collocation_problem.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/core/verify.hpp"

namespace omniplan {

// What the failed round left behind.
struct MeshRoundOutcome {
  const CollocationSetup& setup;           // the round's mesh, node margins, clearance rows
  const VerificationReport& verification;  // of `candidate`
  const Trajectory& candidate;             // as written: every knot and midpoint
  double duration;                         // T solved for
  std::vector<double> replay_errors;       // per interval (intervalReplayErrors)
};

struct MeshDecision {
  // A clearance violation where an obstacle near it had no clearance rows: the answer may run
  // through it. Solve again from the first guess and mesh, with every obstacle.
  bool restart_with_every_obstacle = false;
  std::set<int> bisect;  // otherwise: the intervals to split (never empty)
  // The next round's node margins (raised by the excess after violations between nodes).
  double reaction_margin_extra = 0, friction_margin_extra = 0, clearance_margin = 0;
};

MeshDecision decideNextMesh(const Map& map, const MeshRoundOutcome& round);

// The obstacles that get clearance rows at each point (numbered as in CollocationSetup): those
// that come within `window` of the footprint along the guess near that point, a fifth of the
// points either side, since the optimum retimes the route.
std::vector<std::vector<int>> nearbyObstacles(const Map& map, const CollocationGuess& guess,
                                              double window);

}  // namespace omniplan
