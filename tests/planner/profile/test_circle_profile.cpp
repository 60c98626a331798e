// Circle profiles: the tangent-heading values against a closed form built directly from the
// spec's §6 formulas, the paper's Example II, the exact run integrals against quadrature and
// time integration, re-simulation of lap profiles, and the `circle` / `profile` commands.
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/profile/circle_profile.hpp"
#include "omniplan/profile/path_profile_io.hpp"
#include "planner/profile/profile_fixtures.hpp"
#include "test_support/run_cli.hpp"

using namespace omniplan;
using nlohmann::json;
using test::limitsWith;
using test::paperVehicle;

namespace {

// ---- The tangent-heading constraints written out from the spec (§6, §3), independently ----
//
// Motion: v = (0, R_t ω, Λω), v̇ = (0, R_t ω̇, Λω̇) on a counterclockwise circle of radius R_t.
// The symmetric vehicle has ΣᵀΣ = diag(3/2, 3/2, 3ρ²/Λ²)/R², K = diag(a, a, c), and Σᵀ U = Q/c1
// with Q = K v̇ − (m/Λ)(v2 v3, −v1 v3, 0) + c2 ΣᵀΣ v solves to
//   U_i = (R/c1) [ (2/3)(cos φ_i Q1 + sin φ_i Q2) + Λ Q3 / (3ρ) ],   φ_i = β_i + π/2,
//   Q1 = −m R_t ω²,  Q2 = a R_t ω̇ + 3 c2 R_t ω / (2R²),  Q3 = c Λ ω̇ + 3 c2 ρ² ω / (Λ R²).
// N comes from the spec's symmetric closed form (symmetric::reactions).
struct TangentClosedForm {
  VehicleParams p = paperSymmetricParams();
  double radius = 1.0;  // R_t

  Vec3 voltages(double w, double wdot) const {
    const double R = p.wheel_radius, rho = p.wheels[0].distance, Lambda = std::sqrt(p.yaw_inertia);
    const double a = p.mass + 1.5 * p.wheel_spin_inertia / (R * R);
    const double c = 1 + 3 * p.wheel_spin_inertia * rho * rho / (p.yaw_inertia * R * R);
    const double Q1 = -p.mass * radius * w * w;
    const double Q2 = a * radius * wdot + 1.5 * p.motor_c2 * radius * w / (R * R);
    const double Q3 = c * Lambda * wdot + 3 * p.motor_c2 * rho * rho * w / (Lambda * R * R);
    Vec3 U;
    for (int i = 0; i < 3; ++i) {
      const double phi = p.wheels[i].axle_angle + M_PI / 2;
      U(i) = R / p.motor_c1 *
             (2.0 / 3.0 * (std::cos(phi) * Q1 + std::sin(phi) * Q2) + Lambda * Q3 / (3 * rho));
    }
    return U;
  }
  Vec3 reactions(double w, double wdot) const {
    const double Lambda = std::sqrt(p.yaw_inertia);
    return symmetric::reactions(p, Vec3(0, radius * w, Lambda * w), voltages(w, wdot));
  }
  // The nine constraints N_i − ε, U_max − U_i, U_max + U_i at (ω, ω̇).
  std::array<double, 9> constraints(double w, double wdot, double umax, double eps) const {
    const Vec3 N = reactions(w, wdot), U = voltages(w, wdot);
    return {N(0) - eps,  N(1) - eps,  N(2) - eps,  umax - U(0), umax - U(1),
            umax - U(2), umax + U(0), umax + U(1), umax + U(2)};
  }
};

}  // namespace

TEST_CASE("tangent heading: w* and the interval at rest match the spec's closed form",
          "[profile][circle]") {
  const TangentClosedForm closed;
  for (double umax : {1e6, 48.0, 24.0}) {
    for (double eps : {0.0, 1.5}) {
      INFO("U_max " << umax << ", eps " << eps);
      const int rows = umax > 1e5 ? 3 : 9;  // "no voltage limit": the reactions only
      // Each constraint is A ω̇ + B ω² + C ω + D (affine in ω̇ since U and N are).
      double lo = -INFINITY, hi = INFINITY, steady = INFINITY;
      for (int k = 0; k < rows; ++k) {
        auto g = [&](double w, double wdot) { return closed.constraints(w, wdot, umax, eps)[k]; };
        const double D = g(0, 0), A = g(0, 1) - D;
        const double B = 0.5 * (g(1, 0) + g(-1, 0)) - D, C = 0.5 * (g(1, 0) - g(-1, 0));
        if (A > 0) lo = std::max(lo, -D / A);
        if (A < 0) hi = std::min(hi, -D / A);
        // Smallest positive root where B ω² + C ω + D turns negative (textbook formula).
        const double disc = C * C - 4 * B * D;
        if (std::abs(B) < 1e-12 * (std::abs(C) + std::abs(D))) {
          if (C < 0) steady = std::min(steady, -D / C);
        } else if (disc > 0) {
          for (double r : {(-C - std::sqrt(disc)) / (2 * B), (-C + std::sqrt(disc)) / (2 * B)})
            if (r > 0 && 2 * B * r + C < 0) steady = std::min(steady, r);
        }
      }
      const CircleAnalysis analysis = analyzeCircle(paperVehicle(), CircleSpec{},
                                                    limitsWith(umax > 1e5 ? INFINITY : umax, eps));
      REQUIRE(analysis.max_steady_rate == Approx(steady).epsilon(1e-9));
      REQUIRE(analysis.accel_at_rest.lo == Approx(lo).epsilon(1e-9));
      REQUIRE(analysis.accel_at_rest.hi == Approx(hi).epsilon(1e-9));
    }
  }
  // And the library's rows are the same functions at any (ω, ω̇).
  const ProfileConstraintSet set(paperVehicle(), limitsWith(24.0, 0.5));
  const PhaseConstraints rows = circleConstraints(set, CircleSpec{}, 1.1);
  for (double w : {0.0, 0.7, 1.9})
    for (double wdot : {-3.0, 0.0, 2.0}) {
      const auto direct = closed.constraints(w, wdot, 24.0, 0.5);
      for (int k = 0; k < 9; ++k)
        REQUIRE(rows.rows[k].value(wdot, w) ==
                Approx(direct[k]).margin(1e-9 * (1 + std::abs(direct[k]))));
    }
}

TEST_CASE("Example II: the uniform acceleration becomes unsafe at 8.24 s", "[profile][circle]") {
  // Spec §9: without voltage limits a reaction first reaches 0 at t ≈ 8.24 s; wheel 3 for the
  // motion as written (counterclockwise), wheel 1 when the rotation is reversed.
  for (bool clockwise : {false, true}) {
    CircleSpec spec;
    spec.clockwise = clockwise;
    const CircleAnalysis analysis = analyzeCircle(paperVehicle(), spec, limitsWith(INFINITY, 0.0));
    REQUIRE(analysis.uniform.accel == Approx(2 * M_PI * 0.04));
    REQUIRE(analysis.uniform.unsafe_time == Approx(8.24).margin(0.005));
    REQUIRE(analysis.constraint_names[analysis.uniform.binding] ==
            (clockwise ? "N1 >= eps" : "N3 >= eps"));
    // The safe optimum gets there far sooner, and never later than the uniform run.
    REQUIRE(analysis.uniform.optimum_time);
    REQUIRE(*analysis.uniform.optimum_time < analysis.uniform.unsafe_time);
    // The uniform run at the time it fails: the reaction is 0 there (reaction = ε = 0).
    const double t = analysis.uniform.unsafe_time, a = analysis.uniform.accel;
    const TangentClosedForm closed;
    if (!clockwise) REQUIRE(closed.reactions(a * t, a)(2) == Approx(0).margin(1e-9));
  }
}

TEST_CASE("tangent run integrals: closed form against quadrature and time integration",
          "[profile][circle]") {
  for (const ProfileLimits& limits :
       {limitsWith(INFINITY, 0.0), limitsWith(48.0, 0.0), limitsWith(24.0, 1.0, 0.9)}) {
    const ProfileConstraintSet set(paperVehicle(), limits);
    const PhaseConstraints rows = circleConstraints(set, CircleSpec{}, 0.0);
    const double steady = maxSteadyRate(rows);
    for (bool upper : {true, false}) {
      const double top = 0.97 * steady;
      auto accel = [&](double w) {
        const AccelInterval i = admissibleAcceleration(rows, w);
        return upper ? i.hi : -i.lo;
      };
      const RateIntegral exact = tangentRunIntegral(rows, top, upper);
      using boost::math::quadrature::gauss_kronrod;
      // Quadrature piece by piece on a fine partition (the bound has kinks where rows cross).
      double time = 0, angle = 0;
      const int pieces = 64;
      for (int k = 0; k < pieces; ++k) {
        const double w0 = top * k / pieces, w1 = top * (k + 1) / pieces;
        time += gauss_kronrod<double, 31>::integrate([&](double w) { return 1 / accel(w); }, w0, w1,
                                                     10, 1e-13);
        angle += gauss_kronrod<double, 31>::integrate([&](double w) { return w / accel(w); }, w0,
                                                      w1, 10, 1e-13);
      }
      INFO((upper ? "accelerating" : "braking") << " to " << top);
      REQUIRE(exact.time == Approx(time).epsilon(1e-7));
      REQUIRE(exact.angle == Approx(angle).epsilon(1e-7));
      // Time integration of ω̇ = accel(ω) from rest reaches `top` at the same time.
      double w = 0, t = 0;
      const double h = 1e-4;
      while (true) {
        const double k1 = accel(w), k2 = accel(w + 0.5 * h * k1), k3 = accel(w + 0.5 * h * k2),
                     k4 = accel(w + h * k3);
        const double next = w + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        if (next >= top) {
          t += h * (top - w) / (next - w);
          break;
        }
        w = next;
        t += h;
      }
      REQUIRE(t == Approx(exact.time).epsilon(1e-5));
    }
  }
}

TEST_CASE("minimum-time laps are verified by re-simulating their voltages", "[profile][circle]") {
  struct Case {
    CircleHeading heading;
    double laps;
    ProfileLimits limits;
  };
  for (const Case& c : {Case{CircleHeading::Tangent, 0.5, limitsWith(48.0, 0.0)},
                        Case{CircleHeading::Tangent, 3.0, limitsWith(24.0, 1.0, 0.8)},
                        Case{CircleHeading::Fixed, 1.0, limitsWith(48.0, 0.0)},
                        Case{CircleHeading::Fixed, 0.7, limitsWith(24.0, 1.0, 0.8)}}) {
    CircleSpec spec;
    spec.heading = c.heading;
    spec.radius = 0.8;
    LapProfileOptions options;
    options.samples_per_lap = 1000;
    const LapProfile laps = minimumTimeLaps(paperVehicle(), spec, c.limits, c.laps, options);
    const SpeedProfile& p = laps.profile;
    INFO(laps.method << ", " << c.laps << " laps: " << laps.min_time << " s");
    REQUIRE(p.s.back() == Approx(2 * M_PI * c.laps).epsilon(1e-9));
    REQUIRE(p.rate.front() == 0);
    REQUIRE(p.rate.back() == Approx(0).margin(1e-9));
    REQUIRE(p.t.back() == Approx(laps.min_time).epsilon(1e-12));
    for (std::size_t k = 1; k < p.t.size(); ++k) REQUIRE(p.t[k] > p.t[k - 1]);
    const ProfileVerification check = verifyProfile(paperVehicle(), c.limits, p);
    INFO("replay: min N - eps " << check.min_reaction_margin << " at "
                                << check.min_reaction_margin_time << ", max |U| "
                                << check.max_voltage << ", drift " << check.max_position_error
                                << " m");
    REQUIRE(check.passed);
    REQUIRE(check.checks >= static_cast<std::size_t>(laps.min_time / 1e-3));
    REQUIRE(check.min_reaction_margin >= -0.01);
    REQUIRE(check.max_voltage <= c.limits.voltage_limit + 1e-6);
    if (c.limits.friction) REQUIRE(*check.min_friction_margin >= -0.01);
    REQUIRE(check.max_position_error < 0.05);
    if (c.heading == CircleHeading::Fixed) REQUIRE(laps.min_time_error_estimate);
  }
}

TEST_CASE("tangent laps: a long run cruises at w*, a short one switches below it",
          "[profile][circle]") {
  const ProfileLimits limits = limitsWith(48.0, 0.0);
  const CircleSpec spec;
  const CircleAnalysis analysis = analyzeCircle(paperVehicle(), spec, limits);
  const LapProfile short_run = minimumTimeLaps(paperVehicle(), spec, limits, 0.25);
  REQUIRE(short_run.cruise_time == 0);
  REQUIRE(short_run.peak_rate < analysis.max_steady_rate);
  const LapProfile long_run = minimumTimeLaps(paperVehicle(), spec, limits, 5.0);
  REQUIRE(long_run.cruise_time > 0);
  REQUIRE(long_run.peak_rate == Approx(analysis.max_steady_rate).epsilon(1e-9));
  // Adding a lap at the top adds 2π / w*.
  const double six = minimumLapTime(paperVehicle(), spec, limits, 6.0);
  REQUIRE(six - long_run.min_time == Approx(2 * M_PI / analysis.max_steady_rate).epsilon(1e-9));
}

TEST_CASE("fixed heading: the lap-wide steady limit is the minimum over phases",
          "[profile][circle]") {
  CircleSpec spec;
  spec.heading = CircleHeading::Fixed;
  const ProfileLimits limits = limitsWith(48.0, 0.0);
  const CircleAnalysis analysis = analyzeCircle(paperVehicle(), spec, limits);
  const ProfileConstraintSet set(paperVehicle(), limits);
  double brute = INFINITY;
  for (int j = 0; j < 7200; ++j)
    brute = std::min(brute, maxSteadyRate(circleConstraints(set, spec, 2 * M_PI * j / 7200)));
  REQUIRE(analysis.max_steady_rate <= brute * (1 + 1e-12));
  REQUIRE(analysis.max_steady_rate == Approx(brute).epsilon(1e-6));
  // Steady motion at w* is safe at every phase (a lap at constant speed).
  for (int j = 0; j < 720; ++j) {
    const PhaseConstraints rows = circleConstraints(set, spec, 2 * M_PI * j / 720);
    REQUIRE(admissibleAcceleration(rows, analysis.max_steady_rate * (1 - 1e-9)).contains(0.0));
  }
  REQUIRE(analysis.time_to_95 < analysis.time_to_99);
  REQUIRE(std::isfinite(analysis.time_to_99));
}

TEST_CASE("the time-optimal speed-up from rest is verified by re-simulation", "[profile][circle]") {
  for (CircleHeading heading : {CircleHeading::Tangent, CircleHeading::Fixed}) {
    for (const ProfileLimits& limits : {limitsWith(48.0, 0.0), limitsWith(24.0, 1.0, 0.8)}) {
      CircleSpec spec;
      spec.heading = heading;
      const CircleAnalysis analysis = analyzeCircle(paperVehicle(), spec, limits);
      const SpeedProfile& run = analysis.speedup;
      REQUIRE(run.rate.back() == Approx(0.99 * analysis.max_steady_rate).epsilon(2e-3));
      REQUIRE(run.t.back() == Approx(analysis.time_to_99).epsilon(2e-2));
      const ProfileVerification check = verifyProfile(paperVehicle(), limits, run);
      INFO("min N - eps " << check.min_reaction_margin << ", max |U| " << check.max_voltage);
      REQUIRE(check.passed);
      REQUIRE(check.min_reaction_margin >= -0.01);
      REQUIRE(check.max_voltage <= limits.voltage_limit + 1e-6);
      REQUIRE(check.max_rate_error < 1e-2);
    }
  }
}

// ---- The commands ----

TEST_CASE("omniplan circle --json has the documented keys and values", "[profile][circle][cli]") {
  const test::CliResult r = test::runCli("circle --radius 1 --laps 1 --json");
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  const CircleAnalysis analysis =
      analyzeCircle(paperVehicle(), CircleSpec{}, limitsWith(48.0, 0.0));
  REQUIRE(j.at("max_steady_rate").get<double>() == Approx(analysis.max_steady_rate).epsilon(1e-12));
  REQUIRE(j.at("accel_interval_at_rest").size() == 2);
  REQUIRE(j["accel_interval_at_rest"][0].get<double>() == Approx(analysis.accel_at_rest.lo));
  REQUIRE(j["accel_interval_at_rest"][1].get<double>() == Approx(analysis.accel_at_rest.hi));
  REQUIRE(j.at("time_to_95").get<double>() == Approx(analysis.time_to_95));
  REQUIRE(j.at("time_to_99").get<double>() == Approx(analysis.time_to_99));
  REQUIRE(j.at("min_time").get<double>() ==
          Approx(minimumLapTime(paperVehicle(), CircleSpec{}, limitsWith(48.0, 0.0), 1.0)));
  const json& profile = j.at("profile");
  const std::size_t n = profile.at("t").size();
  REQUIRE(n > 100);
  for (const char* key : {"s", "rate", "controls", "reactions"})
    REQUIRE(profile.at(key).size() == n);
  REQUIRE(profile["controls"][0].size() == 3);
  REQUIRE(j.at("verification").at("passed").get<bool>());
}

TEST_CASE("omniplan circle: bad input is one line and exit 2 (option) or 1 (file), no file written",
          "[profile][circle][cli]") {
  const auto out = test::temporaryPath("circle_out", ".json");
  for (const auto& [args, code] : {std::pair<std::string, int>("--radius -2 --laps 1", 2),
                                   {"--heading sideways --laps 1", 2},
                                   {"--direction up", 2},
                                   {"--laps=-1", 2},
                                   {"--voltage-limit 0 --laps 1", 2},
                                   {"/nonexistent/vehicle.json --laps 1", 1}}) {
    const test::CliResult r = test::runCli("circle " + args + " --out '" + out.string() + "'");
    INFO(args << ": " << r.err);
    REQUIRE(r.exit_code == code);
    REQUIRE(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    REQUIRE(!std::filesystem::exists(out));
  }
  // A margin no state can meet (3 eps > m g = N1 + N2 + N3): refused as out of range.
  const test::CliResult r = test::runCli("circle --margin 30");
  REQUIRE(r.exit_code == 2);
  REQUIRE(r.err.rfind("omniplan: --margin: must be in [0, m g / 3)", 0) == 0);
  REQUIRE(std::count(r.err.begin(), r.err.end(), '\n') == 1);
}

TEST_CASE("omniplan circle --report writes a self-contained SVG", "[profile][circle][cli]") {
  const auto svg = test::temporaryPath("circle_report", ".svg");
  const test::CliResult r = test::runCli(
      "circle --heading fixed --laps 0.5 --samples 400 --report '" + svg.string() + "'");
  REQUIRE(r.exit_code == 0);
  const std::string text = test::readText(svg);
  REQUIRE(text.find("<svg") != std::string::npos);
  REQUIRE(text.find("</svg>") != std::string::npos);
  REQUIRE(text.find("Phase plane") != std::string::npos);
  REQUIRE(text.find("Normal reactions") != std::string::npos);
  REQUIRE(text.find("href") == std::string::npos);  // nothing external
  std::filesystem::remove(svg);
}

TEST_CASE("omniplan profile: a path file gives a verified profile, bad files exit 1",
          "[profile][cli]") {
  const std::string vehicle =
      std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_symmetric.json";
  json path = {{"name", "arc"},
               {"vehicle", vehicle},
               {"limits", {{"voltage", 24}, {"reaction_margin", 1.0}, {"friction", nullptr}}},
               {"samples", json::array()}};
  for (int k = 0; k <= 300; ++k) {
    const double a = M_PI * k / 300;
    path["samples"].push_back({std::cos(a), std::sin(a), 0.5 * a});
  }
  const auto file = test::writeTemporaryFile(path.dump());
  const test::CliResult r = test::runCli("profile '" + file.string() + "' --json");
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  REQUIRE(j.at("min_time").get<double>() > 0);
  REQUIRE(j.at("verification").at("passed").get<bool>());
  for (const char* key : {"t", "s", "rate", "controls", "reactions"})
    REQUIRE(j.at("profile").at(key).size() == j["profile"]["t"].size());

  // The shipped example runs too.
  REQUIRE(test::runCli("profile '" + std::string(OMNIPLAN_SOURCE_DIR) + "/maps/paths/s_curve.json'")
              .exit_code == 0);

  auto expectError = [&](json broken, const std::string& message) {
    const auto bad = test::writeTemporaryFile(broken.dump());
    const test::CliResult e = test::runCli("profile '" + bad.string() + "'");
    INFO(e.err);
    REQUIRE(e.exit_code == 1);
    REQUIRE(e.err == "omniplan: " + message + "\n");
    std::filesystem::remove(bad);
  };
  json no_samples = path;
  no_samples.erase("samples");
  expectError(no_samples, "path.samples: missing");
  json short_sample = path;
  short_sample["samples"][7] = {1.0, 2.0};
  expectError(short_sample, "path.samples[7]: must have exactly 3 elements, has 2");
  json bad_limit = path;
  bad_limit["limits"]["voltage"] = -3;
  expectError(bad_limit, "path.limits.voltage: must be in (0, 10000] V");
  json unknown = path;
  unknown["speed"] = 3;
  expectError(
      unknown,
      "path.speed: unknown field (known: name, description, vehicle, samples, closed, limits)");
  std::filesystem::remove(file);
}

TEST_CASE("omniplan profile times the path of a trajectory file", "[profile][cli]") {
  // A verified trajectory (here: made up along a quarter circle, held still at the end) gives
  // its poses as the path; its limits are the trajectory's.
  Trajectory trajectory;
  trajectory.map = "quarter";
  trajectory.vehicle = paperSymmetricParams();
  trajectory.stage = "refined";
  trajectory.control_interpolation = ControlInterpolation::Linear;
  trajectory.reaction_margin = 0.5;
  trajectory.voltage_limit = 20;
  trajectory.planner = "test";
  for (int k = 0; k <= 120; ++k) {
    const double a = 0.5 * M_PI * std::min(k, 100) / 100;
    PlanarState state;
    state << std::cos(a), std::sin(a), a, 0, 0, 0;
    trajectory.t.push_back(0.05 * k);
    trajectory.states.push_back(state);
    trajectory.controls.push_back(Vec3::Zero());
    trajectory.reactions.push_back(paperVehicle().staticReactions());
  }
  trajectory.verification = {{"passed", true}};
  const auto file = test::temporaryPath("profile_trajectory", ".json");
  writeTrajectoryFile(file.string(), trajectory);
  const PathProblem problem = loadPathProblem(file.string());
  REQUIRE(problem.from_trajectory);
  REQUIRE(problem.samples.size() == 101);  // the repeated poses at rest are dropped
  REQUIRE(problem.limits.voltage_limit == 20);
  REQUIRE(problem.limits.reaction_margin == 0.5);
  const test::CliResult r = test::runCli("profile '" + file.string() + "' --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  REQUIRE(j.at("verification").at("passed").get<bool>());
  REQUIRE(j.at("limits").at("voltage").get<double>() == 20);
  std::filesystem::remove(file);
}

TEST_CASE("no circle profile is a status with its reason, not an exception", "[profile][circle]") {
  // ε = 20 N is above the paper vehicle's smallest static reaction: it cannot even stand.
  const ProfileLimits cannot_stand = limitsWith(48.0, 20.0);
  const CircleAnalysis analysis = analyzeCircle(paperVehicle(), CircleSpec{}, cannot_stand);
  CHECK(analysis.status == ProfileStatus::kNoProfile);
  CHECK(analysis.message.find("cannot even stand") != std::string::npos);
  CHECK(analyzeCircle(paperVehicle(), CircleSpec{}, limitsWith(48.0, 0.0)).status ==
        ProfileStatus::kSolved);
  for (const CircleHeading heading : {CircleHeading::Tangent, CircleHeading::Fixed}) {
    CircleSpec spec;
    spec.heading = heading;
    LapProfileOptions options;
    options.samples_per_lap = 200;
    const LapProfile none = minimumTimeLaps(paperVehicle(), spec, cannot_stand, 1.0, options);
    INFO("fixed heading: " << (heading == CircleHeading::Fixed));
    CHECK(none.status == ProfileStatus::kNoProfile);
    CHECK(none.message.find("no feasible profile") != std::string::npos);
    CHECK(none.profile.t.empty());
    CHECK(std::isinf(minimumLapTime(paperVehicle(), spec, cannot_stand, 1.0)));
    const LapProfile some =
        minimumTimeLaps(paperVehicle(), spec, limitsWith(48.0, 0.0), 1.0, options);
    CHECK(some.status == ProfileStatus::kSolved);
    CHECK(some.message.empty());
    CHECK(some.min_time == Approx(some.profile.duration()));
  }
}
