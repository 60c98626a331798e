#include "omniplan/core/robustness.hpp"

#include <algorithm>
#include <limits>

#include "omniplan/constraints/robust_conditions.hpp"
#include "omniplan/dynamics/model.hpp"

namespace omniplan {

nlohmann::json RobustVertexReport::toJson() const {
  nlohmann::json j = {{"vehicles", vehicles},
                      {"knots", knots},
                      {"min_reaction_margin", min_reaction_margin},
                      {"worst_reaction_time", worst_reaction_time},
                      {"max_voltage", max_voltage},
                      {"voltage_allowance", voltage_allowance},
                      {"passed", passed()}};
  if (min_friction_margin) j["min_friction_margin"] = *min_friction_margin;
  return j;
}

RobustVertexReport checkRobustVertices(const Map& map, const Trajectory& trajectory) {
  const Vehicle& nominal = *map.vehicle;
  const PerturbedVehicleCheck corners(nominal,
                                      boxCornersOnRim(map.uncertainty, kRobustCheckDirections));
  RobustVertexReport report;
  report.vehicles = corners.size();
  report.knots = static_cast<int>(trajectory.t.size());
  report.voltage_allowance =
      map.limits.voltage - voltageReserve(map.uncertainty, map.limits.voltage);
  report.min_reaction_margin = std::numeric_limits<double>::infinity();
  if (map.limits.friction) report.min_friction_margin = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < trajectory.t.size(); ++k) {
    const Vec3 v = trajectory.states[k].tail<3>(), U = trajectory.controls[k];
    double min_reaction = 0, max_voltage = 0;
    corners.extremes(v, vdot(nominal, v, U), min_reaction, max_voltage);
    if (min_reaction - map.limits.reaction_margin < report.min_reaction_margin) {
      report.min_reaction_margin = min_reaction - map.limits.reaction_margin;
      report.worst_reaction_time = trajectory.t[k];
    }
    report.max_voltage = std::max(report.max_voltage, max_voltage);
    if (map.limits.friction)
      report.min_friction_margin =
          std::min(*report.min_friction_margin,
                   corners.minFrictionMargin(v, vdot(nominal, v, U), *map.limits.friction));
  }
  return report;
}

}  // namespace omniplan
