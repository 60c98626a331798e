// The outputs of `omniplan sweep` (docs/formats.md §7.6): CSV, JSON, the text table and the SVG.
#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/planner/vehicle_sweep.hpp"
#include "omniplan/report/sweep_plot.hpp"

namespace omniplan {

using nlohmann::json;

namespace {

// A CSV field: quoted when it holds a comma, a quote or a line break (RFC 4180).
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Shortest text that reads back as the same double.
std::string shortest(double value) {
  return fmt::format("{}", value);
}

// Every cell of a row as text, in column order; `number` formats a value, `none` a missing one.
template <class Format>
std::vector<std::string> rowCells(const SweepResult& result, const SweepRow& row, Format number,
                                  const std::string& none) {
  std::vector<std::string> cells;
  for (double value : row.parameters) cells.push_back(number(value));
  for (const SweepMetric& m : sweepMetrics(result.with_plan)) {
    const std::optional<double>& value = row.*m.value;
    cells.push_back(value ? number(*value) : none);
  }
  cells.push_back(sweepStatusName(row.status));
  cells.push_back(row.reason);
  return cells;
}

std::vector<std::string> header(const SweepResult& result) {
  std::vector<std::string> names;
  for (const SweepParameter& p : result.parameters) names.push_back(p.name);
  for (const SweepMetric& m : sweepMetrics(result.with_plan)) names.push_back(m.name);
  names.push_back("status");
  names.push_back("reason");
  return names;
}

std::string labelled(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : name + " [" + unit + "]";
}

}  // namespace

std::string sweepCsv(const SweepResult& result) {
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t k = 0; k < cells.size(); ++k) out << (k ? "," : "") << csvField(cells[k]);
    out << "\n";
  };
  line(header(result));
  for (const SweepRow& row : result.rows) line(rowCells(result, row, shortest, ""));
  return out.str();
}

json sweepJson(const SweepResult& result, const SweepInput& input) {
  json parameters = json::array();
  for (const SweepParameter& p : result.parameters)
    parameters.push_back({{"name", p.name},
                          {"low", p.low},
                          {"high", p.high},
                          {"count", p.count},
                          {"unit", vehicleParameterUnit(p.name)},
                          {"values", p.values()}});
  const ProfileLimits& l = input.limits;
  json options = {{"vehicle", input.vehicle.value("name", "")},
                  {"voltage", l.voltage_limit},
                  {"reaction_margin", l.reaction_margin},
                  {"friction", l.friction ? json(*l.friction) : json(nullptr)},
                  {"v", json_fields::toJson(input.velocity)},
                  {"radius", input.radius},
                  {"directions", input.directions},
                  {"map", nullptr}};
  if (input.map)
    options["map"] = {{"name", input.map->name},
                      {"file", input.map->source},
                      {"seed", input.plan.seed},
                      {"time_limit", input.plan.time_limit}};
  json columns = json::array();
  for (const SweepMetric& m : sweepMetrics(result.with_plan))
    columns.push_back({{"name", m.name}, {"unit", m.unit}});
  json rows = json::array();
  const std::vector<std::string> names = header(result);
  for (const SweepRow& row : result.rows) {
    json object = json::object();
    std::size_t k = 0;
    for (double value : row.parameters) object[names[k++]] = value;
    for (const SweepMetric& m : sweepMetrics(result.with_plan)) {
      const std::optional<double>& value = row.*m.value;
      object[names[k++]] = value ? json(*value) : json(nullptr);
    }
    object["status"] = sweepStatusName(row.status);
    object["reason"] = row.reason;
    rows.push_back(object);
  }
  return {{"parameters", parameters}, {"options", options}, {"metrics", columns}, {"rows", rows}};
}

std::string sweepTable(const SweepResult& result) {
  std::vector<std::vector<std::string>> lines;
  std::vector<std::string> names = header(result), units;
  for (const SweepParameter& p : result.parameters) units.push_back(vehicleParameterUnit(p.name));
  for (const SweepMetric& m : sweepMetrics(result.with_plan)) units.push_back(m.unit);
  for (std::string& u : units) u = u.empty() ? "" : "[" + u + "]";
  lines.push_back(names);
  lines.push_back(units);
  for (const SweepRow& row : result.rows)
    lines.push_back(rowCells(
        result, row, [](double v) { return fmt::format("{:.6g}", v); }, "-"));
  // Every column as wide as its widest cell; the reason, last, as it is.
  std::vector<std::size_t> width(names.size(), 0);
  for (const auto& cells : lines)
    for (std::size_t k = 0; k < cells.size(); ++k) width[k] = std::max(width[k], cells[k].size());
  std::ostringstream out;
  for (const auto& cells : lines) {
    std::string text;
    for (std::size_t k = 0; k < cells.size(); ++k)
      text += k + 1 == cells.size() ? cells[k] : fmt::format("{:<{}}  ", cells[k], width[k]);
    text.erase(text.find_last_not_of(' ') + 1);
    out << text << "\n";
  }
  return out.str();
}

std::string sweepPlot(const SweepResult& result, const std::string& title) {
  SweepPlotData data;
  data.title = title;
  for (std::size_t p = 0; p < result.parameters.size(); ++p)
    data.axes.push_back(
        {labelled(result.parameters[p].name, vehicleParameterUnit(result.parameters[p].name)),
         result.parameters[p].values()});
  for (const SweepMetric& m : sweepMetrics(result.with_plan)) {
    SweepPlotSeries s{m.name, m.unit, {}};
    for (const SweepRow& row : result.rows) {
      const std::optional<double>& value = row.*m.value;
      s.values.push_back(value ? *value : std::nan(""));
    }
    data.series.push_back(std::move(s));
  }
  for (const SweepRow& row : result.rows)
    data.marked.push_back(row.status == SweepStatus::kInvalid);
  data.marked_label = "invalid vehicle";
  return sweepPlotSvg(data);
}

void checkSweepOutputs(const SweepOutputs& outputs) {
  checkOutputPath(outputs.csv_file, InputField::option("csv_file"));
  checkOutputPath(outputs.plot_file, InputField::option("plot_file"));
}

void writeSweepOutputs(const SweepResult& result, const SweepOutputs& outputs,
                       const std::string& title) {
  if (!outputs.csv_file.empty())
    writeFileAtomically(outputs.csv_file, sweepCsv(result), InputField::option("csv_file"));
  if (!outputs.plot_file.empty())
    writeFileAtomically(outputs.plot_file, sweepPlot(result, title),
                        InputField::option("plot_file"));
}

}  // namespace omniplan
