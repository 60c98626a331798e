#pragma once
// The whole `omniplan plan` job as one call (docs/planning.md §1): kinodynamic search (OMPL), the
// dense verification of its trajectory, refinement (collocation) of a verified one only, the
// kinodynamic trajectory kept when the refinement fails. Plain input and output structs; the
// outputs are written by writePlanOutputs, and only for a verified result.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "omniplan/collocation/collocation.hpp"
#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/robustness.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "omniplan/report/report.hpp"

namespace omniplan {

struct PlanOptions {
  std::string planner = "SST";       // SST, RRT, KPIECE1, EST, PDST (any case)
  double time_limit = 30;            // s, wall clock of the searches
  unsigned long seed = 1;            // same seed, same result (docs/planning.md §3.1)
  unsigned long max_iterations = 0;  // deterministic cap on planner iterations (0: none)
  // SST iterations after its first solution, per search (docs/planning.md §1.2). The refinement
  // keeps only the route's homotopy class (its shortcut start replaces the geometry and timing),
  // so plan stops at the first solution by default. −1: the search's own rule (max(20000,
  // 1.0 × iterations to the first solution), `omniplan bench`'s).
  long improvement_iterations = 0;
  bool refine = true;   // run the collocation refinement
  int intervals = 100;  // collocation intervals K (with nodes_from_route: of a short route)
  // K, the coarse K and the screening K grow with each route's length and turning
  // (RefinementOptions::nodes_from_route, docs/planning.md §4 "Node count"); `--nodes` fixes K.
  bool nodes_from_route = true;
  // K of the coarse solve the refinement's first solve starts from (docs/planning.md §4; 0: none,
  // from the first guess directly).
  int coarse_intervals = 30;
  double refine_time_limit = 120;  // s, wall clock of the whole refinement
  ReactionConstraintKind condition = ReactionConstraintKind::Exact;  // in the refinement
  LinearSolverKind linear_solver = LinearSolverKind::Ldlt;      // of the refinement's KKT systems
  InitialGuessKind initial_guess = InitialGuessKind::Shortcut;  // the refinement's first guess
  // Best of several routes (docs/planning.md §1.2): searches with seeds seed, seed + 1, ...,
  // seed + routes − 1, the first of each homotopy class refined, the fastest verified
  // refinement kept. 1: one search, one refinement. Without `refine`, one search.
  int routes = 4;
  // Candidates that do not come from OMPL (docs/planning.md §1.3): up to this many shortest
  // visibility-graph routes in distinct homotopy classes, refined like the searches' routes
  // (single-move maps only). 0: none, only OMPL routes.
  int geometric_routes = 3;
  // Searches (seeds seed, seed + 1, ...) when there are geometric candidates, instead of `routes`:
  // the kinodynamic fallback and its seed's own class.
  int searches_with_geometric = 1;
  // Iteration cap of each of those searches (docs/planning.md §1.3), so the fallback never holds
  // the plan up for long; deterministic, unlike a time budget. When no geometric refinement is
  // kept and a search stopped at this cap, it runs again with only --max-iterations and
  // --time-limit. 0: no cap of its own.
  unsigned long geometric_search_iterations = 20000;
  // Screening (docs/planning.md §1.4), with two or more geometric candidates: each candidate is
  // first solved once at this K, without mesh rounds; only those whose coarse T is within
  // (1 + screen_margin) × the least coarse T are refined (the others too when none of those
  // verifies). 0: every candidate refined.
  int screen_intervals = 30;
  double screen_margin = 0.03;
  int jobs = 0;  // threads of the searches and refinements; 0: one per core, 1: the caller's
  // Replaces the map's "uncertainty" block when set (`plan --uncertainty`, docs/robust.md §1).
  std::optional<ParameterUncertainty> uncertainty;
  // Of both trajectories' checks (the refinement's rounds too); the defaults are docs/planning.md
  // §5.1's.
  VerificationOptions verification;
  // Progress: of the searches, when a refinement starts, of the refinements (from the worker
  // threads when jobs > 1, one call at a time).
  std::function<void(const KinodynamicProgress&)> search_progress;
  std::function<void()> refinement_started;
  std::function<void(const RefinementProgress&)> refinement_progress;
  // The LQR weights of the gains written into refined trajectories (docs/feedback.md §1).
  TrackingWeights feedback_weights;
  // With an uncertainty block: the random samples of the closed-loop robust verification of each
  // robust refinement, besides the nominal vehicle and the box's vertices; their seed is `seed`
  // (docs/feedback.md §5).
  std::size_t closed_loop_samples = kDefaultClosedLoopSamples;
  // Re-refinements with raised margins when a robust refinement fails the closed-loop check
  // (docs/feedback.md §6); 0: none, the first refinement's check decides.
  int closed_loop_rounds = 3;
};

// The "no answer" convention (docs/planning.md §1.1): a status, never an exception. Exceptions
// are for bad input (InputError) and bugs.
enum class PlanStatus {
  kVerified,            // `trajectory` passed its dense verification: the answer
  kNoSolution,          // the search reached no goal within its limits
  kVerificationFailed,  // the search's trajectory failed its verification (nothing to output), or,
                        // with an uncertainty block, no refinement held in the robust checks
};

// One re-refinement of the closed-loop re-tightening (docs/feedback.md §6): the refinement's rows
// used these margins (nextRetightening, omniplan/core/robustness.hpp); verified on the map's own
// limits.
struct ClosedLoopRetightening : RetighteningMargins {
  ClosedLoopRetightening() = default;
  explicit ClosedLoopRetightening(const RetighteningMargins& margins)
      : RetighteningMargins(margins) {}
  bool refined = false;            // it converged, verified and held at the corners open loop
  std::size_t failed_runs = 0;     // closed-loop runs that failed after it (when refined)
  double min_reaction_margin = 0;  // worst closed-loop min N_i − ε after it [N] (when refined)
};

// The re-refinements as JSON (an array of objects with the fields above) and as one line of
// text for plan's summary ("" when there were none).
nlohmann::json retighteningJson(const std::vector<ClosedLoopRetightening>& rounds);
std::string retighteningText(const std::vector<ClosedLoopRetightening>& rounds);

// One candidate route of the best of several routes.
struct RouteCandidate {
  int index = 0;           // 0, 1, ...: its search ran with seed options.seed + index
  unsigned long seed = 0;  // the search's seed (0 for a geometric route)
  // A visibility-graph route (after the `routes` OMPL candidates, docs/planning.md §1.3): no
  // search ran; `route` is its geometry, the refinement's start.
  bool geometric = false;
  Trajectory route;
  // The iteration cap its search ran with beside the geometric routes (0: none): a search that
  // stopped at it may run again (PlanOptions::geometric_search_iterations).
  unsigned long search_cap = 0;
  KinodynamicResult search;  // its trajectory carries its verification when solved
  std::optional<VerificationReport> search_verification;  // when the search solved
  std::string signature;   // homotopySignature of its route (when solved)
  int same_class_as = -1;  // an earlier candidate of the same homotopy class: not refined
  std::optional<RefinementResult> refinement;  // when it ran
  // Screening (PlanOptions::screen_intervals): whether the coarse solve ran, and its T when
  // Ipopt solved it (verified or not).
  bool screened = false;
  std::optional<double> screen_duration;
  // With an uncertainty block, of a refinement that held at the corners open loop.
  std::optional<ClosedLoopReport> closed_loop;
  std::vector<ClosedLoopRetightening> retightening;  // the re-refinements after a failed check
  std::string skipped;                               // why it was not refined ("" when it was)
  bool chosen = false;                               // its trajectory is the result's
  // The refinement ran and its trajectory passed dense verification (RefinementResult::success
  // means both); keepsRefinement (plan_choice.cpp) adds the robust checks.
  bool refined() const { return refinement && refinement->success(); }
};

// Why a refined candidate is no answer under an uncertainty block: its open-loop corner check or
// its closed-loop check failed, with the figures and the re-refinements ("" when neither did).
std::string robustRejection(const RouteCandidate& candidate);

struct PlanResult {
  PlanStatus status = PlanStatus::kNoSolution;
  std::string map_name, map_file;  // of the map planned on
  // The chosen candidate's search (the first's when none solved). When solved,
  // search.trajectory carries its verification figures.
  KinodynamicResult search;
  std::optional<VerificationReport> search_verification;  // when the search solved
  std::optional<RefinementResult> refinement;             // the chosen one's, when it ran
  std::vector<RouteCandidate> candidates;                 // every search, in seed order
  int chosen = -1;                                        // index of the chosen candidate
  // The trajectory kept (refined, or the search's) and its verification; when the search solved.
  Trajectory trajectory;
  VerificationReport verification;
  std::optional<ClosedLoopReport> closed_loop;  // the chosen candidate's, with an uncertainty block
  std::string message;  // why there is no answer: one line for a person ("" when kVerified)
  std::string
      warning;  // why the refinement's trajectory was not kept ("" when it was, or none ran)
};

// Options' field names are the CLI's (--time-limit, --nodes, ...): InputError naming the first bad
// one. planTrajectory checks them itself.
void validate(const PlanOptions& options);

// "exact" / "ball" and back (InputError::option("condition", ...) for anything else).
ReactionConstraintKind reactionConstraintFromName(const std::string& name);
std::string reactionConstraintName(ReactionConstraintKind kind);

// The candidate `plan` keeps (its position in `candidates`): the fastest verified refinement by
// (duration, position), a geometric candidate's too when no search's trajectory passed
// verification (the result then says that no OMPL search succeeded); without one, the fastest
// search trajectory that passed verification, among the candidates whose refinement ran if any
// did; -1 when none passed. It decides on the results alone, never on which thread finished
// first.
int bestCandidate(const std::vector<RouteCandidate>& candidates);

// The kNoSolution message of the first search's candidate: the limit that ended it (the fallback
// search's --geometric-search-iterations cap, --max-iterations, or the time), the planner, the
// seed and, for an approximate solution, the closest approach.
std::string noSolutionMessage(const RouteCandidate& first, const PlanOptions& options);

// Plans on `map`. Throws InputError for bad options or an invalid start; every other outcome is
// the result's status. Deterministic for a fixed seed (whatever `jobs`) unless a search was
// stopped by its time limit or a refinement by its.
PlanResult planTrajectory(const Map& map, const PlanOptions& options = {});

// Where the outputs go ("" for none).
struct PlanOutputs {
  std::string trajectory_file;  // the trajectory file (docs/formats.md §6), as `--out`
  std::string report_file;      // the SVG report (docs/planning.md §6), as `--report`
};

// Before the search: InputError::option("trajectory_file" / "report_file", "cannot write
// '<path>': ...") when a path is a folder, or a folder on its way is not one (a regular file used
// as a folder) or not writable.
// Creates nothing.
void checkPlanOutputs(const PlanOutputs& outputs);

// The report's options for a result: the route table when there were several candidates.
ReportOptions planReportOptions(const PlanResult& result);

// Writes the trajectory file and the report, each atomically (temporary file + rename), for a
// kVerified result only; returns false, writing nothing and leaving existing files untouched,
// for any other.
bool writePlanOutputs(const Map& map, const PlanResult& result, const PlanOutputs& outputs);

}  // namespace omniplan
