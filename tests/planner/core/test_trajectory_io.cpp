// The trajectory file: write → read gives the same trajectory bit for bit; the writer refuses an
// unverified trajectory; the reader names the bad field.
#include <catch2/catch.hpp>
#include <cctype>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

using namespace omniplan;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

Trajectory randomTrajectory(unsigned seed, ControlInterpolation interpolation) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Trajectory tr;
  tr.map = "slalom";
  tr.vehicle = paperSymmetricParams();
  tr.stage = interpolation == ControlInterpolation::Linear ? "refined" : "kinodynamic";
  tr.control_interpolation = interpolation;
  double t = 0.1 * u(rng);
  for (int k = 0; k < 25; ++k) {
    tr.t.push_back(t);
    t += 0.05 + 0.1 * std::abs(u(rng)) + 1e-13 * k;  // digits that a short print would lose
    PlanarState s;
    for (int i = 0; i < 6; ++i) s(i) = u(rng) * 10 / 3;
    tr.states.push_back(s);
    tr.controls.push_back(Vec3(u(rng), u(rng), u(rng)) * 40);
    tr.reactions.push_back(Vec3(u(rng), u(rng), u(rng)) + Vec3::Constant(9.81));
  }
  tr.reaction_margin = 1.0;
  tr.voltage_limit = 40;
  tr.planner = "SST";
  tr.seed = 4294967297ul;  // above 32 bits
  tr.planning_time = 0.8123456789;
  tr.verification = {
      {"passed", true}, {"min_reaction_margin", 0.123}, {"violations", json::array()}};
  return tr;
}

void requireEqual(const Trajectory& a, const Trajectory& b) {
  REQUIRE(a.map == b.map);
  REQUIRE(vehicleParamsToJson(a.vehicle) == vehicleParamsToJson(b.vehicle));
  REQUIRE(a.stage == b.stage);
  REQUIRE(a.control_interpolation == b.control_interpolation);
  REQUIRE(a.t == b.t);
  REQUIRE(a.states == b.states);
  REQUIRE(a.controls == b.controls);
  REQUIRE(a.reactions == b.reactions);
  REQUIRE(a.reaction_margin == b.reaction_margin);
  REQUIRE(a.voltage_limit == b.voltage_limit);
  REQUIRE(a.planner == b.planner);
  REQUIRE(a.seed == b.seed);
  REQUIRE(a.planning_time == b.planning_time);
  REQUIRE(a.verification == b.verification);
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("omniplan_test_trajectory_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string fieldOfError(const json& j) {
  try {
    trajectoryFromJson(j);
  } catch (const InputError& e) {
    return e.field();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("trajectory file round trip is exact", "[trajectory_io]") {
  for (ControlInterpolation interpolation :
       {ControlInterpolation::ZeroOrderHold, ControlInterpolation::Linear}) {
    const Trajectory written = randomTrajectory(3, interpolation);
    const fs::path file = scratch("round_trip.json");
    writeTrajectoryFile(file.string(), written);
    const Trajectory read = readTrajectoryFile(file.string());
    requireEqual(written, read);
    // The file has the documented keys, in the documented order, and nothing left behind.
    const json j = json_fields::readFile(file.string(), "trajectory");
    REQUIRE(j["control_interpolation"] ==
            (interpolation == ControlInterpolation::Linear ? "linear" : "zero_order_hold"));
    REQUIRE(j["duration"].get<double>() == written.duration());
    REQUIRE(j["vehicle"]["name"] == "paper_symmetric");
    REQUIRE(j.size() == 15);
    for (const auto& entry : fs::directory_iterator(file.parent_path()))
      REQUIRE(entry.path().filename().string().find(".tmp") == std::string::npos);
    fs::remove_all(file.parent_path());
  }
}

namespace {
// The keys of the docs/formats.md §6 example, in its order.
std::vector<std::string> documentedKeys() {
  std::ifstream in(std::string(OMNIPLAN_SOURCE_DIR) + "/docs/formats.md");
  REQUIRE(in);
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t section = doc.find("## 6. Trajectory file");
  REQUIRE(section != std::string::npos);
  const std::size_t begin = doc.find("```json", section), end = doc.find("```", begin + 7);
  REQUIRE(end != std::string::npos);
  const std::string example = doc.substr(begin, end - begin);
  std::vector<std::string> keys;
  // Every "name": with name of [a-z_]+ (no std::regex: GCC 12 warns inside it under sanitizers).
  for (std::size_t q = example.find('"'); q != std::string::npos; q = example.find('"', q + 1)) {
    std::size_t e = q + 1;
    while (e < example.size() &&
           (std::islower(static_cast<unsigned char>(example[e])) || example[e] == '_'))
      ++e;
    if (e > q + 1 && e + 1 < example.size() && example[e] == '"' && example[e + 1] == ':') {
      keys.push_back(example.substr(q + 1, e - q - 1));
      q = e;
    }
  }
  return keys;
}

// A line `  "key": value,` (or without the comma): the value's text.
std::string valueText(const std::string& line, const std::string& key, bool no_comma) {
  const std::string head = "  \"" + key + "\": ";
  REQUIRE(line.compare(0, head.size(), head) == 0);
  std::string value = line.substr(head.size());
  if (!no_comma) {
    REQUIRE(!value.empty());
    REQUIRE(value.back() == ',');
    value.pop_back();
  }
  return value;
}

std::vector<std::string> fileLines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// docs/formats.md §6: "keys in this order, each on one line, one line per row of a table".
void requireDocumentedLayout(const std::vector<std::string>& lines, const Trajectory& written) {
  const std::vector<std::string> keys = documentedKeys();
  REQUIRE(keys.size() == 15);
  const json whole = trajectoryToJson(written);
  const std::size_t rows = written.t.size();
  // "{", one line per key, plus per table ("states", "controls", "reactions") one line per row
  // and the closing bracket's line, then "}".
  REQUIRE(lines.size() == 2 + keys.size() + 3 * (rows + 1));
  REQUIRE(lines.front() == "{");
  REQUIRE(lines.back() == "}");
  std::size_t at = 1;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::string& key = keys[k];
    const bool last = k + 1 == keys.size();
    INFO("key " << key << ", line " << at + 1 << ": " << lines[at]);
    const bool table = key == "states" || key == "controls" || key == "reactions";
    // A table's comma follows its closing bracket.
    const std::string value = valueText(lines[at++], key, last || table);
    if (table) {
      REQUIRE(value == "[");
      for (std::size_t r = 0; r < rows; ++r) {
        std::string row = lines[at++];
        INFO("row " << r << ": " << row);
        REQUIRE(row.compare(0, 4, "    ") == 0);
        if (r + 1 < rows) {
          REQUIRE(row.back() == ',');
          row.pop_back();
        }
        const json parsed = json::parse(row.substr(4));
        REQUIRE(parsed.size() == (key == "states" ? 6u : 3u));
        REQUIRE(parsed == whole.at(key)[r]);
      }
      REQUIRE(lines[at++] == (last ? "  ]" : "  ],"));
    } else {
      // The whole value (the vehicle and verification objects, and the t array) on its line.
      REQUIRE(json::parse(value) == whole.at(key));
    }
  }
  REQUIRE(at + 1 == lines.size());
  // The numbers on the lines are the doubles written (round-trip precision).
  REQUIRE(json::parse(valueText(lines[1 + 4], "t", false)).get<std::vector<double>>() == written.t);
}
}  // namespace

TEST_CASE("trajectory file: the documented line layout on a written file", "[trajectory_io]") {
  for (ControlInterpolation interpolation :
       {ControlInterpolation::ZeroOrderHold, ControlInterpolation::Linear}) {
    const Trajectory written = randomTrajectory(6, interpolation);
    const fs::path file = scratch("layout.json");
    writeTrajectoryFile(file.string(), written);
    const std::vector<std::string> lines = fileLines(file);
    fs::remove_all(file.parent_path());
    requireDocumentedLayout(lines, written);
  }
}

TEST_CASE("the writer refuses a trajectory that has not passed verification", "[trajectory_io]") {
  Trajectory tr = randomTrajectory(4, ControlInterpolation::ZeroOrderHold);
  const fs::path file = scratch("refused.json");
  for (const json& verification :
       {json::object(), json{{"passed", false}}, json{{"passed", "true"}}, json{{"passed", 1}}}) {
    tr.verification = verification;
    REQUIRE_THROWS_AS(writeTrajectoryFile(file.string(), tr), std::logic_error);
    REQUIRE(!fs::exists(file));
  }
  fs::remove_all(file.parent_path());
}

TEST_CASE("an unwritable trajectory path is an input error", "[trajectory_io]") {
  const Trajectory tr = randomTrajectory(5, ControlInterpolation::ZeroOrderHold);
  const fs::path blocker = scratch("not_a_folder");
  { std::ofstream(blocker.string()) << "x"; }
  REQUIRE_THROWS_AS(writeTrajectoryFile((blocker / "t.json").string(), tr), InputError);
  fs::remove_all(blocker.parent_path());
}

TEST_CASE("the reader names the bad field", "[trajectory_io]") {
  const json good = trajectoryToJson(randomTrajectory(6, ControlInterpolation::ZeroOrderHold));
  REQUIRE(fieldOfError(good) == "(no error)");
  auto with = [&](const std::function<void(json&)>& change) {
    json j = good;
    change(j);
    return fieldOfError(j);
  };
  CHECK(with([](json& j) { j.erase("states"); }) == "trajectory.states");
  CHECK(with([](json& j) { j["states"][3] = {1, 2, 3}; }) == "trajectory.states[3]");
  CHECK(with([](json& j) { j["states"][2][4] = "x"; }) == "trajectory.states[2][4]");
  CHECK(with([](json& j) { j["controls"].erase(0); }) == "trajectory.controls");
  CHECK(with([](json& j) { j["reactions"].push_back({1, 2, 3}); }) == "trajectory.reactions");
  CHECK(with([](json& j) { j["t"][5] = j["t"][4]; }) == "trajectory.t[5]");
  CHECK(with([](json& j) { j["t"] = {0}; }) == "trajectory.t");
  CHECK(with([](json& j) { j["control_interpolation"] = "cubic"; }) ==
        "trajectory.control_interpolation");
  CHECK(with([](json& j) { j["duration"] = 1e3; }) == "trajectory.duration");
  CHECK(with([](json& j) { j["seed"] = -1; }) == "trajectory.seed");
  CHECK(with([](json& j) { j["seed"] = 1.5; }) == "trajectory.seed");
  CHECK(with([](json& j) { j["voltage_limit"] = 0; }) == "trajectory.voltage_limit");
  CHECK(with([](json& j) { j["reaction_margin"] = -1; }) == "trajectory.reaction_margin");
  CHECK(with([](json& j) { j["vehicle"]["mass"] = 0; }) == "trajectory.vehicle.mass");
  CHECK(with([](json& j) { j["verification"] = 3; }) == "trajectory.verification");
  CHECK(with([](json& j) { j["extra"] = 3; }) == "trajectory.extra");
  CHECK(with([](json& j) { j["stage"] = ""; }) == "trajectory.stage");
}

namespace {
Trajectory withFeedback(unsigned seed) {
  Trajectory tr = randomTrajectory(seed, ControlInterpolation::Linear);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  TrajectoryFeedback feedback;
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    feedback.gains.push_back(FeedbackGain::NullaryExpr([&] { return 300 * u(rng) / 7; }));
  feedback.voltage_reserve = 2.5;
  feedback.weights.position = 0.013;
  feedback.weights.final_factor = 3;
  tr.feedback = feedback;
  return tr;
}
}  // namespace

TEST_CASE("trajectory file: the feedback round trip is exact, one gain row a line",
          "[trajectory_io][feedback]") {
  const Trajectory written = withFeedback(8);
  const fs::path file = scratch("feedback.json");
  writeTrajectoryFile(file.string(), written);
  const Trajectory read = readTrajectoryFile(file.string());
  const std::vector<std::string> lines = fileLines(file);
  const json j = json_fields::readFile(file.string(), "trajectory");
  fs::remove_all(file.parent_path());
  requireEqual(written, read);
  REQUIRE(read.feedback);
  REQUIRE(read.feedback->gains == written.feedback->gains);
  CHECK(read.feedback->voltage_reserve == 2.5);
  CHECK(read.feedback->weights.position == 0.013);
  CHECK(read.feedback->weights.final_factor == 3);
  CHECK(read.feedback->weights.heading == TrackingWeights{}.heading);
  // Row-major: the file's gains[k][6 i + j] is K_k(i, j).
  CHECK(j["feedback"]["gains"][4][6 * 2 + 5].get<double>() == written.feedback->gains[4](2, 5));
  CHECK(j["feedback"]["state_error"] == kFeedbackStateError);
  REQUIRE(j.size() == 16);
  // The 15 keys of a file without feedback as before, then "feedback": its 4 members one a line,
  // one line per gain row and the gains' closing bracket, and the object's closing brace.
  const std::size_t rows = written.t.size();
  REQUIRE(lines.size() == 2 + 15 + 3 * (rows + 1) + 1 + 4 + rows + 1 + 1);
  const auto feedback_line = lines.size() - 1 - (4 + rows + 1 + 1) - 1;
  CHECK(lines[feedback_line] == "  \"feedback\": {");
  CHECK(lines[feedback_line + 2] == "    \"gains\": [");
  CHECK(
      json::parse(lines[feedback_line + 3].substr(0, lines[feedback_line + 3].size() - 1)).size() ==
      18);
  CHECK(lines[lines.size() - 2] == "  }");
}

TEST_CASE("a file without feedback still loads, and feedback errors name the field",
          "[trajectory_io][feedback]") {
  const json old = trajectoryToJson(randomTrajectory(9, ControlInterpolation::Linear));
  REQUIRE(!old.contains("feedback"));
  REQUIRE(!trajectoryFromJson(old).feedback);
  const json good = trajectoryToJson(withFeedback(9));
  REQUIRE(fieldOfError(good) == "(no error)");
  auto with = [&](const std::function<void(json&)>& change) {
    json j = good;
    change(j);
    return fieldOfError(j);
  };
  CHECK(with([](json& j) { j["feedback"] = 1; }) == "trajectory.feedback");
  CHECK(with([](json& j) { j["feedback"]["state_error"] = "x - x_ref"; }) ==
        "trajectory.feedback.state_error");
  CHECK(with([](json& j) { j["feedback"].erase("gains"); }) == "trajectory.feedback.gains");
  CHECK(with([](json& j) { j["feedback"]["gains"].erase(0); }) == "trajectory.feedback.gains");
  CHECK(with([](json& j) { j["feedback"]["gains"][2].erase(0); }) ==
        "trajectory.feedback.gains[2]");
  CHECK(with([](json& j) { j["feedback"]["gains"][2][17] = "1"; }) ==
        "trajectory.feedback.gains[2][17]");
  CHECK(with([](json& j) { j["feedback"]["voltage_reserve"] = -1; }) ==
        "trajectory.feedback.voltage_reserve");
  CHECK(with([](json& j) { j["feedback"]["weights"]["heading"] = 0; }) ==
        "trajectory.feedback.weights.heading");
  CHECK(with([](json& j) { j["feedback"]["weights"]["speeds"] = 1; }) ==
        "trajectory.feedback.weights.speeds");
  CHECK(with([](json& j) { j["feedback"]["extra"] = 1; }) == "trajectory.feedback.extra");
}

TEST_CASE("waypoint_times: written only when recorded, read back exactly, checked",
          "[trajectory_io]") {
  Trajectory written = randomTrajectory(6, ControlInterpolation::Linear);
  REQUIRE(!trajectoryToJson(written).contains("waypoint_times"));
  written.waypoint_times = {written.t[1] + 1e-3 / 3, written.t[4]};
  const fs::path file = scratch("waypoints.json");
  writeTrajectoryFile(file.string(), written);
  const Trajectory read = readTrajectoryFile(file.string());
  fs::remove_all(file.parent_path());
  requireEqual(written, read);
  REQUIRE(read.waypoint_times == written.waypoint_times);
  const json good = trajectoryToJson(written);
  json j = good;
  j["waypoint_times"][1] = j["waypoint_times"][0];
  CHECK(fieldOfError(j) == "trajectory.waypoint_times[1]");
  j = good;
  j["waypoint_times"][0] = written.t.back() + 1;
  CHECK(fieldOfError(j) == "trajectory.waypoint_times[0]");
  j = good;
  j["waypoint_times"] = 2;
  CHECK(fieldOfError(j) == "trajectory.waypoint_times");
}

TEST_CASE("trajectory file: the uncertainty block round trip, written only when set, checked",
          "[trajectory_io][feedback]") {
  Trajectory written = withFeedback(10);
  REQUIRE(!trajectoryToJson(written).contains("uncertainty"));
  REQUIRE(!trajectoryFromJson(trajectoryToJson(written)).uncertainty);
  ParameterUncertainty u;
  u.mass = 0.1;
  u.com_height = 0.02;
  u.com_offset = 0.01;
  u.motor_c1 = 0.05;
  u.voltage_reserve = 1.25;
  written.uncertainty = u;
  const fs::path file = scratch("uncertainty.json");
  writeTrajectoryFile(file.string(), written);
  const Trajectory read = readTrajectoryFile(file.string());
  const json j = json_fields::readFile(file.string(), "trajectory");
  fs::remove_all(file.parent_path());
  requireEqual(written, read);
  REQUIRE(read.uncertainty);
  CHECK(read.uncertainty->mass == 0.1);
  CHECK(read.uncertainty->com_height == 0.02);
  CHECK(read.uncertainty->com_offset == 0.01);
  CHECK(read.uncertainty->motor_c1 == 0.05);
  CHECK(read.uncertainty->yaw_inertia == 0);
  CHECK(read.uncertainty->voltage_reserve == 1.25);
  CHECK(j.at("uncertainty").at("mass") == 0.1);
  auto with = [&](const std::function<void(json&)>& change) {
    json k = trajectoryToJson(written);
    change(k);
    return fieldOfError(k);
  };
  CHECK(with([](json&) {}) == "(no error)");
  CHECK(with([](json& k) { k["uncertainty"]["mass"] = -0.1; }) == "trajectory.uncertainty.mass");
  CHECK(with([](json& k) { k["uncertainty"]["massive"] = 1; }) == "trajectory.uncertainty.massive");
  CHECK(with([](json& k) { k["uncertainty"] = 3; }) == "trajectory.uncertainty");
}
