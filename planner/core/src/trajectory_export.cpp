#include "omniplan/core/trajectory_export.hpp"

#include <fmt/format.h>

#include <array>

#include "omniplan/dynamics/error.hpp"

namespace omniplan {

namespace {

constexpr std::size_t kColumns = 19;

std::array<double, kColumns> row(const TrajectorySample& s) {
  std::array<double, kColumns> r{};
  r[0] = s.t;
  for (int i = 0; i < 6; ++i) r[1 + i] = s.state(i);
  for (int i = 0; i < 3; ++i) {
    r[7 + i] = s.pose_rate(i);
    r[10 + i] = s.control(i);
    r[13 + i] = s.wheel_rates(i);
    r[16 + i] = s.reactions(i);
  }
  return r;
}

}  // namespace

ExportFormat exportFormatFromName(const std::string& name) {
  if (name == "csv") return ExportFormat::Csv;
  if (name == "json") return ExportFormat::Json;
  throw InputError::option("format", "must be csv or json, got '" + name + "'");
}

const std::vector<std::string>& exportColumns() {
  static const std::vector<std::string> columns = {
      "t",           "x",           "y",          "theta", "v1", "v2", "v3",
      "x_rate",      "y_rate",      "theta_rate", "U1",    "U2", "U3", "wheel_rate1",
      "wheel_rate2", "wheel_rate3", "N1",         "N2",    "N3"};
  return columns;
}

const std::vector<std::string>& exportUnits() {
  static const std::vector<std::string> units = {
      "s", "m", "m", "rad",   "m/s",   "m/s",   "m/s", "m/s", "m/s", "rad/s",
      "V", "V", "V", "rad/s", "rad/s", "rad/s", "N",   "N",   "N"};
  return units;
}

std::string samplesToCsv(const std::vector<TrajectorySample>& samples) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "{}\n", fmt::join(exportColumns(), ","));
  for (const TrajectorySample& s : samples)
    fmt::format_to(std::back_inserter(out), "{}\n", fmt::join(row(s), ","));
  return fmt::to_string(out);
}

nlohmann::json samplesToJson(const Trajectory& trajectory,
                             const std::vector<TrajectorySample>& samples) {
  nlohmann::json rows = nlohmann::json::array();
  for (const TrajectorySample& s : samples) rows.push_back(row(s));
  return {{"format", "omniplan-samples"}, {"version", 1},
          {"map", trajectory.map},        {"stage", trajectory.stage},
          {"columns", exportColumns()},   {"units", exportUnits()},
          {"samples", std::move(rows)}};
}

std::string samplesToJsonText(const Trajectory& trajectory,
                              const std::vector<TrajectorySample>& samples) {
  nlohmann::json header = samplesToJson(trajectory, {});
  header.erase("samples");
  std::string text = header.dump();
  text.pop_back();  // the closing brace: the samples follow
  text += ",\"samples\":[";
  for (std::size_t j = 0; j < samples.size(); ++j)
    text += (j ? ",\n" : "\n") + nlohmann::json(row(samples[j])).dump();
  return text + "\n]}\n";
}

}  // namespace omniplan
