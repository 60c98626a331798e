// The performance suite: runs every other benchmark program of this folder (perf_*, bench_*),
// one after another so they do not compete for the cores, and gathers their figures (the
// timing.hpp lines "<name>: <median> <unit> (median of R x calls; ...)") into one Markdown
// report with the machine it ran on. The measurements live in those programs, once.
//
//   perf_suite                      every program next to this one
//   perf_suite perf_state perf_profile   only these
//   perf_suite --list               the programs it would run
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fmt/core.h>
#include <filesystem>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "omniplan/bench/bench.hpp"
#include "omniplan/core/version.hpp"

namespace fs = std::filesystem;

namespace {

struct Figure {
  std::string name, value, unit, detail;  // detail: "(median of R x calls; min, max)"
};

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// A figure line, or nothing (a heading such as "vehicle paper_symmetric").
bool parseFigure(const std::string& line, Figure& f) {
  // Greedy name: the last ": " before the number (names may hold colons).
  static const std::regex pattern(
      R"(^(.*):\s+([-+]?(?:[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?|nan|inf))\s*([^\s(]*)\s*(.*)$)");
  std::smatch m;
  if (!std::regex_match(line, m, pattern)) return false;
  f = {trim(m[1]), m[2], m[3], trim(m[4])};
  return true;
}

std::string escapeCell(std::string s) {
  for (std::size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
  return s;
}

std::vector<fs::path> programsNextTo(const fs::path& self) {
  std::vector<fs::path> programs;
  for (const auto& entry : fs::directory_iterator(self.parent_path())) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || entry.path() == self) continue;
    if (name.rfind("perf_", 0) != 0 && name.rfind("bench_", 0) != 0) continue;
    if (::access(entry.path().c_str(), X_OK) != 0) continue;
    programs.push_back(entry.path());
  }
  std::sort(programs.begin(), programs.end());
  return programs;
}

std::string now() {
  const std::time_t t = std::time(nullptr);
  char buffer[64];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M %Z", std::localtime(&t));
  return buffer;
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path self = fs::canonical("/proc/self/exe");
  std::vector<fs::path> programs = programsNextTo(self);
  bool list = false;
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--list")
      list = true;
    else if (a == "--help" || a == "-h") {
      std::cout << "usage: perf_suite [--list] [PROGRAM...]\n";
      return 0;
    } else
      only.push_back(a);
  }
  if (!only.empty()) {
    std::vector<fs::path> chosen;
    for (const auto& name : only) {
      const auto it = std::find_if(programs.begin(), programs.end(),
                                   [&](const fs::path& p) { return p.filename() == name; });
      if (it == programs.end()) {
        std::cerr << "perf_suite: no benchmark program '" << name << "' next to " << self << "\n";
        return 1;
      }
      chosen.push_back(*it);
    }
    programs = chosen;
  }
  if (list) {
    for (const auto& p : programs) std::cout << p.filename().string() << "\n";
    return 0;
  }

  utsname system{};
  ::uname(&system);
  std::string machine = omniplan::bench::machineInfo();
  std::replace(machine.begin(), machine.end(), '\n', ';');
  std::cout << "# Performance figures\n\n"
            << "- machine: " << machine << "; " << system.sysname << " " << system.release << "\n"
            << "- build: omniplan " << omniplan::version() << ", g++ " << __VERSION__
#ifdef NDEBUG
            << ", optimised (NDEBUG)"
#else
            << ", NOT optimised (assertions on)"
#endif
            << "\n- date: " << now() << "\n- command: `perf_suite";
  for (const auto& o : only) std::cout << " " << o;
  std::cout << "` (" << programs.size() << " programs, one at a time)\n\n";

  int failures = 0;
  for (const auto& program : programs) {
    const std::string name = program.filename().string();
    std::cerr << "perf_suite: running " << name << " ...\n";
    omniplan::bench::ProcessResult result;
    omniplan::bench::runProcesses(
        {{{program.string()}, 0}}, 1,
        [&](std::size_t, const omniplan::bench::ProcessResult& r) { result = r; });
    std::cout << "## " << name << "\n\n";
    const std::string took = fmt::format("{:.1f} s", result.wall_time);
    if (!result.started || result.exit_code != 0) {
      ++failures;
      std::cout << "FAILED ("
                << (result.started ? "exit " + std::to_string(result.exit_code) : result.error)
                << ")\n\n```\n"
                << result.err_tail << "```\n\n";
      continue;
    }
    // Figure lines go into a figure table, headings into bold rows of it; a program's own
    // Markdown table rows ("| ... |") pass through as they are, as a table of their own.
    enum class Block { None, Figures, Table } block = Block::None;
    auto enter = [&](Block next) {
      if (block == next) return;
      if (block != Block::None) std::cout << "\n";
      if (next == Block::Figures)
        std::cout << "| figure | median | unit | repetitions, spread |\n|---|---:|---|---|\n";
      block = next;
    };
    std::istringstream lines(result.out);
    for (std::string line; std::getline(lines, line);) {
      if (trim(line).empty()) continue;
      Figure f;
      if (trim(line).front() == '|') {
        enter(Block::Table);
        std::cout << trim(line) << "\n";
      } else if (parseFigure(line, f)) {
        enter(Block::Figures);
        std::cout << "| " << escapeCell(f.name) << " | " << f.value << " | " << f.unit << " | "
                  << escapeCell(f.detail) << " |\n";
      } else {
        enter(Block::Figures);
        std::cout << "| **" << escapeCell(trim(line)) << "** | | | |\n";
      }
    }
    std::cout << "\n(" << name << " took " << took << ")\n\n";
  }
  return failures == 0 ? 0 : 1;
}
