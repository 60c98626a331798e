#pragma once
// The path profile as `omniplan profile` outputs it (docs/profiles.md §4): solved, verified by
// replay against the requested limits, and re-solved with a larger ε when the replay dips below
// ε between the knots.
#include <string>
#include <vector>

#include "omniplan/profile/path_profile.hpp"

namespace omniplan {

struct VerifiedPathProfile {
  ProfileResult solved;                       // status kNoProfile: no profile at all
  ProfileVerification check;                  // of the last solve, against the requested limits
  std::vector<std::string> constraint_names;  // the profiler's rows (profile.active indexes them)
  double margin_added = 0;                    // ε solved for = requested ε + margin_added [N]
  int attempts = 0;                           // solves made
};

// The discrete profile meets N_i = ε exactly at its knots; the replay of its linearly
// interpolated voltages can dip below ε between them (s_curve at U_max = ∞: −0.013 N). After
// such a failed replay, ε is raised by the shortfall and the profile solved again, at most
// `max_attempts` solves in all. A profile that passes the first time is returned unchanged.
// A profile too long to replay (SimulationError: more samples or steps than allowed) is refused
// as InputError(input, …), `input` naming the file's path ("path" or "trajectory").
VerifiedPathProfile solveVerifiedPathProfile(const Vehicle& vehicle, const Path& path,
                                             const ProfileLimits& limits, const std::string& input,
                                             int max_attempts = 3);

}  // namespace omniplan
