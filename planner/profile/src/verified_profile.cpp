#include "omniplan/profile/verified_profile.hpp"

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/simulate.hpp"

namespace omniplan {

VerifiedPathProfile solveVerifiedPathProfile(const Vehicle& vehicle, const Path& path,
                                             const ProfileLimits& limits, const std::string& input,
                                             int max_attempts) {
  const ProfileVerificationOptions tolerances;
  VerifiedPathProfile out;
  ProfileLimits solve_limits = limits;
  for (out.attempts = 1;; ++out.attempts) {
    const PathProfiler profiler(vehicle, path, solve_limits);
    out.solved = profiler.solve();
    out.constraint_names.clear();
    for (int k = 0; k < profiler.constraintSet().count(); ++k)
      out.constraint_names.push_back(profiler.constraintSet().name(k));
    if (out.solved.status != ProfileStatus::kSolved) return out;
    try {
      out.check = verifyProfile(vehicle, limits, out.solved.profile, tolerances);
    } catch (const SimulationError& e) {
      throw InputError(input, "the profile takes " + std::to_string(out.solved.profile.duration()) +
                                  " s, too long to verify by replay (" + e.what() + ")");
    }
    // Only a reaction shortfall is corrected: a voltage or friction failure is returned as is.
    const double shortfall = -out.check.min_reaction_margin;
    const bool voltage_held =
        out.check.max_voltage <= limits.voltage_limit + tolerances.voltage_tolerance;
    const bool friction_held = !out.check.min_friction_margin ||
                               *out.check.min_friction_margin >= -tolerances.friction_tolerance;
    if (out.check.passed || out.attempts >= max_attempts || !(shortfall > 0) || !voltage_held ||
        !friction_held)
      return out;
    // The dip scales with the profile's speed near the binding knots, so the shortfall itself,
    // doubled, leaves room for the slightly slower profile's own dip.
    out.margin_added += 2 * shortfall;
    solve_limits.reaction_margin = limits.reaction_margin + out.margin_added;
  }
}

}  // namespace omniplan
