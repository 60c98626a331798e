// omniplan simulate SCENARIO.json: adaptive simulation with the no-overturn events, the event
// table beside the paper's reported times, and the samples as CSV.
#include <fmt/core.h>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/constraints/scenario.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/file_io.hpp"

namespace omniplan::cli {
namespace {

struct SimulateOptions {
  std::string file;
  bool json = false;
  std::string samples;  // empty: out/<scenario name>_samples.csv
  std::optional<double> margin;
  std::optional<double> duration;
};

std::string defaultSamplesPath(const std::string& scenario_name) {
  std::string safe = scenario_name;
  for (char& c : safe)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return "out/" + safe + "_samples.csv";
}

std::string formatTime(const std::optional<double>& t) {
  if (!t) return "-";
  return fmt::format("{:.4f}", *t);
}

std::optional<double> paperTime(const Scenario& s, const std::string& key) {
  const auto it = s.paper_times.find(key);
  if (it == s.paper_times.end()) return std::nullopt;
  return it->second;
}

nlohmann::json optionalJson(const std::optional<double>& t) {
  return t ? nlohmann::json(*t) : nlohmann::json(nullptr);
}

int runSimulate(const SimulateOptions& o) {
  if (o.duration) checkedScenarioDuration(*o.duration, "--duration");
  Scenario scenario = loadScenario(o.file);
  if (o.margin)
    scenario.margin = input_ranges::reactionMargin(*o.margin, *scenario.vehicle, "--margin");
  if (o.duration) scenario.duration = *o.duration;
  const std::string samples = o.samples.empty() ? defaultSamplesPath(scenario.name) : o.samples;
  checkOutputPath(samples, "--samples");  // before the simulation, not after it
  const ScenarioResult result = runScenario(scenario);
  writeSamplesCsv(scenario, result, samples);
  const auto& names = noOverturnEventNames();

  if (o.json) {
    nlohmann::json events = nlohmann::json::object();
    for (std::size_t e = 0; e < names.size(); ++e)
      events[names[e]] = optionalJson(result.events[e]);
    nlohmann::json first_zero = nullptr;
    if (result.first_zero_time)
      first_zero = {{"t", *result.first_zero_time}, {"wheel", result.first_zero_wheel}};
    nlohmann::json paper = nlohmann::json::object();
    for (const auto& [key, t] : scenario.paper_times) paper[key] = t;
    if (scenario.paper_first_zero_wheel)
      paper["first_zero_wheel"] = *scenario.paper_first_zero_wheel;
    const nlohmann::json j = {{"scenario", scenario.name},
                              {"vehicle", scenario.vehicle->params().name},
                              {"duration", scenario.duration},
                              {"margin", scenario.margin},
                              {"events", events},
                              {"first_zero", first_zero},
                              {"paper", paper},
                              {"steps", result.simulation.steps},
                              {"samples", samples}};
    std::cout << j.dump(2) << "\n";
    return kOk;
  }

  std::cout << "scenario " << scenario.name;
  if (!scenario.description.empty()) std::cout << ": " << scenario.description;
  std::cout << "\nvehicle " << scenario.vehicle->params().name << ", duration " << scenario.duration
            << " s, margin eps = " << scenario.margin << " N, " << result.simulation.steps
            << " integrator steps\n\n";
  std::printf("%-11s %-42s %10s %10s\n", "event", "meaning", "ours [s]", "paper [s]");
  static const char* meanings[] = {"N1 reaches 0",
                                   "N2 reaches 0",
                                   "N3 reaches 0",
                                   "N1 reaches eps",
                                   "N2 reaches eps",
                                   "N3 reaches eps",
                                   "|U| leaves ball r2 (Theorem 2)",
                                   "|U| leaves ball r3 (Theorem 3)",
                                   "|U| leaves ball r4 (Theorem 4, T = v'Kv/2)"};
  for (std::size_t e = 0; e < names.size(); ++e)
    std::printf("%-11s %-42s %10s %10s\n", names[e].c_str(), meanings[e],
                formatTime(result.events[e]).c_str(),
                formatTime(paperTime(scenario, names[e])).c_str());
  std::cout << "\nfirst reaction to reach 0: ";
  if (result.first_zero_time)
    std::cout << "N" << result.first_zero_wheel << " at " << formatTime(result.first_zero_time)
              << " s";
  else
    std::cout << "none within " << scenario.duration << " s";
  const auto paper_first = paperTime(scenario, "first_zero");
  if (paper_first || scenario.paper_first_zero_wheel) {
    std::cout << "  (paper: ";
    if (scenario.paper_first_zero_wheel)
      std::cout << "N" << *scenario.paper_first_zero_wheel << " ";
    if (paper_first) std::cout << "at " << *paper_first << " s";
    std::cout << ")";
  }
  std::cout << "\n";
  if (!scenario.paper_note.empty()) std::cout << "note: " << scenario.paper_note << "\n";
  std::cout << "samples: " << samples << " (" << result.simulation.t.size() << " rows)\n";
  return kOk;
}

}  // namespace

void addSimulateCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Simulate a scenario; report when reactions reach 0 or eps and when |U| leaves "
      "the Theorem 2-4 balls");
  sub->add_option("SCENARIO", opts->file, "scenario JSON file")->required();
  sub->add_flag("--json", opts->json, "print one JSON object");
  sub->add_option("--samples", opts->samples,
                  "CSV file for the samples (default out/<scenario name>_samples.csv)");
  sub->add_option("--margin", opts->margin, "reaction margin eps [N] (overrides the scenario)");
  sub->add_option("--duration", opts->duration, "simulated time [s] (overrides the scenario)");
  sub->callback([opts, &run] { run = [opts] { return runSimulate(*opts); }; });
}

}  // namespace omniplan::cli
