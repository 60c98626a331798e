// omniplan verify TRAJ.json: the closed-loop robust verification (checkRobustness without the
// corner check, docs/feedback.md §3) of a trajectory with its feedback, for the nominal vehicle,
// every vertex of the uncertainty box and seeded random samples; here only its options and what it
// prints.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/robustness.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/report/report.hpp"

namespace omniplan::cli {
namespace {

struct VerifyArguments {
  std::string trajectory, map, uncertainty, initial_error, report, feedback_weights;
  MapOverrideArguments map_overrides;  // a bare grid's --start and --goal, or any map's
  std::size_t samples = kDefaultClosedLoopSamples;
  unsigned long seed = 1;
  ClosedLoopOptions options;
  bool json = false, quiet = false;
};

// "key=value,key=value": finite numbers by name, each key once and one of `known`.
nlohmann::json parseAssignments(const std::string& text, const std::string& field,
                                std::initializer_list<const char*> known) {
  nlohmann::json out = nlohmann::json::object();
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const std::size_t equals = item.find('=');
    const std::string key = item.substr(0, equals);
    if (equals == std::string::npos || key.empty())
      throw InputError(field, "expected key=value items separated by commas, got '" + item + "'");
    if (std::find_if(known.begin(), known.end(), [&](const char* k) { return key == k; }) ==
        known.end()) {
      std::string names;
      for (const char* k : known) names += (names.empty() ? "" : ", ") + std::string(k);
      throw InputError(field + "." + key, "unknown (known: " + names + ")");
    }
    if (out.contains(key)) throw InputError(field + "." + key, "given twice");
    const std::string number = item.substr(equals + 1);
    char* end = nullptr;
    const double value = std::strtod(number.c_str(), &end);
    if (number.empty() || *end != '\0' || !std::isfinite(value))
      throw InputError(field + "." + key, "must be a finite number, not '" + number + "'");
    out[key] = value;
  }
  return out;
}

// x=..,y=..,theta=..,v1=..,v2=..,v3=..: the start error of the measured state (others 0).
Vec6 parseInitialError(const std::string& text) {
  const char* names[6] = {"x", "y", "theta", "v1", "v2", "v3"};
  const nlohmann::json j = parseAssignments(
      text, "--initial-error", {names[0], names[1], names[2], names[3], names[4], names[5]});
  Vec6 e = Vec6::Zero();
  for (int i = 0; i < 6; ++i)
    if (j.contains(names[i])) e(i) = j[names[i]].get<double>();
  return e;
}

int runVerify(VerifyArguments& a) {
  a.options.initial_error = parseInitialError(a.initial_error);
  // Bad options are refused before any file is read or run.
  std::optional<ParameterUncertainty> given;
  if (!a.uncertainty.empty())
    given = parseUncertainty(
        json_fields::parseText(a.uncertainty, "--uncertainty", "--uncertainty"), "--uncertainty");
  std::optional<TrackingWeights> weights;
  if (!a.feedback_weights.empty())
    weights = trackingWeightsFromJson(
        json_fields::parseText(a.feedback_weights, "--feedback-weights", "--feedback-weights"),
        "--feedback-weights");
  if (!a.report.empty()) checkOutputPath(a.report, "--report");
  Trajectory trajectory = readTrajectoryFile(a.trajectory);
  if (weights)  // the file's gains replaced by those of these weights, its reserve kept
    trajectory.feedback = computeFeedback(
        trajectory, *weights, trajectory.feedback ? trajectory.feedback->voltage_reserve : 0.0);
  Map map = loadMapWith(a.map.empty() ? trajectory.map : a.map, a.map_overrides);
  if (given) map = withUncertainty(map, *given, "--uncertainty");
  if (!a.quiet)  // progress only with a box: more runs than the nominal one
    a.options.progress = [](std::size_t done, std::size_t total) {
      if (total > 1 && (done % 25 == 0 || done == total))
        std::cerr << "verify: " << done << " of " << total << " closed-loop runs\n";
    };
  RobustnessOptions checks;
  checks.uncertainty = given;  // else the trajectory's own block, else the map's
  checks.open_loop = false;
  checks.samples = a.samples;
  checks.seed = a.seed;
  checks.closed_loop = a.options;
  const RobustnessReport robustness = checkRobustness(map, trajectory, checks);
  const ClosedLoopReport& report = *robustness.closed_loop;
  if (!a.report.empty()) {
    ReportOptions options;
    options.closed_loop = &report;
    writeReport(a.report, map, trajectory,
                verifyTrajectory(map, trajectory, a.options.verification), options);
  }
  if (a.json) {
    nlohmann::json j = report.toJson();
    j["trajectory"] = a.trajectory;
    j["map"] = map.name;
    j["uncertainty"] = toJson(robustness.uncertainty);
    j["vertices"] = robustness.vertices;
    j["samples"] = robustness.samples;
    j["seed"] = a.seed;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "trajectory " << a.trajectory << " on map " << map.name << ": "
              << report.runs.size() << " runs (nominal, " << robustness.vertices << " vertices, "
              << robustness.samples << " samples, seed " << a.seed << ")\n"
              << report.summaryText();
    if (report.runs.size() > 1)
      std::cout << "  worst vehicle's deviation: " << report.runs[report.worst].deviation.dump()
                << "\n";
    if (!a.report.empty()) std::cout << "report: " << a.report << "\n";
  }
  return report.passed ? kOk : kVerificationFailed;
}

}  // namespace

void addVerifyCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<VerifyArguments>();
  CLI::App* sub = app.add_subcommand(
      "verify",
      "Closed-loop verification of a trajectory with its feedback under parameter "
      "uncertainty (exit 4 when any run fails)");
  sub->add_option("TRAJ", a->trajectory, "trajectory file")->required();
  sub->add_option("--map", a->map,
                  "map file (JSON, or a map_server YAML occupancy grid with --start and --goal) "
                  "or shipped map name (default: the trajectory's map)");
  addMapOverrideOptions(sub, a->map_overrides);
  sub->add_option("--uncertainty", a->uncertainty,
                  "parameter tolerances as a JSON object like the map's \"uncertainty\" block "
                  "(default: the trajectory's block, else the map's, else none)");
  sub->add_option("--samples", a->samples,
                  "random parameter samples besides the nominal vehicle and the box's vertices "
                  "(100)");
  sub->add_option("--seed", a->seed, "seed of the random samples (1)");
  sub->add_option("--report", a->report,
                  "SVG report with the band of N_i(t) over the runs and the tracking error");
  sub->add_option("--initial-error", a->initial_error,
                  "start error of the measured state: x=..,y=..,theta=..,v1=..,v2=..,v3=.. "
                  "(each 0 unless given)");
  addFeedbackWeightsOption(sub, a->feedback_weights, ": the gains are recomputed with them");
  sub->add_option("--tracking-tolerance", a->options.tracking_tolerance,
                  "largest position tracking error [m] (0.05)");
  sub->add_flag("--json", a->json, "print one JSON object");
  sub->add_flag("--quiet", a->quiet, "no progress on stderr");
  sub->callback([a, &run] { run = [a] { return runVerify(*a); }; });
}

}  // namespace omniplan::cli
