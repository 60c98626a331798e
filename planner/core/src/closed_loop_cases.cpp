#include "omniplan/core/closed_loop_cases.hpp"

#include <random>
#include <string>

namespace omniplan {

nlohmann::json toJson(const ParameterDeviation& d) {
  return {{"mass", d.mass},
          {"com_height", d.com_height},
          {"com_offset_xi", d.com_offset_xi},
          {"com_offset_eta", d.com_offset_eta},
          {"yaw_inertia", d.yaw_inertia},
          {"motor_c1", d.motor_c1},
          {"motor_c2", d.motor_c2}};
}

std::vector<VehicleCase> robustCases(const VehicleParams& nominal, const ParameterUncertainty& u,
                                     std::size_t samples, unsigned long seed) {
  std::vector<VehicleCase> cases{{"nominal", nominal, toJson(ParameterDeviation{})}};
  if (u.empty()) return cases;
  auto add = [&](const std::string& label, const ParameterDeviation& d) {
    cases.push_back({label, perturbedParams(nominal, d), toJson(d)});
  };
  const std::vector<ParameterDeviation> vertices = boxRimVertices(u);
  for (std::size_t k = 0; k < vertices.size(); ++k)
    add("vertex " + std::to_string(k + 1), vertices[k]);
  std::mt19937_64 rng(seed);
  for (std::size_t k = 0; k < samples; ++k)
    add("sample " + std::to_string(k + 1), sampleDeviation(u, rng));
  return cases;
}

ParameterUncertainty trajectoryUncertainty(const Trajectory& trajectory, const Map& map) {
  return trajectory.uncertainty ? *trajectory.uncertainty : map.uncertainty;
}

}  // namespace omniplan
