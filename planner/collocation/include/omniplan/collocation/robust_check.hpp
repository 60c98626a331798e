#pragma once
// The open-loop robust check of a trajectory at the corners of its map's uncertainty box
// (docs/robust.md §5): at every knot, each corner vehicle following the trajectory's motion
// (v, v̇ of the nominal vehicle) needs U(p) by inverse dynamics and has N(p) (and, where the map
// sets μ, the traction F(p)).
#include <nlohmann/json.hpp>
#include <optional>

#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"

namespace omniplan {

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

}  // namespace omniplan
