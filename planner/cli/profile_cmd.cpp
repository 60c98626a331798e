// omniplan profile PATH.json: the minimum-time rest-to-rest speed profile along a given path
// (or along the path of a trajectory file), verified by re-simulation (docs/profiles.md §4).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

#include "commands.hpp"
#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/planner/profile_jobs.hpp"

namespace omniplan::cli {
namespace {

struct ProfileOptions {
  std::string file;
  std::optional<double> voltage_limit;
  std::optional<double> margin;
  std::optional<double> friction;
  std::optional<double> max_speed, max_yaw_rate, max_acceleration, max_yaw_acceleration;
  bool json = false;
  std::string out;
  std::string report;
};

int runProfile(const ProfileOptions& o) {
  namespace ranges = input_ranges;
  if (o.voltage_limit) ranges::voltageLimit(*o.voltage_limit, "--voltage-limit", true);
  if (o.friction) ranges::friction(*o.friction, "--friction");
  for (const auto& [option, name] : {std::pair{&o.max_speed, "--max-speed"},
                                     {&o.max_yaw_rate, "--max-yaw-rate"},
                                     {&o.max_acceleration, "--max-acceleration"},
                                     {&o.max_yaw_acceleration, "--max-yaw-acceleration"}})
    if (*option) ranges::motionCap(**option, name);
  const ProfileJobOutputs outputs{o.out, o.report};
  checkProfileJobOutputs(outputs);  // before the work, so that a failed run replaces nothing
  PathProblem problem = loadPathProblem(o.file);
  if (o.voltage_limit) problem.limits.voltage_limit = *o.voltage_limit;
  if (o.margin)
    problem.limits.reaction_margin =
        ranges::reactionMargin(*o.margin, *problem.vehicle, "--margin");
  if (o.friction) problem.limits.friction = *o.friction;
  problem.limits.max_speed = o.max_speed ? o.max_speed : problem.limits.max_speed;
  problem.limits.max_yaw_rate = o.max_yaw_rate ? o.max_yaw_rate : problem.limits.max_yaw_rate;
  problem.limits.max_acceleration =
      o.max_acceleration ? o.max_acceleration : problem.limits.max_acceleration;
  problem.limits.max_yaw_acceleration =
      o.max_yaw_acceleration ? o.max_yaw_acceleration : problem.limits.max_yaw_acceleration;
  const Vehicle& vehicle = *problem.vehicle;
  const ProfileJobResult r = profileJob(problem, outputs);
  if (r.status != ProfileJobStatus::kVerified) {
    std::cerr << "omniplan profile: " << r.message << "\n";
    return r.status == ProfileJobStatus::kNoProfile ? kNoSolution : kVerificationFailed;
  }
  const Path& path = *r.path;
  const VerifiedPathProfile& verified = r.verified;
  const SpeedProfile& profile = verified.solved.profile;
  const ProfileVerification& check = verified.check;
  const nlohmann::json& j = r.json;
  if (o.json) {
    std::cout << j.dump(1) << "\n";
    return kOk;
  }
  std::printf("omniplan profile: %s, vehicle %s, %zu samples%s, length s = %.6g\n",
              problem.name.c_str(), vehicle.params().name.c_str(), path.size(),
              problem.closed ? " (closed)" : "", path.length());
  std::printf("limits: Umax = %g V, eps = %g N, friction %s\n", problem.limits.voltage_limit,
              problem.limits.reaction_margin,
              problem.limits.friction ? std::to_string(*problem.limits.friction).c_str() : "none");
  auto printCap = [](const char* name, const std::optional<double>& cap, double peak,
                     const char* unit) {
    if (cap) std::printf("  %s = %g %s (replayed peak %.5g)\n", name, *cap, unit, peak);
  };
  printCap("max_speed", problem.limits.max_speed, check.max_speed, "m/s");
  printCap("max_yaw_rate", problem.limits.max_yaw_rate, check.max_yaw_rate, "rad/s");
  printCap("max_acceleration", problem.limits.max_acceleration, check.max_acceleration, "m/s^2");
  printCap("max_yaw_acceleration", problem.limits.max_yaw_acceleration, check.max_yaw_acceleration,
           "rad/s^2");
  std::printf("minimum time rest to rest: %.6f s (discrete reachability), peak rate %.5f\n",
              profile.duration(), j["peak_rate"].get<double>());
  if (verified.margin_added > 0)
    std::printf(
        "solved with eps raised by %.4f N: the first profile's replay dipped below eps "
        "between knots (%d solves)\n",
        verified.margin_added, verified.attempts);
  std::printf("binding constraint, share of the time:\n");
  for (const auto& [name, time] : r.binding_time)
    std::printf("  %-18s %5.1f %%\n", name.c_str(), 100 * time / profile.duration());
  std::printf("replay of its voltages (%s, %zu checks at 1 ms): PASSED\n", check.control.c_str(),
              check.checks);
  std::printf("  min N - eps = %.5f N at t = %.3f s, max |U| = %.6f V", check.min_reaction_margin,
              check.min_reaction_margin_time, check.max_voltage);
  if (check.min_friction_margin)
    std::printf(", min mu N - |F| = %.5f N", *check.min_friction_margin);
  std::printf("\n  drift from the profile: rate %.2e, position %.2e m, final speed %.2e m/s\n",
              check.max_rate_error, check.max_position_error, check.final_speed);
  if (!o.out.empty()) std::printf("wrote %s\n", o.out.c_str());
  if (!o.report.empty()) std::printf("wrote %s\n", o.report.c_str());
  return kOk;
}

}  // namespace

void addProfileCommand(CLI::App& app, Runner& run) {
  auto o = std::make_shared<ProfileOptions>();
  CLI::App* sub = app.add_subcommand(
      "profile",
      "Minimum-time rest-to-rest speed profile along a given path (or trajectory's path)");
  sub->add_option("PATH", o->file, "path JSON file, or a trajectory file")->required();
  sub->add_option("--voltage-limit", o->voltage_limit, "U_max [V] (overrides the file; inf: none)")
      ->check(finiteOrInf());
  sub->add_option("--margin", o->margin, "reaction margin eps [N] (overrides the file)");
  sub->add_option("--friction", o->friction, "friction coefficient mu (overrides the file)");
  sub->add_option("--max-speed", o->max_speed, "cap on |v_S| [m/s] (overrides the file)");
  sub->add_option("--max-yaw-rate", o->max_yaw_rate,
                  "cap on |yaw rate| [rad/s] (overrides the file)");
  sub->add_option("--max-acceleration", o->max_acceleration,
                  "cap on |a_S| [m/s^2] (overrides the file)");
  sub->add_option("--max-yaw-acceleration", o->max_yaw_acceleration,
                  "cap on |yaw acceleration| [rad/s^2] (overrides the file)");
  sub->add_flag("--json", o->json, "print one JSON object");
  sub->add_option("--out", o->out, "also write the JSON object to this file");
  sub->add_option("--report", o->report, "write an SVG report");
  sub->callback([o, &run] { run = [o] { return runProfile(*o); }; });
}

}  // namespace omniplan::cli
