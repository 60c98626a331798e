#pragma once
// `omniplan export` (docs/feedback.md §7): a trajectory's samples, one line per time, for a
// robot's log or a motor driver. Numbers in their shortest round-trip form, so a sample at a knot
// reads back as the file's own values, digit for digit.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "omniplan/core/trajectory_sampler.hpp"

namespace omniplan {

enum class ExportFormat { Csv, Json };
// "csv" / "json"; InputError::option("format", ...) for anything else.
ExportFormat exportFormatFromName(const std::string& name);

// The columns of every line, with their units: t, x, y, theta, v1, v2, v3, x_rate, y_rate,
// theta_rate, U1..U3, wheel_rate1..3, N1..N3.
const std::vector<std::string>& exportColumns();
const std::vector<std::string>& exportUnits();

// A header line of the column names, then one line per sample.
std::string samplesToCsv(const std::vector<TrajectorySample>& samples);
// {"format": "omniplan-samples", "version": 1, "map", "stage", "columns", "units",
//  "samples": [[...], ...]}.
nlohmann::json samplesToJson(const Trajectory& trajectory,
                             const std::vector<TrajectorySample>& samples);
// samplesToJson as text with one sample per line.
std::string samplesToJsonText(const Trajectory& trajectory,
                              const std::vector<TrajectorySample>& samples);

}  // namespace omniplan
