// `omniplan plan` on a map of 210 obstacles (docs/planning.md §3.2): one short line per route
// candidate, the summary's whole signatures, and a report whose route table stays on the page.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "omniplan/report/svg.hpp"
#include "test_support/run_cli.hpp"

namespace fs = std::filesystem;
using omniplan::test::CliResult;
using omniplan::test::readText;

namespace {

constexpr int kColumns = 15, kRows = 14;  // posts

// A 12 × 12 m field of 15 × 14 posts of radius 5 cm, 0.8 m × 0.857 m apart; start and goal
// between the rows, so that a route across winds round the posts between it and the line.
std::string cylinderFieldJson() {
  nlohmann::json obstacles = nlohmann::json::array();
  for (int i = 0; i < kColumns; ++i)
    for (int j = 0; j < kRows; ++j)
      obstacles.push_back(
          {{"type", "circle"}, {"center", {0.4 + 0.8 * i, 0.4286 + 0.8571 * j}}, {"radius", 0.05}});
  const nlohmann::json map = {
      {"name", "cylinder_field"},
      {"vehicle", std::string(OMNIPLAN_SOURCE_DIR) + "/maps/vehicles/paper_symmetric.json"},
      {"bounds", {{"x", {0, 12}}, {"y", {0, 12}}}},
      {"obstacles", obstacles},
      {"start", {{"x", 0.8}, {"y", 6.0}, {"theta", 0}, {"v", {0, 0, 0}}}},
      // A pass-through goal with any heading: the searches end well within their cap, with the
      // same trees in GCC's and clang's builds (a stop goal needed more than 20,000 iterations).
      {"goal",
       {{"x", 9.2},
        {"y", 2.57},
        {"theta", 0},
        {"position_tolerance", 0.3},
        {"theta_tolerance", 3.2},
        {"stop", false}}},
      {"limits", {{"voltage", 40}, {"reaction_margin", 1.0}, {"friction", nullptr}}}};
  return map.dump();
}

// Three deterministic searches (an iteration cap, no wall-clock limit that a sanitizer build
// could reach), no visibility-graph routes, coarse meshes.
const std::string kOptions =
    " --routes 3 --geometric-routes 0 --jobs 1 --nodes 30 --max-iterations 3000"
    " --time-limit 1e6 --refine-time-limit 1e6 --quiet";

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::size_t entries(const std::string& signature) {
  if (signature.empty() || signature == "0") return 0;
  return 1 + static_cast<std::size_t>(std::count(signature.begin(), signature.end(), ' '));
}

}  // namespace

TEST_CASE("plan on 210 obstacles: one short line per candidate, a table on the page",
          "[plan][cli]") {
  const fs::path map = omniplan::test::writeTemporaryFile(cylinderFieldJson(), "omniplan_field");
  const fs::path out = omniplan::test::temporaryPath("omniplan_field", ".json");
  const fs::path report = omniplan::test::temporaryPath("omniplan_field", ".svg");
  const CliResult r = omniplan::test::runCli("plan '" + map.string() + "'" + kOptions + " --out '" +
                                             out.string() + "' --report '" + report.string() + "'");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const std::vector<std::string> printed = lines(r.out);
  const auto header = std::find_if(printed.begin(), printed.end(), [](const std::string& line) {
    return line.rfind("routes: 3 candidates", 0) == 0;
  });
  REQUIRE(header != printed.end());
  std::vector<std::string> shown;  // the signatures as printed
  for (int k = 1; k <= 3; ++k) {
    const std::string& line = header[k];
    INFO(line);
    CHECK((line.rfind("    ", 0) == 0 || line.rfind("  * ", 0) == 0));
    CHECK(line.find(std::to_string(k - 1) + ": seed ") == 4);  // the next candidate's line
    CHECK(line.size() < 120);
    const std::size_t open = line.find('['), close = line.find(']');
    REQUIRE(close != std::string::npos);
    shown.push_back(line.substr(open + 1, close - open - 1));
  }
  CHECK(header[4].rfind("map cylinder_field", 0) == 0);  // and then the result

  // The summary has each signature whole: its entries name posts; the printed form is the same
  // text up to six entries, the count and a hash beyond.
  const CliResult json = omniplan::test::runCli("plan '" + map.string() + "'" + kOptions +
                                                " --report '' --json --out '" + out.string() + "'");
  REQUIRE(json.exit_code == 0);
  const nlohmann::json summary = nlohmann::json::parse(json.out);
  const nlohmann::json& candidates = summary.at("routes").at("candidates");
  REQUIRE(candidates.size() == 3);
  bool wound = false;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::string signature = candidates[k].at("signature");
    INFO(signature);
    CHECK(signature.empty() == !candidates[k].at("solved").get<bool>());
    const std::regex entry("[+-][1-9][0-9]*@([0-9]+)");
    for (std::sregex_iterator m(signature.begin(), signature.end(), entry), end; m != end; ++m)
      CHECK(std::stoi((*m)[1]) < kColumns * kRows);
    if (entries(signature) <= 6)
      CHECK(shown[k] == signature);
    else
      CHECK(std::regex_match(
          shown[k], std::regex(std::to_string(entries(signature)) + " obstacles #[0-9a-f]{6}")));
    wound = wound || entries(signature) > 0;
  }
  CHECK(wound);  // some route does wind round posts (else the lines prove little)

  // The report: every left-aligned text (the route table's among them) ends left of the page's
  // right edge, and each printed signature is drawn whole.
  const std::string svg = readText(report);
  const std::regex text_element(
      "<text x=\"([0-9.]+)\" y=\"[0-9.]+\" font-size=\"([0-9.]+)\"([^>]*)>([^<]*)</text>");
  for (std::sregex_iterator m(svg.begin(), svg.end(), text_element), end; m != end; ++m) {
    const std::string attributes = (*m)[3];
    if (attributes.find("text-anchor") != std::string::npos) continue;  // x is not its left
    const bool bold = attributes.find("font-weight=\"bold\"") != std::string::npos;
    INFO((*m)[4].str());
    CHECK(std::stod((*m)[1]) + omniplan::svg::textWidth((*m)[4], std::stod((*m)[2]), bold) <= 1320);
  }
  for (const std::string& s : shown)
    CHECK(svg.find(">" + (s.empty() ? "-" : s) + "</text>") != std::string::npos);
  for (const fs::path& p : {map, out, report}) fs::remove(p);
}
