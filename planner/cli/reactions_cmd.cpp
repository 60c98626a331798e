// omniplan reactions VEHICLE.json --v v1,v2,v3 --u U1,U2,U3 [--margin E] [--json]:
// v̇, the normal and traction reactions, f(v), C^N and the no-overturn conditions at one state.
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/constraints/reaction_condition.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

namespace omniplan::cli {
namespace {

struct ReactionsOptions {
  std::string file;
  std::string v_text, u_text;
  double margin = 0;  // ε
  bool json = false;
};

void printVector(const char* name, const Vec3& x, const char* unit) {
  std::cout << std::left << std::setw(10) << name << "= [" << x(0) << ", " << x(1) << ", " << x(2)
            << "]" << unit << "\n";
}

const char* verdict(bool holds) {
  return holds ? "holds" : "does not hold";
}

int runReactions(const ReactionsOptions& o) {
  const Vehicle vehicle = loadVehicle(o.file);
  Vec3 v, U;
  parseVec3(o.v_text, v, input_ranges::kMaxSpeed);  // already validated
  parseVec3(o.u_text, U, input_ranges::kMaxVoltage);
  const double eps = input_ranges::reactionMargin(o.margin, vehicle, "--margin");

  const ReactionCondition theorem1(vehicle, eps);
  const Vec3 vdot_value = vdot(vehicle, v, U);
  const Vec3 N = reactions(vehicle, v, U);
  const Vec3 F = traction(vehicle, v, U);
  const Vec3 f = reactionOffset(vehicle, v);
  const double speed = std::hypot(v(0), v(1));      // v_S
  const double yaw_rate = v(2) / vehicle.lambda();  // ω = θ̇
  const double energy = kineticEnergy(vehicle, v);  // H = ½vᵀKv
  const double r2 = theorem2Radius(vehicle, v, eps);
  const double r3 = theorem3Radius(vehicle, speed, yaw_rate, eps);
  const double r4 = Theorem4Bound(vehicle).radius(energy, eps);
  const double u_norm = U.norm();
  const bool holds1 = theorem1.holds(v, U);
  const bool holds2 = u_norm < r2, holds3 = u_norm < r3, holds4 = u_norm < r4;
  // The ranges keep these finite; a vehicle at the edge of its own ranges is still refused here
  // rather than printed as inf or nan.
  if (!(vdot_value.allFinite() && N.allFinite() && F.allFinite() && f.allFinite() &&
        std::isfinite(r2) && std::isfinite(r3) && std::isfinite(energy)))
    throw InputError("--v", "the reactions at this state are not finite numbers");

  if (o.json) {
    namespace jf = json_fields;
    const nlohmann::json j = {
        {"vdot", jf::toJson(vdot_value)},
        {"N", jf::toJson(N)},
        {"F", jf::toJson(F)},
        {"f", jf::toJson(f)},
        {"C", jf::toJson(vehicle.CN())},
        {"r2", r2},
        {"r3", r3},
        {"r4", r4},
        {"holds",
         {{"theorem1", holds1}, {"theorem2", holds2}, {"theorem3", holds3}, {"theorem4", holds4}}}};
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
    return kOk;
  }

  std::cout << std::setprecision(10);
  std::cout << "vehicle " << vehicle.params().name << "\n";
  printVector("v", v, "  (v1, v2 in m/s; v3 = Lambda * theta_dot)");
  printVector("U", U, " V");
  std::cout << "margin    = " << eps << " N\n";
  printVector("vdot", vdot_value, "");
  printVector("N", N, " N  (normal reactions)");
  printVector("F", F, " N  (traction along the roller axes)");
  printVector("f(v)", f, " N  (normal reactions at U = 0)");
  std::cout << "C^N (N = f(v) + C^N U; rows per wheel, N/V) =\n";
  for (int i = 0; i < 3; ++i)
    std::cout << "  " << std::setw(18) << vehicle.CN()(i, 0) << std::setw(18) << vehicle.CN()(i, 1)
              << std::setw(18) << vehicle.CN()(i, 2) << "\n";
  std::cout << "speed v_S = " << speed << " m/s, yaw rate = " << yaw_rate
            << " rad/s, kinetic energy H = " << energy << " J\n";
  std::cout << "|U| = " << u_norm << " V\n";
  std::cout << "r2 = " << r2 << " V  (Theorem 2: from v)\n";
  std::cout << "r3 = " << r3 << " V  (Theorem 3: from speed and yaw rate)\n";
  std::cout << "r4 = " << r4 << " V  (Theorem 4: from kinetic energy)\n";
  std::cout << "theorem1 (every N_i >= margin, exact): " << verdict(holds1) << "\n";
  std::cout << "theorem2 (|U| < r2): " << verdict(holds2) << "\n";
  std::cout << "theorem3 (|U| < r3): " << verdict(holds3) << "\n";
  std::cout << "theorem4 (|U| < r4): " << verdict(holds4) << "\n";
  return kOk;
}

}  // namespace

void addReactionsCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<ReactionsOptions>();
  CLI::App* sub =
      app.add_subcommand("reactions", "Reactions and no-overturn conditions at one state");
  sub->add_option("VEHICLE", opts->file, "vehicle JSON file")->required();
  sub->add_option("--v", opts->v_text, "pseudovelocities v1,v2,v3 (v3 = Lambda * theta_dot)")
      ->required()
      ->check(threeNumbers(input_ranges::kMaxSpeed, "m/s"));
  sub->add_option("--u", opts->u_text, "motor voltages U1,U2,U3 [V]")
      ->required()
      ->check(threeNumbers(input_ranges::kMaxVoltage, "V"));
  sub->add_option("--margin", opts->margin, "reaction margin epsilon [N] (default 0)")
      ->check(finiteNonNegative());
  sub->add_flag("--json", opts->json, "print one JSON object");
  sub->callback([opts, &run] { run = [opts] { return runReactions(*opts); }; });
}

}  // namespace omniplan::cli
