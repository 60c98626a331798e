#pragma once
// The `plan --json` summary (docs/formats.md §7.4): its writer and its reader side by side, so
// that `omniplan bench`, which reads what `omniplan plan` printed, cannot drift from it.
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "omniplan/planner/plan.hpp"

namespace omniplan {

// The summary of one run, as `omniplan plan --json` prints it: `out` and `report` are the files
// writePlanOutputs wrote (null when it wrote none).
nlohmann::json toJson(const PlanResult& result, const PlanOptions& options,
                      const PlanOutputs& outputs);

// One candidate route of the summary's "routes" (docs/formats.md §7.4).
struct CandidateSummary {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  int index = -1;
  unsigned long seed = 0;
  std::string source =
      "ompl";                 // "ompl" (the search of `seed`), "visibility-graph" or "grid-search"
  std::string signature;      // homotopy signature ("" when unsolved)
  double search_time = kNaN;  // s, wall
  double kinodynamic_duration = kNaN;  // s, when solved
  double refine_time = kNaN;           // s, wall, when refined
  double refined_duration = kNaN;      // s, when verified
  bool verified = false;               // refined, and the refined trajectory passed
  std::string failure;                 // why it has no verified refinement ("" when it has)
  bool chosen = false;
};

// What the benchmark takes from a summary.
struct PlanSummary {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool solved = false;                   // planner.solved: an exact solution
  bool approximate = false;              // only an approximate one
  double time = kNaN;                    // s to the first exact solution, or spent without one
  double kinodynamic_duration = kNaN;    // s, of the search's trajectory
  double path_length = kNaN;             // m
  long segments = -1;                    // control segments
  double min_margin_kinodynamic = kNaN;  // min N_i − ε [N] of the search's trajectory
  bool kinodynamic_verified = false;     // it passed the built-in verification
  bool refinement_ran = false;
  bool refinement_success = false;
  std::string ipopt_status = "not run";
  std::string refinement_message;  // why the refinement failed
  double refinement_time = kNaN;   // s, wall
  double refined_duration = kNaN;  // s, when it succeeded
  double min_margin_refined = kNaN;
  bool refined_verified = false;             // the refined trajectory passed its verification
  std::vector<CandidateSummary> candidates;  // every route candidate (none in older summaries)
  int chosen = -1;                           // index of the chosen one
};

// Throws std::runtime_error naming the member when the summary is malformed, or claims a
// success without the numbers that back it.
PlanSummary readPlanSummary(const nlohmann::json& summary);

}  // namespace omniplan
