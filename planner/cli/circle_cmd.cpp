// omniplan circle [VEHICLE.json] --radius R: how fast the vehicle may speed up, run and brake on a
// circle without N_i < ε or |U_i| > U_max (docs/profiles.md §3).
#include <fmt/core.h>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"
#include "omniplan/planner/profile_jobs.hpp"

namespace omniplan::cli {
namespace {

struct CircleOptions {
  std::string vehicle;  // empty: the paper's symmetric vehicle
  double radius = 1.0;
  std::string direction = "ccw";
  std::string heading = "tangent";
  double course_angle = 0;
  double voltage_limit = 48;
  double margin = 0;
  std::optional<double> friction;
  std::optional<double> laps;
  double uniform_accel = 0.04;  // rev/s²
  int samples = 2000;
  double knot_interval = 2e-3;
  bool json = false;
  std::string out;
  std::string report;
};

std::string row(const CircleAnalysis& a, int k) {
  return k >= 0 ? a.constraint_names[k] : std::string("none");
}

void printAnalysis(const CircleAnalysis& a, const std::string& vehicle_name) {
  const bool tangent = a.spec.heading == CircleHeading::Tangent;
  std::cout << "omniplan circle: " << vehicle_name
            << ", R = " << fmt::format("{:.6g}", a.spec.radius) << " m, "
            << (a.spec.clockwise ? "clockwise" : "counterclockwise") << ", "
            << (tangent ? "tangent heading (v1 = 0, v2 = R w, v3 = +-Lambda w)"
                        : "fixed heading theta = " + fmt::format("{:.6g}", a.spec.course_angle) +
                              " rad (v3 = 0)")
            << "\n";
  std::cout << "limits: Umax = " << fmt::format("{:.6g}", a.limits.voltage_limit)
            << " V, eps = " << fmt::format("{:.6g}", a.limits.reaction_margin) << " N, friction "
            << (a.limits.friction ? "mu = " + fmt::format("{:.6g}", *a.limits.friction)
                                  : std::string("none"))
            << " (" << a.constraint_names.size() << " constraint rows)\n";
  std::cout << "s = orbit angle [rad], w = ds/dt [rad/s]; multiply by R for m, m/s, m/s^2\n\n";
  std::cout << (tangent ? "admissible tangential acceleration dw/dt vs w [rad/s^2]:\n"
                        : "dw/dt admissible at every phase vs w [rad/s^2]:\n");
  std::cout << "  w [rad/s]   lowest      highest     bound by (lowest / highest)\n";
  const std::size_t step = std::max<std::size_t>(1, a.rates.size() / 10);
  for (std::size_t r = 0; r < a.rates.size(); r += step) {
    AccelInterval all;
    for (const auto& phase_row : a.intervals) {
      const AccelInterval& i = phase_row[r];
      if (i.lo > all.lo) all.lo = i.lo, all.lo_constraint = i.lo_constraint;
      if (i.hi < all.hi) all.hi = i.hi, all.hi_constraint = i.hi_constraint;
    }
    std::printf(
        "  %-10.4f  %-10s  %-10s  %s\n", a.rates[r],
        all.empty() ? "empty" : fmt::format("{:.4f}", all.lo).c_str(),
        all.empty() ? "" : fmt::format("{:.4f}", all.hi).c_str(),
        all.empty() ? "" : (row(a, all.lo_constraint) + " / " + row(a, all.hi_constraint)).c_str());
  }
  if (!tangent) {
    std::cout << "\nby phase (phase = orbit angle, platform at fixed heading):\n"
              << "  phase [deg]  max steady w  max w (MVC)  interval at rest\n";
    const std::size_t every = std::max<std::size_t>(1, a.steady_phases.size() / 12);
    for (std::size_t k = 0; k < a.steady_phases.size(); k += every)
      std::printf("  %-11.1f  %-12.5f  %-11.5f  [%.4f, %.4f]\n", a.steady_phases[k] * 180 / kPi,
                  a.steady_by_phase[k], a.max_rate_by_phase[k], a.rest_by_phase[k].lo,
                  a.rest_by_phase[k].hi);
  }
  std::cout << "\nmax steady rate w* = " << fmt::format("{:.6f}", a.max_steady_rate) << " rad/s ("
            << fmt::format("{:.4f}", a.max_steady_rate * a.spec.radius) << " m/s), bound by "
            << row(a, a.steady_binding)
            << (tangent ? ""
                        : " at phase " + fmt::format("{:.2f}", a.steady_phase * 180 / kPi) + " deg")
            << "\n";
  std::cout << "highest rate with any admissible acceleration: "
            << fmt::format("{:.6f}", a.max_rate) << " rad/s\n";
  std::cout << "acceleration interval at rest" << (tangent ? "" : " (every phase)") << ": ["
            << fmt::format("{:.6f}", a.accel_at_rest.lo) << ", "
            << fmt::format("{:.6f}", a.accel_at_rest.hi) << "] rad/s^2, bound by "
            << row(a, a.accel_at_rest.lo_constraint) << " / "
            << row(a, a.accel_at_rest.hi_constraint) << "\n";
  std::cout << "time-optimal speed-up from rest: 95% of w* at "
            << fmt::format("{:.4f}", a.time_to_95) << " s, 99% at "
            << fmt::format("{:.4f}", a.time_to_99) << " s (" << a.speedup_method << ")\n";
  const UniformComparison& u = a.uniform;
  std::cout << "paper's uniform acceleration " << fmt::format("{:.6g}", u.accel / (2 * kPi))
            << " rev/s^2 (" << fmt::format("{:.4f}", u.accel)
            << " rad/s^2): unsafe at t = " << fmt::format("{:.4f}", u.unsafe_time)
            << " s (w = " << fmt::format("{:.4f}", u.unsafe_rate) << " rad/s, " << row(a, u.binding)
            << ")\n";
  if (u.optimum_time)
    std::cout << "  the time-optimal speed-up reaches that rate at t = "
              << fmt::format("{:.4f}", *u.optimum_time)
              << " s: " << fmt::format("{:.4f}", u.unsafe_time - *u.optimum_time) << " s sooner\n";
  else
    std::cout << "  the maximum-acceleration run meets the maximum velocity curve before that "
                 "rate (it is above the lap-wide limit)\n";
}

int runCircle(const CircleOptions& o) {
  namespace ranges = input_ranges;
  // Ranges that keep every grid and run finite (docs/formats.md §9).
  ranges::inRange(o.radius, 1e-3, ranges::kMaxCoordinate, "--radius", "m");
  if (o.direction != "ccw" && o.direction != "cw")
    throw InputError("--direction", "must be ccw or cw, not '" + o.direction + "'");
  if (o.heading != "tangent" && o.heading != "fixed")
    throw InputError("--heading", "must be tangent or fixed, not '" + o.heading + "'");
  ranges::inRange(o.course_angle, -ranges::kMaxAngle, ranges::kMaxAngle, "--course-angle", "rad");
  ranges::voltageLimit(o.voltage_limit, "--voltage-limit", true);
  if (o.friction) ranges::friction(*o.friction, "--friction");
  if (o.laps && !(*o.laps > 0 && *o.laps <= 1000))
    throw InputError("--laps", "must be in (0, 1000]");
  if (!(o.uniform_accel > 0 && o.uniform_accel <= 1000))
    throw InputError("--uniform-accel", "must be in (0, 1000] rev/s^2");
  ranges::inRange(o.knot_interval, 1e-5, 0.1, "--knot-interval", "s");
  const ProfileJobOutputs outputs{o.out, o.report};
  checkProfileJobOutputs(outputs);  // before the work, so that a failed run replaces nothing

  const std::string vehicle_file =
      o.vehicle.empty() ? defaultMapDir() + "/vehicles/paper_symmetric.json" : o.vehicle;
  const Vehicle vehicle = loadVehicle(vehicle_file);
  ranges::reactionMargin(o.margin, vehicle, "--margin");
  CircleJobInput input;
  input.spec.radius = o.radius;
  input.spec.clockwise = o.direction == "cw";
  input.spec.heading = o.heading == "tangent" ? CircleHeading::Tangent : CircleHeading::Fixed;
  input.spec.course_angle = o.course_angle;
  input.limits.voltage_limit = o.voltage_limit;
  input.limits.reaction_margin = o.margin;
  input.limits.friction = o.friction;
  input.analysis.uniform_accel = 2 * kPi * o.uniform_accel;
  input.laps = o.laps;
  input.lap_options.samples_per_lap = o.samples;
  input.lap_options.knot_interval = o.knot_interval;
  input.outputs = outputs;
  const CircleJobResult r = circleJob(vehicle, input);
  if (r.status != ProfileJobStatus::kVerified) {
    std::cerr << "omniplan circle: " << r.message << "\n";
    return r.status == ProfileJobStatus::kNoProfile ? kNoSolution : kVerificationFailed;
  }
  const CircleAnalysis& analysis = r.analysis;
  const ProfileVerification& speedup_check = *r.speedup_check;
  const std::optional<LapProfile>& laps = r.laps;
  const std::optional<ProfileVerification>& check = r.lap_check;
  const nlohmann::json& j = r.json;
  if (o.json) {
    std::cout << j.dump(1) << "\n";
  } else {
    printAnalysis(analysis, vehicle.params().name);
    std::cout << "  replay of the speed-up's voltages (" << speedup_check.checks
              << " checks at 1 ms): PASSED, min N - eps = "
              << fmt::format("{:.5f}", speedup_check.min_reaction_margin)
              << " N, max |U| = " << fmt::format("{:.6f}", speedup_check.max_voltage) << " V\n";
    if (laps) {
      std::cout << "\nminimum-time rest-to-rest profile for " << fmt::format("{:.6g}", *o.laps)
                << " laps: " << fmt::format("{:.6f}", laps->min_time) << " s (" << laps->method;
      if (laps->min_time_error_estimate)
        std::cout << ", first-order error estimate "
                  << fmt::format("{:.2g}", *laps->min_time_error_estimate) << " s";
      std::cout << "), peak rate " << fmt::format("{:.5f}", laps->peak_rate) << " rad/s";
      if (laps->cruise_time > 0)
        std::cout << ", cruising " << fmt::format("{:.3f}", laps->cruise_time) << " s";
      std::cout << ", " << laps->profile.t.size() << " knots\n";
      std::cout << "replay of its voltages (" << check->control << ", adaptive integrator, "
                << check->checks << " checks at 1 ms): " << (check->passed ? "PASSED" : "FAILED")
                << "\n  min N - eps = " << fmt::format("{:.5f}", check->min_reaction_margin)
                << " N at t = " << fmt::format("{:.3f}", check->min_reaction_margin_time)
                << " s, max |U| = " << fmt::format("{:.6f}", check->max_voltage) << " V";
      if (check->min_friction_margin)
        std::cout << ", min mu N - |F| = " << fmt::format("{:.5f}", *check->min_friction_margin)
                  << " N";
      std::cout << "\n  drift from the profile: rate "
                << fmt::format("{:.2e}", check->max_rate_error) << ", position "
                << fmt::format("{:.2e}", check->max_position_error) << " m, final speed "
                << fmt::format("{:.2e}", check->final_speed) << " m/s\n";
    }
    if (!o.out.empty()) std::cout << "wrote " << o.out << "\n";
    if (!o.report.empty()) std::cout << "wrote " << o.report << "\n";
  }
  return kOk;
}

}  // namespace

void addCircleCommand(CLI::App& app, Runner& run) {
  auto o = std::make_shared<CircleOptions>();
  CLI::App* sub = app.add_subcommand(
      "circle", "Maximum safe acceleration, steady speed and minimum-time laps on a circle");
  sub->add_option("VEHICLE", o->vehicle,
                  "vehicle JSON file (default: the paper's symmetric vehicle)");
  sub->add_option("--radius", o->radius, "circle radius R [m] (default 1)");
  sub->add_option("--direction", o->direction, "ccw or cw (default ccw)");
  sub->add_option("--heading", o->heading,
                  "tangent (eta axis along the velocity, as in the paper's Example II) or fixed "
                  "(pure translation); default tangent");
  sub->add_option("--course-angle", o->course_angle, "theta for --heading fixed [rad] (default 0)");
  sub->add_option("--voltage-limit", o->voltage_limit, "U_max [V] (default 48; inf: none)")
      ->check(finiteOrInf());
  sub->add_option("--margin", o->margin, "reaction margin eps [N] (default 0)");
  sub->add_option("--friction", o->friction, "friction coefficient mu: adds |F_i| <= mu N_i");
  sub->add_option("--laps", o->laps, "also the minimum-time rest-to-rest profile for L laps");
  sub->add_option(
      "--uniform-accel", o->uniform_accel,
      "the uniform acceleration compared against [rev/s^2] (default 0.04, the paper's)");
  sub->add_option("--samples", o->samples,
                  "samples per lap of the discrete method (fixed heading; default 2000)")
      ->check(wholeNumber(8, 1'000'000));
  sub->add_option("--knot-interval", o->knot_interval,
                  "time between knots of the exact tangent profile [s] (default 0.002)");
  sub->add_flag("--json", o->json, "print one JSON object");
  sub->add_option("--out", o->out, "also write the JSON object to this file");
  sub->add_option("--report", o->report, "write an SVG report");
  sub->callback([o, &run] { run = [o] { return runCircle(*o); }; });
}

}  // namespace omniplan::cli
