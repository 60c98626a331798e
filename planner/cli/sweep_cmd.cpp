// omniplan sweep [VEHICLE.json] [--map MAP] --param NAME=LO:HI:N [--param ...]: a vehicle design
// sweep (sweepVehicles, docs/design.md §1); here only its options and what it prints.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "omniplan/bench/bench.hpp"
#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"
#include "omniplan/kinodynamic/ompl_messages.hpp"
#include "omniplan/planner/vehicle_sweep.hpp"

namespace omniplan::cli {
namespace {

struct SweepArguments {
  std::string vehicle;  // "": the map's vehicle, or without a map the paper's symmetric one
  std::string map;      // "": no plans
  std::vector<std::string> params;
  std::string v_text = "0,0,0";
  std::optional<double> voltage, friction;  // none: the map's, else 24 V and no friction
  double margin = 0;
  double radius = 1;
  double time_limit = 30;
  unsigned long seed = 1;
  int jobs = 0;  // 0: one per hardware thread
  SweepOutputs outputs;
  bool json = false, progress = false, quiet = false;
};

// The progress line on stderr: redrawn in place on a terminal, else about 20 lines in all.
SweepProgress progressPrinter(const SweepArguments& a) {
  const bool tty = ::isatty(2) == 1;
  if (a.quiet || !(a.progress || tty)) return {};
  const auto start = std::chrono::steady_clock::now();
  auto shown = std::make_shared<std::size_t>(0);
  return [tty, start, shown](std::size_t done, std::size_t total) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string text = "sweep: " + bench::progressText(done, total, elapsed);
    if (tty) {
      std::cerr << "\r\033[K" << text << (done == total ? "\n" : "") << std::flush;
    } else if (done == total || done * 20 / total > *shown) {
      *shown = done * 20 / total;
      std::cerr << text << "\n";
    }
  };
}

SweepInput sweepInput(const SweepArguments& a, std::string& title) {
  SweepInput in;
  for (const std::string& text : a.params) in.parameters.push_back(parseSweepParameter(text));
  if (!a.map.empty()) in.map = loadMapWith(resolveMapFile(a.map), MapOverrides{});
  // The base vehicle in file form: VEHICLE, else the map's, else the paper's.
  const std::string file =
      !a.vehicle.empty() || in.map ? a.vehicle : defaultMapDir() + "/vehicles/paper_symmetric.json";
  const Vehicle vehicle = file.empty() ? *in.map->vehicle : loadVehicle(file);
  in.vehicle = vehicleParamsToJson(vehicle.givenParams());    // a motor block as given
  parseVec3(a.v_text, in.velocity, input_ranges::kMaxSpeed);  // validated while parsing
  in.limits.voltage_limit = a.voltage.value_or(in.map ? in.map->limits.voltage : 24.0);
  in.limits.reaction_margin = a.margin;
  in.limits.friction = a.friction ? a.friction : in.map ? in.map->limits.friction : std::nullopt;
  in.radius = a.radius;
  in.plan.time_limit = a.time_limit;
  in.plan.seed = a.seed;
  in.jobs = a.jobs;
  title = "omniplan sweep: " + vehicle.params().name + (in.map ? " on " + in.map->name : "") + ",";
  for (std::size_t k = 0; k < in.parameters.size(); ++k)
    title += (k ? " x " : " ") + in.parameters[k].name;
  return in;
}

int runSweep(const SweepArguments& a) {
  checkSweepOutputs(a.outputs);  // before the work: a refused path costs no sweep
  std::string title;
  const SweepInput input = sweepInput(a, title);
  const OmplMessages ompl_messages(std::cerr, true, "sweep");  // rows give each plan's outcome
  const SweepResult result = sweepVehicles(input, progressPrinter(a));
  writeSweepOutputs(result, a.outputs, title);
  if (a.json) {
    std::cout << sweepJson(result, input).dump(1) << "\n";
    return kOk;
  }
  std::cout << sweepTable(result);
  for (const std::string& file : {a.outputs.csv_file, a.outputs.plot_file})
    if (!file.empty()) std::cout << "wrote " << file << "\n";
  return kOk;
}

}  // namespace

void addSweepCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<SweepArguments>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "Vehicle design sweep: one or two vehicle parameters over a grid, and per vehicle its "
      "static margin, Theorem 2 radius, straight acceleration, circle speed and lap time, and "
      "with --map the plan's duration");
  sub->add_option("VEHICLE", a->vehicle,
                  "base vehicle file (default: the map's vehicle, else the paper's symmetric one)");
  sub->add_option("--map", a->map,
                  "also plan on this map (file or shipped map name) with each vehicle, under the "
                  "map's own limits");
  sub->add_option("--param", a->params,
                  "NAME=LO:HI:N: the vehicle file's key NAME (mass, wheels.distance, "
                  "wheels[1].distance, motor.gear_ratio, ...) at N values from LO to HI; once or "
                  "twice")
      ->required()
      ->allow_extra_args(false);
  sub->add_option("--v", a->v_text,
                  "pseudovelocities v1,v2,v3 of theorem2_radius (v3 = Lambda * theta_dot; "
                  "default 0,0,0)")
      ->check(threeNumbers(input_ranges::kMaxSpeed, "m/s"));
  sub->add_option("--margin", a->margin, "reaction margin eps [N] (default 0)")
      ->check(finiteNonNegative());
  sub->add_option("--voltage", a->voltage,
                  "voltage limit U_max [V] (default: the map's with --map, else 24)");
  sub->add_option("--friction", a->friction,
                  "friction coefficient mu: adds |F_i| <= mu N_i (default: the map's with --map, "
                  "else none)");
  sub->add_option("--radius", a->radius, "circle radius [m] (default 1)");
  sub->add_option("--time-limit", a->time_limit,
                  "with --map: wall-clock limit of each plan's searches [s] (30)");
  sub->add_option("--seed", a->seed, "with --map: each plan's random seed (1)")
      ->check(wholeNumber(0, UINT64_MAX));
  sub->add_option("--jobs", a->jobs,
                  "vehicles evaluated in parallel (default: one per hardware "
                  "thread; with --map each plan then runs on one)")
      ->check(wholeNumber(1, 1024));
  sub->add_option("--out", a->outputs.csv_file, "write the table as CSV to this file");
  sub->add_option("--plot", a->outputs.plot_file,
                  "write an SVG: a line per metric (one parameter) or heat maps (two)");
  sub->add_flag("--json", a->json, "print one JSON object instead of the table");
  sub->add_flag("--progress", a->progress,
                "a progress line on stderr even when it is not a terminal");
  sub->add_flag("--quiet", a->quiet, "no progress line");
  sub->callback([a, &run] { run = [a] { return runSweep(*a); }; });
}

}  // namespace omniplan::cli
