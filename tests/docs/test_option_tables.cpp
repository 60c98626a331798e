// Every subcommand's options table in docs/ lists exactly the long options that
// `omniplan SUB --help` prints: none missing, none extra. `--help` itself is left out on both
// sides (every subcommand has it). The unit cases run the same parsers on literal texts, so they
// show that a missing or an extra row is detected.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_support/run_cli.hpp"

namespace {

using Options = std::set<std::string>;

// The long options in one piece of text: "--name" tokens.
Options longOptionsIn(const std::string& text) {
  static const std::regex option(R"(--[A-Za-z0-9][A-Za-z0-9-]*)");
  Options found;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), option);
       it != std::sregex_iterator(); ++it)
    found.insert(it->str());
  found.erase("--help");
  return found;
}

// The long options of a CLI11 help text: the first column of its option lines, e.g.
// "  -h,--help   Print ..." or "  --time-limit FLOAT   wall-clock ...". Option names in the
// descriptions are not options of this command.
Options helpOptions(const std::string& help) {
  Options found;
  std::istringstream in(help);
  std::string line;
  while (std::getline(in, line)) {
    const auto start = line.find_first_not_of(' ');
    if (start == std::string::npos || start == 0 || line[start] != '-') continue;
    const auto end = line.find(' ', start);
    const Options names = longOptionsIn(line.substr(start, end - start));
    found.insert(names.begin(), names.end());
  }
  return found;
}

// The subcommands of the top-level help: the first word of each line under "Subcommands:".
std::vector<std::string> helpSubcommands(const std::string& help) {
  std::vector<std::string> found;
  std::istringstream in(help);
  std::string line;
  bool listing = false;
  while (std::getline(in, line)) {
    if (line.rfind("Subcommands:", 0) == 0) {
      listing = true;
    } else if (listing && !line.empty() && line[0] == ' ') {
      std::istringstream words(line);
      std::string name;
      words >> name;
      found.push_back(name);
    } else if (listing) {
      listing = false;
    }
  }
  return found;
}

bool isFence(const std::string& line) {
  return line.rfind("```", 0) == 0 || line.rfind("~~~", 0) == 0;
}

// The long options of the options table in a Markdown page's section `number` ("2", "7.1"):
// the first table of that section, up to the next heading, whose header's first cell is
// "option"; the first cell of each of its rows. Empty when there is no such table.
Options tableOptions(const std::string& markdown, const std::string& number) {
  const std::regex section_heading(
      "^#{1,6}[ \\t]+" + std::regex_replace(number, std::regex("\\."), "\\.") + "\\.?[ \\t].*");
  Options found;
  std::istringstream in(markdown);
  std::string line;
  bool fenced = false, in_section = false, in_table = false, table_done = false;
  while (std::getline(in, line)) {
    if (isFence(line)) fenced = !fenced;
    if (fenced) continue;
    if (!line.empty() && line[0] == '#') {
      if (in_section) break;
      in_section = std::regex_match(line, section_heading);
      continue;
    }
    if (!in_section || table_done) continue;
    const bool row = line.rfind("|", 0) == 0;
    if (!in_table && row && line.rfind("| option |", 0) == 0) {
      in_table = true;
    } else if (in_table && !row) {
      table_done = true;
    } else if (in_table) {
      const auto cell_end = line.find(" | ", 1);
      const Options names = longOptionsIn(line.substr(1, cell_end - 1));
      found.insert(names.begin(), names.end());
    }
  }
  return found;
}

// "missing from the table: --x; not an option: --y", or "" when the two agree.
std::string differences(const Options& help, const Options& table) {
  std::vector<std::string> missing, extra;
  std::set_difference(help.begin(), help.end(), table.begin(), table.end(),
                      std::back_inserter(missing));
  std::set_difference(table.begin(), table.end(), help.begin(), help.end(),
                      std::back_inserter(extra));
  const auto join = [](const std::vector<std::string>& names) {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : " ") + n;
    return s;
  };
  std::string out;
  if (!missing.empty()) out += "missing from the table: " + join(missing);
  if (!extra.empty()) out += std::string(out.empty() ? "" : "; ") + "not an option: " + join(extra);
  return out;
}

// Where each subcommand's options table is: a page of docs/ and its section number.
struct TablePlace {
  std::string subcommand, page, section;
};
const std::vector<TablePlace> kTables = {
    {"plan", "docs/planning.md", "2"},       {"bench", "docs/bench.md", "1"},
    {"verify", "docs/feedback.md", "3"},     {"circle", "docs/profiles.md", "3"},
    {"profile", "docs/profiles.md", "4"},    {"vehicle", "docs/formats.md", "7.1"},
    {"reactions", "docs/formats.md", "7.2"}, {"simulate", "docs/formats.md", "7.3"},
    {"export", "docs/feedback.md", "7"},     {"sweep", "docs/design.md", "1"},
    {"generate", "docs/bench.md", "4"},
};

const char* const kHelpSnippet =
    "Plan a trajectory\n"
    "Usage: omniplan plan [OPTIONS] [MAP]\n"
    "\n"
    "Positionals:\n"
    "  MAP TEXT                    map file\n"
    "\n"
    "Options:\n"
    "  -h,--help                   Print this help message and exit\n"
    "  --seed UINT                 random seed (see --routes)\n"
    "  --no-refine                 skip the refinement\n"
    "  -q,--quiet                  no progress\n";

const char* const kPageSnippet =
    "# Page\n"
    "## 2. Options\n"
    "```sh\n"
    "omniplan plan [--seed N]\n"
    "# not a heading: fenced\n"
    "```\n"
    "| option | meaning | default |\n"
    "| --- | --- | --- |\n"
    "| `MAP` | a map (with `--merge`: logs) | slalom |\n"
    "| `--seed N` | random seed | 1 |\n"
    "| `--no-refine`, `--quiet` | skip, quiet | off |\n"
    "\n"
    "| option | meaning |\n"
    "| --- | --- |\n"
    "| `--later` | a second table of the section |\n"
    "## 3. Next\n"
    "| option | meaning | default |\n"
    "| --- | --- | --- |\n"
    "| `--other` | another section's | 0 |\n";

}  // namespace

TEST_CASE("help options are read from the option column only", "[docs]") {
  CHECK(helpOptions(kHelpSnippet) == Options{"--seed", "--no-refine", "--quiet"});
  CHECK(helpSubcommands("omniplan\nUsage: omniplan [OPTIONS] SUBCOMMAND\n\nSubcommands:\n"
                        "  plan                        Plan\n"
                        "  verify                      Verify\n\nmore text\n") ==
        std::vector<std::string>{"plan", "verify"});
}

TEST_CASE("a section's options table is read, and a missing or extra row is found", "[docs]") {
  CHECK(tableOptions(kPageSnippet, "2") == Options{"--seed", "--no-refine", "--quiet"});
  CHECK(tableOptions(kPageSnippet, "3") == Options{"--other"});
  CHECK(tableOptions(kPageSnippet, "4").empty());
  CHECK(differences(helpOptions(kHelpSnippet), tableOptions(kPageSnippet, "2")).empty());

  std::string without_seed = kPageSnippet;
  const std::string seed_row = "| `--seed N` | random seed | 1 |\n";
  without_seed.erase(without_seed.find(seed_row), seed_row.size());
  CHECK(differences(helpOptions(kHelpSnippet), tableOptions(without_seed, "2")) ==
        "missing from the table: --seed");
  CHECK(differences(helpOptions(kHelpSnippet), tableOptions(kPageSnippet, "3")) ==
        "missing from the table: --no-refine --quiet --seed; not an option: --other");
}

TEST_CASE("every subcommand's options table in docs/ matches its --help", "[docs]") {
  const auto top = omniplan::test::runCli("--help");
  REQUIRE(top.exit_code == 0);
  const auto subcommands = helpSubcommands(top.out);
  REQUIRE(subcommands.size() >= 8);
  const std::filesystem::path root = OMNIPLAN_SOURCE_DIR;
  for (const auto& sub : subcommands) {
    INFO("omniplan " << sub);
    const auto place = std::find_if(kTables.begin(), kTables.end(),
                                    [&](const TablePlace& t) { return t.subcommand == sub; });
    REQUIRE(place != kTables.end());  // a new subcommand needs its table in docs/ and a row here
    const auto help = omniplan::test::runCli(sub + " --help");
    REQUIRE(help.exit_code == 0);
    const Options from_help = helpOptions(help.out);
    REQUIRE(!from_help.empty());
    const Options from_table =
        tableOptions(omniplan::test::readText(root / place->page), place->section);
    INFO(place->page << " section " << place->section);
    CHECK(differences(from_help, from_table) == "");
  }
}
