// `omniplan reactions`: the docs/model.md §9 numbers through --json, the verdicts, and the usage errors.
#include <catch2/catch.hpp>
#include <string>

#include "omniplan/constraints/concise_conditions.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_support/run_cli.hpp"

using namespace omniplan;
using nlohmann::json;

namespace {
const std::string kVehicle =
    "'" + std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_symmetric.json'";

json reactionsJson(const std::string& arguments) {
  const test::CliResult r = test::runCli("reactions " + kVehicle + " " + arguments + " --json");
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  return json::parse(r.out);
}

void requireRelative(const json& got, const Vec3& want, double tol) {
  REQUIRE(got.size() == 3);
  for (int i = 0; i < 3; ++i) {
    INFO("component " << i);
    CHECK(std::abs(got[i].get<double>() - want(i)) <= tol * std::abs(want(i)));
  }
}
}  // namespace

TEST_CASE("reactions --json reproduces the docs/model.md §9 test vector", "[constraints][cli]") {
  const json j = reactionsJson("--v 0.3,-0.5,0.2 --u 10,-5,3");
  CHECK(j.size() == 9);  // exactly the documented keys
  requireRelative(j.at("vdot"), Vec3(0.2767755192, 0.1461973010, 0.8238682120), 1e-9);
  requireRelative(j.at("N"), Vec3(8.6627373542, 8.6769637472, 12.0902988986), 1e-9);
  requireRelative(j.at("f"), Vec3(9.8104397075, 9.6812033064, 9.9383569861), 1e-9);
  CHECK(std::abs(j.at("r2").get<double>() - 47.71721) < 5e-6);
  CHECK(std::abs(j.at("r3").get<double>() - 47.62025) < 5e-6);
  CHECK(std::abs(j.at("r4").get<double>() - 46.76189) < 5e-6);
  // F and C against the library.
  const Vehicle vehicle(paperSymmetricParams());
  const Vec3 v(0.3, -0.5, 0.2), U(10, -5, 3);
  requireRelative(j.at("F"), traction(vehicle, v, U), 1e-12);
  REQUIRE(j.at("C").size() == 3);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      CHECK(std::abs(j["C"][i][k].get<double>() - vehicle.CN()(i, k)) < 1e-15);
  const json& holds = j.at("holds");
  CHECK(holds.size() == 4);
  for (const char* key : {"theorem1", "theorem2", "theorem3", "theorem4"})
    CHECK(holds.at(key).get<bool>());
}

TEST_CASE("reactions: verdicts follow N and the radii", "[constraints][cli]") {
  const Vehicle vehicle(paperSymmetricParams());
  const Theorem4Bound bound(vehicle);
  struct Case {
    Vec3 v, U;
    double margin;
  };
  const Case cases[] = {
      {{0.3, -0.5, 0.2}, {0, 60, -60}, 0.0},   // exact condition holds, the balls do not
      {{0.0, 0.0, 0.0}, {-40, 60, -24}, 0.0},  // a wheel lifts
      {{1.5, -0.5, 0.9}, {20, -30, 10}, 1.0},
      {{0.3, -0.5, 0.2}, {10, -5, 3}, 9.5},  // the margin is larger than f_i
  };
  for (const Case& c : cases) {
    const std::string args = "--v " + std::to_string(c.v(0)) + "," + std::to_string(c.v(1)) + "," +
                             std::to_string(c.v(2)) + " --u " + std::to_string(c.U(0)) + "," +
                             std::to_string(c.U(1)) + "," + std::to_string(c.U(2)) + " --margin " +
                             std::to_string(c.margin);
    INFO(args);
    const json j = reactionsJson(args);
    const Vec3 N = reactions(vehicle, c.v, c.U);
    const double u = c.U.norm();
    const double r2 = theorem2Radius(vehicle, c.v, c.margin);
    const double r3 =
        theorem3Radius(vehicle, std::hypot(c.v(0), c.v(1)), c.v(2) / vehicle.lambda(), c.margin);
    const double r4 = bound.radius(kineticEnergy(vehicle, c.v), c.margin);
    CHECK(j["r2"].get<double>() == Approx(r2).epsilon(1e-12));
    CHECK(j["r3"].get<double>() == Approx(r3).epsilon(1e-12));
    CHECK(j["r4"].get<double>() == Approx(r4).epsilon(1e-12));
    CHECK(j["holds"]["theorem1"].get<bool>() == (N.minCoeff() >= c.margin));
    CHECK(j["holds"]["theorem2"].get<bool>() == (u < r2));
    CHECK(j["holds"]["theorem3"].get<bool>() == (u < r3));
    CHECK(j["holds"]["theorem4"].get<bool>() == (u < r4));
  }
  // The first case separates Theorem 1 from the balls.
  const json j = reactionsJson("--v 0.3,-0.5,0.2 --u 0,60,-60");
  CHECK(j["holds"]["theorem1"].get<bool>());
  CHECK_FALSE(j["holds"]["theorem2"].get<bool>());
}

TEST_CASE("reactions: the text report names every quantity", "[constraints][cli]") {
  const test::CliResult r = test::runCli("reactions " + kVehicle + " --v=-0.3,0.5,0.2 --u 10,-5,3");
  REQUIRE(r.exit_code == 0);
  for (const char* word : {"vdot", "N ", "F ", "f(v)", "C^N", "r2 =", "r3 =", "r4 =", "theorem1",
                           "theorem2", "theorem3", "theorem4"})
    CHECK(r.out.find(word) != std::string::npos);
}

TEST_CASE("reactions: malformed --v/--u/--margin are usage errors (exit 2, one line)",
          "[constraints][cli]") {
  for (const char* args :
       {"--v 0.3,-0.5 --u 10,-5,3", "--v 0.3,-0.5,0.2,1 --u 10,-5,3", "--v 0.3,x,0.2 --u 10,-5,3",
        "--v 0.3,-0.5,0.2 --u 10,,3", "--v 0.3,-0.5,0.2 --u 10,-5,1e999",
        "--v 0.3,-0.5,0.2 --u nan,1,2", "--v 0.3,-0.5,0.2", "--u 1,2,3",
        "--v 0.3,-0.5,0.2 --u 10,-5,3 --margin -1", "--v 0.3,-0.5,0.2 --u 10,-5,3 --margin inf"}) {
    INFO(args);
    const test::CliResult r = test::runCli("reactions " + kVehicle + " " + args);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
    REQUIRE(!r.err.empty());
    CHECK(r.err.find('\n') == r.err.size() - 1);
  }
  const test::CliResult missing =
      test::runCli("reactions /nonexistent/vehicle.json --v 0,0,0 --u 0,0,0");
  CHECK(missing.exit_code == 1);
  CHECK(missing.err.rfind("omniplan: vehicle: cannot read file", 0) == 0);
}
