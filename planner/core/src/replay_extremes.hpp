#pragma once
// The extremes of a replay (ReplayChecks::extremes) as a verification report and a closed-loop
// run both hold them.
#include "omniplan/core/verify.hpp"

namespace omniplan {

// Copies the figures that `Figures` (VerificationReport, ClosedLoopRun) names alike.
template <class Figures>
void copyReplayExtremes(const ReplayExtremes& x, Figures& into) {
  into.min_reaction_margin = x.min_reaction_margin;
  into.min_reaction_margin_time = x.min_reaction_margin_time;
  into.max_voltage = x.max_voltage;
  into.min_clearance = x.min_clearance;
  into.min_friction_margin = x.min_friction_margin;
}

}  // namespace omniplan
