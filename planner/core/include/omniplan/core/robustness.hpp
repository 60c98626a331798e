#pragma once
// The checks of a trajectory against its uncertainty box, in one place: open loop at the box's
// corners (docs/robust.md §5), closed loop with its feedback for the nominal vehicle, the box's
// vertices and random samples (docs/feedback.md §3), and the margins of the next re-tightening
// that the closed loop's shortfalls suggest (docs/feedback.md §6). The box itself is
// omniplan/dynamics/parameter_uncertainty.hpp, its rows omniplan/constraints/robust_conditions.hpp.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/dynamics/parameter_uncertainty.hpp"

namespace omniplan {

// ---- Open loop at the corners (docs/robust.md §5): at every knot, each corner vehicle following
// the trajectory's motion (v, v̇ of the nominal vehicle) needs U(p) by inverse dynamics and has
// N(p) (and, where the map sets μ, the traction F(p)).

struct RobustVertexReport {
  int vehicles = 0;  // corners checked (scalar corners × rim directions + centre)
  int knots = 0;
  double min_reaction_margin = 0;  // min over corners and knots of N_i(p) − ε [N]
  double max_voltage = 0;          // max over corners and knots of |U_i(p)| [V]
  double voltage_allowance = 0;    // U_max − U_reserve [V]
  double worst_reaction_time = 0;  // s, knot of min_reaction_margin
  // With the map's μ: min over corners, knots and wheels of μ N_i(p) − |F_i(p)| [N].
  std::optional<double> min_friction_margin;
  bool passed() const {
    return min_reaction_margin >= 0 && max_voltage <= voltage_allowance &&
           min_friction_margin.value_or(0) >= 0;
  }
  nlohmann::json toJson() const;
};

// Rim directions of the com_offset disk used by the check.
constexpr int kRobustCheckDirections = 32;

// The map's uncertainty must not be empty. Allocation-free per knot after the corners are built.
RobustVertexReport checkRobustVertices(const Map& map, const Trajectory& trajectory);

// ---- The vehicles of the closed loop (docs/feedback.md §3).

// The default number of random samples besides the vertices (`verify --samples`, plan's check).
constexpr std::size_t kDefaultClosedLoopSamples = 100;

// "nominal" (the file's vehicle), then "vertex 1" … (boxRimVertices) and "sample 1" … `samples`
// (sampleDeviation with std::mt19937_64(seed)); only the nominal one when `uncertainty` is empty.
std::vector<VehicleCase> robustCases(const VehicleParams& nominal,
                                     const ParameterUncertainty& uncertainty, std::size_t samples,
                                     unsigned long seed);
// The deviation as JSON (its seven members), for reports.
nlohmann::json toJson(const ParameterDeviation& deviation);
// The uncertainty a trajectory was planned for: its own block, else the map's.
ParameterUncertainty trajectoryUncertainty(const Trajectory& trajectory, const Map& map);

// ---- The reserves the closed loop suggests (docs/feedback.md §6): the robust rows of a
// re-refinement use ε + reaction_margin_raise, μ − friction_lowering and the footprint +
// clearance_raise.

struct RetighteningMargins {
  double reaction_margin_raise = 0;  // δ_N [N]
  double friction_lowering = 0;      // δ_μ
  double clearance_raise = 0;        // δ_c [m]
};

// The margins of the next re-refinement after a failed closed-loop check: δ_N grows by 1.5 × the
// worst shortfall of min N_i − ε plus 0.1 N when some run is below −tolerance, δ_μ by
// 1.5 × (max |F_i|/N_i − μ) of the worst run plus 0.02 (at most μ/2) when `friction` is set and
// some run's μN_i − |F_i| is below −tolerance, δ_c by 1.5 × the worst clearance shortfall plus
// 1 mm (at most 5 cm) when some run's clearance is below −clearance_tolerance. None when none is
// short: then tracking or the goal failed, which a margin does not mend.
std::optional<RetighteningMargins> nextRetightening(const ClosedLoopReport& report,
                                                    const RetighteningMargins& previous,
                                                    std::optional<double> friction,
                                                    double tolerance, double clearance_tolerance);

// `map` with the robust rows' closed-loop reserves of its block (docs/robust.md §1) raised by
// `margins`: reaction_reserve + δ_N, clearance_reserve + δ_c and, with μ, friction_reserve + δ_μ
// (at most μ/2); the nominal rows stay.
Map withRaisedReserves(const Map& map, const RetighteningMargins& margins);

// The least min N_i − ε over the report's runs [N] (+∞ without runs).
double worstReactionMargin(const ClosedLoopReport& report);

// ---- All of it in one call.

struct RobustnessOptions {
  // The box: this one when set, else the trajectory's own block, else the map's.
  std::optional<ParameterUncertainty> uncertainty;
  // The open-loop corner check (with a non-empty box); `verify` runs only the closed loop.
  bool open_loop = true;
  // The closed loop only when the corner check ran and passed (`plan`: a refinement that fails
  // it open loop is no answer, whatever its closed loop).
  bool closed_loop_needs_open_loop = false;
  std::size_t samples = kDefaultClosedLoopSamples;  // random vehicles besides the vertices
  unsigned long seed = 1;                           // of the samples
  ClosedLoopOptions closed_loop;  // its verification's tolerances also decide the shortfalls
  // The margins the trajectory was refined with, which the suggested ones grow from.
  RetighteningMargins applied_margins;
};

struct RobustnessReport {
  ParameterUncertainty uncertainty;  // the box checked
  std::size_t vertices = 0;          // closed-loop cases at its vertices (0 without a box)
  std::size_t samples = 0;           // and random ones (0 without a box)
  std::optional<RobustVertexReport> open_loop;  // when it ran
  std::optional<ClosedLoopReport> closed_loop;  // when it ran
  // When the closed loop failed on the reactions, friction or the clearance.
  std::optional<RetighteningMargins> next_margins;
};

// The corner check of `map` with the box (RobustnessOptions::open_loop), then the closed loop of
// the trajectory's feedback (default-weight gains when it has none) for robustCases(trajectory's
// vehicle, box, samples, seed), then nextRetightening from applied_margins with the map's μ.
RobustnessReport checkRobustness(const Map& map, const Trajectory& trajectory,
                                 const RobustnessOptions& options = {});

}  // namespace omniplan
