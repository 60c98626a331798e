// circleJob and profileJob (planner/pipeline/include/omniplan/planner/profile_jobs.hpp): only
// verified profiles are written, each output atomically; any other outcome leaves files alone.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/planner/profile_jobs.hpp"
#include "planner/profile/profile_fixtures.hpp"
#include "test_support/run_cli.hpp"

using namespace omniplan;

namespace {

std::string contents(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Two output paths holding "old" so that a job that writes nothing leaves them as they were.
ProfileJobOutputs oldOutputs() {
  return {test::writeTemporaryFile("old", "job", ".json").string(),
          test::writeTemporaryFile("old", "job", ".svg").string()};
}

PathProblem sCurveProblem(double reaction_margin) {
  PathProblem problem;
  problem.name = "s_curve";
  problem.vehicle = std::make_shared<const Vehicle>(paperSymmetricParams());
  problem.samples = test::sCurvePoses(201);
  problem.limits = test::limitsWith(24.0, reaction_margin);
  return problem;
}

}  // namespace

TEST_CASE("circleJob writes its JSON and report for verified profiles", "[pipeline][jobs]") {
  CircleJobInput input;
  input.limits = test::limitsWith(48.0, 0.0);
  input.laps = 0.5;
  input.outputs = oldOutputs();
  const CircleJobResult r = circleJob(test::paperVehicle(), input);
  INFO(r.message);
  REQUIRE(r.status == ProfileJobStatus::kVerified);
  CHECK(r.message.empty());
  REQUIRE(r.speedup_check);
  CHECK(r.speedup_check->passed);
  REQUIRE(r.lap_check);
  CHECK(r.lap_check->passed);
  CHECK(r.json.at("laps") == 0.5);
  CHECK(contents(input.outputs.json_file) == r.json.dump(1) + "\n");
  CHECK(contents(input.outputs.report_file).find("<svg") != std::string::npos);
}

TEST_CASE("circleJob writes nothing without a profile", "[pipeline][jobs]") {
  CircleJobInput input;
  input.limits = test::limitsWith(48.0, 20.0);  // above the smallest static reaction
  input.laps = 1.0;
  input.outputs = oldOutputs();
  const CircleJobResult r = circleJob(test::paperVehicle(), input);
  CHECK(r.status == ProfileJobStatus::kNoProfile);
  CHECK(r.message.find("cannot even stand") != std::string::npos);
  CHECK(r.json.is_null());
  CHECK(contents(input.outputs.json_file) == "old");
  CHECK(contents(input.outputs.report_file) == "old");
}

TEST_CASE("profileJob writes its JSON and report for a verified profile", "[pipeline][jobs]") {
  const PathProblem problem = sCurveProblem(1.0);
  const ProfileJobOutputs outputs = oldOutputs();
  const ProfileJobResult r = profileJob(problem, outputs);
  INFO(r.message);
  REQUIRE(r.status == ProfileJobStatus::kVerified);
  CHECK(r.verified.check.passed);
  REQUIRE(r.path);
  CHECK(r.json.at("samples") == r.path->size());
  double bound = 0;
  for (const auto& [name, time] : r.binding_time) bound += time;
  CHECK(bound == Approx(r.verified.solved.profile.duration()));
  CHECK(contents(outputs.json_file) == r.json.dump(1) + "\n");
  CHECK(contents(outputs.report_file).find("<svg") != std::string::npos);
}

TEST_CASE("profileJob writes nothing without a profile", "[pipeline][jobs]") {
  const ProfileJobOutputs outputs = oldOutputs();
  const ProfileJobResult r = profileJob(sCurveProblem(20.0), outputs);
  CHECK(r.status == ProfileJobStatus::kNoProfile);
  CHECK_FALSE(r.message.empty());
  CHECK(r.json.is_null());
  CHECK(contents(outputs.json_file) == "old");
  CHECK(contents(outputs.report_file) == "old");
}

TEST_CASE("profile jobs check their output paths before the work", "[pipeline][jobs]") {
  const std::string folder = std::filesystem::temp_directory_path().string();
  try {
    checkProfileJobOutputs({folder, ""});
    FAIL("accepted a folder");
  } catch (const InputError& e) {
    CHECK(e.kind() == InputError::Kind::kOption);
    CHECK(e.field() == "json_file");
  }
  CHECK_NOTHROW(checkProfileJobOutputs({"", ""}));
}
