#pragma once
// The whole `omniplan plan` job as one call (docs/planning.md §1): kinodynamic search (OMPL), the
// dense verification of its trajectory, refinement (collocation) of a verified one only, the
// kinodynamic trajectory kept when the refinement fails. Plain input and output structs; the
// outputs are written by writePlanOutputs, and only for a verified result.
#include <functional>
#include <optional>
#include <string>

#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"

namespace omniplan {

struct PlanOptions {
  std::string planner = "SST";       // SST, RRT, KPIECE1, EST, PDST (any case)
  double time_limit = 30;            // s, wall clock of the search
  unsigned long seed = 1;            // same seed, same result (docs/planning.md §3.1)
  unsigned long max_iterations = 0;  // deterministic cap on planner iterations (0: none)
  bool refine = true;                // run the collocation refinement
  int intervals = 100;               // collocation intervals K
  double refine_time_limit = 120;    // s, wall clock of the whole refinement
  ReactionConstraintKind condition = ReactionConstraintKind::Exact;  // in the refinement
  LinearSolverKind linear_solver = LinearSolverKind::Ldlt;      // of the refinement's KKT systems
  InitialGuessKind initial_guess = InitialGuessKind::Shortcut;  // the refinement's first guess
  // Replaces the map's "uncertainty" block when set (`plan --uncertainty`, docs/robust.md §1).
  std::optional<ParameterUncertainty> uncertainty;
  // Of both trajectories' checks (the refinement's rounds too); the defaults are docs/planning.md
  // §5.1's.
  VerificationOptions verification;
  // Progress, on the calling thread: of the search, when the refinement starts, of the refinement.
  std::function<void(const KinodynamicProgress&)> search_progress;
  std::function<void()> refinement_started;
  std::function<void(const RefinementProgress&)> refinement_progress;
};

// The "no answer" convention (docs/planning.md §1.1): a status, never an exception. Exceptions
// are for bad input (InputError) and bugs.
enum class PlanStatus {
  kVerified,            // `trajectory` passed its dense verification: the answer
  kNoSolution,          // the search reached no goal within its limits
  kVerificationFailed,  // the search's trajectory failed its verification (nothing to output)
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoSolution;
  std::string map_name, map_file;  // of the map planned on
  // The search. When solved, search.trajectory carries its verification figures.
  KinodynamicResult search;
  std::optional<VerificationReport> search_verification;  // when the search solved
  std::optional<RefinementResult> refinement;             // when it ran
  // The trajectory kept (refined, or the search's) and its verification; when the search solved.
  Trajectory trajectory;
  VerificationReport verification;
  std::string message;  // why there is no answer: one line for a person ("" when kVerified)
  std::string
      warning;  // why the refinement's trajectory was not kept ("" when it was, or none ran)
};

// Options' field names are the CLI's (--time-limit, --nodes, ...): InputError naming the first bad
// one. planTrajectory checks them itself.
void validate(const PlanOptions& options);

// "exact" / "ball" and back (InputError("--condition", ...) for anything else).
ReactionConstraintKind reactionConstraintFromName(const std::string& name);
std::string reactionConstraintName(ReactionConstraintKind kind);

// Plans on `map`. Throws InputError for bad options or an invalid start; every other outcome is
// the result's status. Deterministic for a fixed seed unless search.stopped_by_time_limit.
PlanResult planTrajectory(const Map& map, const PlanOptions& options = {});

// Where the outputs go ("" for none).
struct PlanOutputs {
  std::string trajectory_file;  // the trajectory file (docs/formats.md §6), as `--out`
  std::string report_file;      // the SVG report (docs/planning.md §6), as `--report`
};

// Before the search: InputError("--out" / "--report", "cannot write '<path>': ...") when a path is
// a folder, or a folder on its way is not one (a regular file used as a folder) or not writable.
// Creates nothing.
void checkPlanOutputs(const PlanOutputs& outputs);

// Writes the trajectory file and the report, each atomically (temporary file + rename), for a
// kVerified result only; returns false, writing nothing and leaving existing files untouched,
// for any other.
bool writePlanOutputs(const Map& map, const PlanResult& result, const PlanOutputs& outputs);

}  // namespace omniplan
