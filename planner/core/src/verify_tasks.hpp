#pragma once
// The task checks of dense verification (docs/planning.md §5, docs/formats.md §2.3): every
// motion limit, heading rule and keep-in polygon at every replayed sample, and each waypoint
// passed in order within its tolerance. Private to the core stage (verify.cpp calls it).
#include <vector>

#include "omniplan/core/verify.hpp"

namespace omniplan {

// Adds the task figures to `report` and the failing episodes to `episodes`.
void checkTasks(const Map& map, const Trajectory& trajectory, const Replay& replay,
                const VerificationOptions& options, VerificationReport& report,
                std::vector<Violation>& episodes);

}  // namespace omniplan
