#pragma once
// Parameters known only to a tolerance: the map's "uncertainty" block (docs/robust.md §1), the
// box of vehicles it describes, its vertices and random members.
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

struct ParameterUncertainty {  // the map's "uncertainty" block; all ≥ 0, default 0
  double mass = 0;             // relative (0.1 = ±10 %)
  double com_height = 0;       // m, ±
  double com_offset = 0;  // m, radius of the disk of S positions around the nominal, platform plane
  double yaw_inertia = 0;  // relative
  double motor_c1 = 0;     // relative
  double motor_c2 = 0;     // relative
  // U_reserve [V], voltage kept for feedback: |U_i(p)| ≤ U_max − U_reserve. Unset: 10 % of U_max
  // (voltageReserve).
  std::optional<double> voltage_reserve;
  // Closed-loop margins of the robust rows only (docs/robust.md §5), room for the tracking
  // deviations: N_i(p) ≥ ε + reaction_reserve [N] and |F_i(p)| ≤ (μ − friction_reserve) N_i(p)
  // (friction_reserve: of μ, below it; no effect without μ). Default 0.
  double reaction_reserve = 0;
  double friction_reserve = 0;
  // m added to the footprint in the robust refinement's clearance rows (obstacles, bounds,
  // keep-in): room for the closed loop's tracking error. Default 0.
  double clearance_reserve = 0;
  bool empty() const;  // every tolerance 0 (the reserve alone makes no box)
};

struct ParameterDeviation {  // one vehicle in the box
  double mass = 0, com_height = 0, com_offset_xi = 0, com_offset_eta = 0, yaw_inertia = 0,
         motor_c1 = 0, motor_c2 = 0;
};

// The default U_reserve as a fraction of U_max (docs/robust.md §1).
constexpr double kDefaultVoltageReserveFraction = 0.1;
// U_reserve for a voltage limit U_max: the block's own, else 10 % of U_max.
double voltageReserve(const ParameterUncertainty& u, double voltage_limit);

// m(1 + d.mass), h + d.com_height, (Δ_ξ, Δ_η) + (d.com_offset_xi, d.com_offset_eta),
// Λ²(1 + d.yaw_inertia), c1(1 + d.motor_c1), c2(1 + d.motor_c2); everything else nominal.
VehicleParams perturbedParams(const VehicleParams& nominal, const ParameterDeviation& d);

// Number of directions of the polygon that stands for the disk of centre-of-mass positions.
constexpr int kComOffsetDirections = 8;
// The corners of the box: every ± combination of the non-zero scalar tolerances, times the
// vertices of the regular polygon with kComOffsetDirections corners circumscribed about the
// com_offset disk (radius r / cos(π/8), first corner on +ξ), which contains the disk; a zero
// tolerance contributes one value (0). The nominal vehicle alone when u is empty.
std::vector<ParameterDeviation> boxVertices(const ParameterUncertainty& u);
// The same scalar corners, with the offset at the kComOffsetDirections points of the disk's rim
// (first on +ξ), not the polygon's corners: members of the box, the closed loop's vertices.
std::vector<ParameterDeviation> boxRimVertices(const ParameterUncertainty& u);
// The scalar corners as in boxVertices, each with the offset at `directions` points evenly spaced
// on the disk's rim (first on +ξ) and at its centre: members of the box, for checks.
std::vector<ParameterDeviation> boxCornersOnRim(const ParameterUncertainty& u, int directions);
// Uniform in the box of scalars, uniform (by area) in the com_offset disk.
ParameterDeviation sampleDeviation(const ParameterUncertainty& u, std::mt19937_64& rng);

// Parses the block at `field_path` (e.g. "map.uncertainty"); InputError naming the field.
// Relative tolerances must be below 1 (the parameter stays positive).
ParameterUncertainty parseUncertainty(const nlohmann::json& j, const std::string& field_path);
nlohmann::json toJson(const ParameterUncertainty& u);

}  // namespace omniplan
