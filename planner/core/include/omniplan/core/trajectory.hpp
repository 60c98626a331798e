#pragma once
// A trajectory: the contract between stages, tools and users (docs/formats.md §6).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

using PlanarState = Eigen::Matrix<double, 6, 1>;  // (x, y, θ, v1, v2, v3)

enum class ControlInterpolation { ZeroOrderHold, Linear };

struct Trajectory {
  std::string map;  // map name
  VehicleParams vehicle;
  std::string stage;  // "kinodynamic" or "refined"
  ControlInterpolation control_interpolation = ControlInterpolation::ZeroOrderHold;
  std::vector<double> t;
  std::vector<PlanarState> states;
  std::vector<Vec3> controls;   // ZOH: controls[k] acts on [t_k, t_{k+1}); linear: knot values
  std::vector<Vec3> reactions;  // N at the knots
  double reaction_margin = 0;   // ε
  double voltage_limit = 0;     // U_max
  std::string planner;
  unsigned long seed = 0;
  double planning_time = 0;  // s
  nlohmann::json verification = nlohmann::json::object();
  // Passage time of each map waypoint [s] (empty: none recorded; then written not at all).
  std::vector<double> waypoint_times;

  double duration() const { return t.empty() ? 0.0 : t.back() - t.front(); }
};

}  // namespace omniplan
