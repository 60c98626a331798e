#pragma once
// What the `plan` pipeline's sources share: the candidate rules and texts (plan_choice.cpp).
#include <cstdio>
#include <limits>
#include <string>

#include "omniplan/planner/plan.hpp"

namespace omniplan {

// The skip reason of a search that had no time left.
inline const char* const kNoSearchTime = "the search time limit was used up";
// A candidate's duration when it is no choice.
constexpr double kNoDuration = std::numeric_limits<double>::infinity();

inline std::string fixed(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", value);
  return buffer;
}

// The candidate's refined trajectory is an answer: verified (refined()) and, with an uncertainty
// block, held at every corner vehicle of the box and in the closed-loop robust verification.
bool keepsRefinement(const RouteCandidate& candidate);

// Fills the result from its candidates (docs/planning.md §1.2): bestCandidate, else the first
// solved search (its verification failed), else the "no answer" status and message.
void choose(PlanResult& result, const PlanOptions& options, bool robust_required);

}  // namespace omniplan
