#pragma once
// The vehicles of a closed-loop robust verification (docs/feedback.md §3): the nominal one, every
// vertex of the uncertainty box and seeded random members of it.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/dynamics/parameter_uncertainty.hpp"

namespace omniplan {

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

}  // namespace omniplan
