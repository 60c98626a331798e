#pragma once
// Dense verification of a trajectory: replay its controls with the adaptive integrator from its
// start state and check every constraint at ≥ 1 ms resolution.
#include <nlohmann/json.hpp>
#include <vector>

#include "omniplan/planner/map.hpp"
#include "omniplan/planner/trajectory.hpp"

namespace omniplan {

struct VerificationOptions {
  double resolution = 1e-3;       // s between checks
  double reaction_tolerance = 0.01;  // N: N_i − ε ≥ −tol
  double clearance_tolerance = 1e-3; // m
  double voltage_tolerance = 1e-6;   // V
};

struct Violation {
  double t;          // s
  std::string what;  // "reaction", "clearance", "voltage", "bounds", "friction"
  double amount;     // by how much (positive)
};

struct VerificationReport {
  bool passed = false;
  double min_reaction_margin = 0;  // min over t, i of N_i − ε [N] (replayed)
  double min_reaction_margin_time = 0;
  double min_friction_margin = 0;  // min μN_i − |F_i| when friction is set
  double max_voltage = 0;          // max |U_i|
  double min_clearance = 0;        // min signed distance footprint–obstacles/bounds [m]
  double goal_position_error = 0;  // m, at the end of the replay
  double goal_theta_error = 0;     // rad
  double final_speed = 0;          // |v| at the end
  bool goal_reached = false;
  double max_state_deviation = 0;  // replay vs stored states at the knots
  std::size_t checks = 0;          // number of dense checks made
  std::vector<Violation> violations;  // worst first, bounded in number

  nlohmann::json toJson() const;
};

VerificationReport verifyTrajectory(const Map& map, const Trajectory& trajectory,
                                    const VerificationOptions& options = {});

}  // namespace omniplan
