#pragma once
// A trajectory: the contract between stages, tools and users (docs/formats.md §6).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "omniplan/dynamics/parameter_uncertainty.hpp"
#include "omniplan/dynamics/tracking_lqr.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

using PlanarState = Eigen::Matrix<double, 6, 1>;  // (x, y, θ, v1, v2, v3)

enum class ControlInterpolation { ZeroOrderHold, Linear };

// The tracking feedback of a trajectory (docs/formats.md §6.1, docs/feedback.md):
// U = clamp(U_ff(t) + K(t) e(t), −U_max, U_max) with e = kFeedbackStateError.
struct TrajectoryFeedback {
  std::vector<FeedbackGain> gains;  // K_k (3×6) at each knot
  double voltage_reserve = 0;       // U_reserve [V]: kept free of U_ff for the feedback
  TrackingWeights weights;          // the LQR weights the gains were computed with
};

// The file's "state_error": the definition of e, the law and its interpolation, in words.
extern const char* const kFeedbackStateError;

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
  std::optional<TrajectoryFeedback> feedback;  // refined trajectories written by `plan`
  // Passage time of each map waypoint [s] (empty: none recorded; then written not at all).
  std::vector<double> waypoint_times;
  // The uncertainty block the plan was made and verified for (docs/formats.md §6.1); none in
  // nominal plans and older files.
  std::optional<ParameterUncertainty> uncertainty;

  double duration() const { return t.empty() ? 0.0 : t.back() - t.front(); }
};

struct Map;
// A trajectory on `map` with no samples yet, as each planner stage starts one: the map's name,
// its vehicle, `stage`, `interpolation` and the map's ε and U_max (map.cpp).
Trajectory trajectoryHeader(const Map& map, const std::string& stage,
                            ControlInterpolation interpolation);

}  // namespace omniplan
