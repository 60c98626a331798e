// OMPL benchmark log writer: the grammar of ompl::tools::Benchmark::saveResultsToStream, as
// ompl_benchmark_statistics (OMPL 1.5) reads it into SQLite.
#include <ompl/base/PlannerStatus.h>
#include <ompl/config.h>

#include <fmt/core.h>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <istream>
#include <limits>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "omniplan/bench/bench.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan::bench {
namespace {

// A number as the parser wants it: "nan" and "inf" load as NULL.
std::string number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return "inf";
  return fmt::format("{:.10g}", value);
}

std::string boolean(bool value) {
  return value ? "1" : "0";
}

// One line, and no "; " (the run separator) or " = " (the property separator).
std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r' || c == ';') c = ' ';
  for (std::size_t p; (p = text.find(" = ")) != std::string::npos;) text.replace(p, 3, " := ");
  return text;
}

// Multiline values end at a line starting with "|>>>".
std::string block(std::string text) {
  for (std::size_t p = 0; (p = text.find("|>>>", p)) != std::string::npos; p += 5)
    text.replace(p, 4, "| >>>");
  if (!text.empty() && text.back() != '\n') text += '\n';
  return text;
}

// Reading back: "nan", "inf" and "" are no value.
double readNumber(const std::string& text) {
  if (text.empty() || text == "nan" || text == "inf" || text == "-inf") return kNaN;
  std::size_t used = 0;
  const double value = std::stod(text, &used);
  if (used != text.size()) throw std::invalid_argument("not a number: '" + text + "'");
  return value;
}

long readInteger(const std::string& text, long none) {
  if (text.empty() || text == "nan") return none;
  std::size_t used = 0;
  const long value = std::stol(text, &used);
  if (used != text.size()) throw std::invalid_argument("not an integer: '" + text + "'");
  return value;
}

bool readBoolean(const std::string& text) {
  if (text == "1" || text == "true") return true;
  if (text == "0" || text == "false" || text.empty()) return false;
  throw std::invalid_argument("not a boolean: '" + text + "'");
}

// The enum lists a log declares (name → descriptions by value).
using EnumLists = std::map<std::string, std::vector<std::string>>;

// The description an enum value stands for in the log being read.
std::string enumText(const EnumLists& enums, const std::string& name, const std::string& value) {
  const auto list = enums.find(name);
  const long index = readInteger(value, -1);
  if (list == enums.end() || index < 0 || index >= static_cast<long>(list->second.size()))
    throw std::invalid_argument("value " + value + " of enum " + name + " is not declared");
  return list->second[static_cast<std::size_t>(index)];
}

int indexIn(const std::vector<std::string>& names, const std::string& name, const char* what) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  throw std::invalid_argument(std::string("unknown ") + what + " '" + name + "'");
}

struct RunProperty {
  const char* name;  // "name TYPE"; the SQLite column is the name with spaces as underscores
  std::string (*get)(const RunRecord&);
  void (*set)(RunRecord&, const std::string&, const EnumLists&);
};

using R = RunRecord;
using S = const std::string&;
using E = const EnumLists&;

// The order here is the column order in the log (and the database).
const RunProperty kRunProperties[] = {
    {"seed INTEGER", [](const R& r) { return std::to_string(r.seed); },
     [](R& r, S v, E) { r.seed = static_cast<unsigned long>(readInteger(v, 0)); }},
    {"time REAL", [](const R& r) { return number(r.time); },
     [](R& r, S v, E) { r.time = readNumber(v); }},
    {"solved BOOLEAN", [](const R& r) { return boolean(r.solved); },
     [](R& r, S v, E) { r.solved = readBoolean(v); }},
    {"approximate solution BOOLEAN", [](const R& r) { return boolean(r.approximate); },
     [](R& r, S v, E) { r.approximate = readBoolean(v); }},
    {"status ENUM", [](const R& r) { return std::to_string(r.planner_status); },
     [](R& r, S v, E e) {
       enumText(e, "status", v);  // declared
       r.planner_status = static_cast<int>(readInteger(v, 0));
     }},
    {"outcome ENUM", [](const R& r) { return std::to_string(static_cast<int>(r.outcome)); },
     [](R& r, S v, E e) {
       r.outcome =
           static_cast<Outcome>(indexIn(outcomeNames(), enumText(e, "outcome", v), "outcome"));
     }},
    {"kinodynamic duration REAL", [](const R& r) { return number(r.kinodynamic_duration); },
     [](R& r, S v, E) { r.kinodynamic_duration = readNumber(v); }},
    {"solution length REAL", [](const R& r) { return number(r.solution_length); },
     [](R& r, S v, E) { r.solution_length = readNumber(v); }},
    {"solution segments INTEGER",
     [](const R& r) {
       return r.solution_segments < 0 ? std::string() : std::to_string(r.solution_segments);
     },
     [](R& r, S v, E) { r.solution_segments = readInteger(v, -1); }},
    {"min reaction margin kinodynamic REAL",
     [](const R& r) { return number(r.min_margin_kinodynamic); },
     [](R& r, S v, E) { r.min_margin_kinodynamic = readNumber(v); }},
    {"refined duration REAL", [](const R& r) { return number(r.refined_duration); },
     [](R& r, S v, E) { r.refined_duration = readNumber(v); }},
    {"refinement time REAL", [](const R& r) { return number(r.refinement_time); },
     [](R& r, S v, E) { r.refinement_time = readNumber(v); }},
    {"ipopt status ENUM",
     [](const R& r) { return std::to_string(ipoptStatusIndex(r.ipopt_status)); },
     [](R& r, S v, E e) { r.ipopt_status = enumText(e, "ipopt_status", v); }},
    {"min reaction margin refined REAL", [](const R& r) { return number(r.min_margin_refined); },
     [](R& r, S v, E) { r.min_margin_refined = readNumber(v); }},
    {"verification passed BOOLEAN", [](const R& r) { return boolean(r.verification_passed); },
     [](R& r, S v, E) { r.verification_passed = readBoolean(v); }},
    {"memory REAL", [](const R& r) { return number(r.memory_mb); },
     [](R& r, S v, E) { r.memory_mb = readNumber(v); }},
    {"wall time REAL", [](const R& r) { return number(r.wall_time); },
     [](R& r, S v, E) { r.wall_time = readNumber(v); }},
    {"exit code INTEGER", [](const R& r) { return std::to_string(r.exit_code); },
     [](R& r, S v, E) { r.exit_code = static_cast<int>(readInteger(v, -1)); }},
};

void writeEnum(std::ostream& out, const char* name, const std::vector<std::string>& values) {
  out << name;
  for (const auto& v : values) out << '|' << v;
  out << '\n';
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

const std::vector<std::string>& outcomeNames() {
  static const std::vector<std::string> names = {
      "verified", "verification failed", "refinement failed", "no solution", "timeout", "crashed",
      "error",    "invalid output",      "not refined"};
  return names;
}

std::string outcomeName(Outcome outcome) {
  return outcomeNames().at(static_cast<std::size_t>(outcome));
}

const std::vector<std::string>& ipoptStatusNames() {
  static const std::vector<std::string> names = {"not run",
                                                 "Solve_Succeeded",
                                                 "Solved_To_Acceptable_Level",
                                                 "Infeasible_Problem_Detected",
                                                 "Search_Direction_Becomes_Too_Small",
                                                 "Diverging_Iterates",
                                                 "User_Requested_Stop",
                                                 "Feasible_Point_Found",
                                                 "Maximum_Iterations_Exceeded",
                                                 "Restoration_Failed",
                                                 "Error_In_Step_Computation",
                                                 "Maximum_CpuTime_Exceeded",
                                                 "Not_Enough_Degrees_Of_Freedom",
                                                 "Invalid_Problem_Definition",
                                                 "Invalid_Option",
                                                 "Invalid_Number_Detected",
                                                 "Unrecoverable_Exception",
                                                 "NonIpopt_Exception_Thrown",
                                                 "Insufficient_Memory",
                                                 "Internal_Error",
                                                 "other"};
  return names;
}

int ipoptStatusIndex(const std::string& status) {
  const auto& names = ipoptStatusNames();
  const std::string key = lower(status);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (lower(names[i]) == key) return static_cast<int>(i);
  // Ipopt's SolverReturn names, as an algorithm reports them, mean the same outcomes.
  static const std::pair<const char*, const char*> solver_return[] = {
      {"success", "Solve_Succeeded"},
      {"stop_at_acceptable_point", "Solved_To_Acceptable_Level"},
      {"local_infeasibility", "Infeasible_Problem_Detected"},
      {"stop_at_tiny_step", "Search_Direction_Becomes_Too_Small"},
      {"diverging_iterates", "Diverging_Iterates"},
      {"user_requested_stop", "User_Requested_Stop"},
      {"feasible_point_found", "Feasible_Point_Found"},
      {"maxiter_exceeded", "Maximum_Iterations_Exceeded"},
      {"restoration_failure", "Restoration_Failed"},
      {"error_in_step_computation", "Error_In_Step_Computation"},
      {"cputime_exceeded", "Maximum_CpuTime_Exceeded"},
      {"too_few_degrees_of_freedom", "Not_Enough_Degrees_Of_Freedom"},
      {"invalid_number_detected", "Invalid_Number_Detected"},
      {"invalid_option", "Invalid_Option"},
      {"out_of_memory", "Insufficient_Memory"},
      {"internal_error", "Internal_Error"},
      {"", "not run"}};
  for (const auto& [from, to] : solver_return)
    if (key == from) return ipoptStatusIndex(to);
  return static_cast<int>(names.size()) - 1;
}

const std::vector<std::string>& plannerStatusNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (int i = 0; i < ompl::base::PlannerStatus::TYPE_COUNT; ++i)
      n.push_back(ompl::base::PlannerStatus(static_cast<ompl::base::PlannerStatus::StatusType>(i))
                      .asString());
    return n;
  }();
  return names;
}

void writeOmplLog(std::ostream& out, const Experiment& experiment, const LogHeader& header) {
  // Debian's ompl/config.h leaves OMPL_VERSION empty; the numeric parts are set.
  out << "OMPL version " << OMPL_MAJOR_VERSION << '.' << OMPL_MINOR_VERSION << '.'
      << OMPL_PATCH_VERSION << '\n';
  out << "Experiment " << experiment.name << '\n';
  out << "3 experiment properties\n";
  // The parser splits at " = " after stripping the line: the value must not be empty.
  out << "map_file TEXT = " << (experiment.map_file.empty() ? "-" : oneLine(experiment.map_file))
      << '\n';
  out << "shard_index INTEGER = " << header.shard.index << '\n';
  out << "shard_count INTEGER = " << header.shard.count << '\n';
  out << "Running on " << (header.host.empty() ? "UNKNOWN" : header.host) << '\n';
  out << "Starting at " << header.start_time << '\n';
  out << "<<<|\n" << block(header.setup) << "|>>>\n";
  out << "<<<|\n" << block(header.cpu_info) << "|>>>\n";
  // Every run has its own seed (the "seed" run property); the experiment's is their range.
  out << "1.." << header.runs_per_planner << " is the random seed\n";
  out << number(header.time_limit) << " seconds per run\n";
  out << "0 MB per run\n";  // memory is measured ("memory" run property), not limited
  out << header.runs_per_planner << " runs per planner\n";
  out << number(header.total_time) << " seconds spent to collect the data\n";
  out << "3 enum types\n";
  writeEnum(out, "status", plannerStatusNames());
  writeEnum(out, "outcome", outcomeNames());
  writeEnum(out, "ipopt_status", ipoptStatusNames());
  out << experiment.planners.size() << " planners\n";
  for (const auto& planner : experiment.planners) {
    out << "control_" << planner << '\n';
    out << "2 common properties\n";
    out << "time_limit = " << number(header.time_limit) << '\n';
    out << "plan_arguments = " << oneLine(header.plan_arguments) << '\n';
    out << std::size(kRunProperties) << " properties for each run\n";
    for (const auto& p : kRunProperties) out << p.name << '\n';
    std::vector<const RunRecord*> runs;
    for (const auto& r : experiment.runs)
      if (r.planner == planner) runs.push_back(&r);
    std::stable_sort(runs.begin(), runs.end(),
                     [](const RunRecord* a, const RunRecord* b) { return a->seed < b->seed; });
    out << runs.size() << " runs\n";
    for (const RunRecord* r : runs) {
      for (const auto& p : kRunProperties) out << p.get(*r) << "; ";
      out << '\n';
    }
    out << ".\n";
  }
}

}  // namespace omniplan::bench

namespace omniplan::bench {
namespace {

// Lines of a log with their numbers, for errors that say where.
class LineReader {
 public:
  LineReader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
  std::string require(const char* what) {
    std::string line;
    if (!next(line)) fail(std::string("ended before ") + what);
    return line;
  }
  [[noreturn]] void fail(const std::string& reason) const {
    throw InputError(source_ + ":" + std::to_string(number_), reason);
  }

 private:
  std::istream& in_;
  std::string source_;
  std::size_t number_ = 0;
};

std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> t;
  std::istringstream in(line);
  for (std::string w; in >> w;) t.push_back(w);
  return t;
}

bool endsWith(const std::string& line, const std::string& suffix) {
  return line.size() >= suffix.size() &&
         line.compare(line.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string afterPrefix(LineReader& r, const std::string& line, const std::string& prefix) {
  if (line.rfind(prefix, 0) != 0) r.fail("expected '" + prefix + "...'");
  return line.substr(prefix.size());
}

// "<number> <suffix>": the number.
double leadingNumber(LineReader& r, const std::string& line, const std::string& suffix) {
  if (!endsWith(line, suffix)) r.fail("expected '<number> " + suffix + "'");
  try {
    return readNumber(tokens(line).at(0));
  } catch (const std::exception&) {
    r.fail("expected '<number> " + suffix + "'");
  }
}

// A count (planners, properties, runs): a whole number in [0, INT_MAX], never cast from 1e90.
int leadingCount(LineReader& r, const std::string& line, const std::string& suffix) {
  const double n = leadingNumber(r, line, suffix);
  if (!(n >= 0 && n <= std::numeric_limits<int>::max() && n == std::floor(n)))
    r.fail("expected a whole number of " + suffix);
  return static_cast<int>(n);
}

// A line whose second word is "version" is the log's version line, and then exactly what
// writeOmplLog writes: "OMPL version <major.minor.patch>" (a stray byte before it breaks the log).
bool isVersionLine(LineReader& r, const std::string& line) {
  const std::vector<std::string> words = tokens(line);
  if (words.size() < 2 || words[1] != "version") return false;
  const std::string prefix = "OMPL version ";
  const std::string number = line.rfind(prefix, 0) == 0 ? line.substr(prefix.size()) : "";
  const bool dotted = !number.empty() && number.front() != '.' && number.back() != '.' &&
                      number.find_first_not_of("0123456789.") == std::string::npos;
  if (!dotted) r.fail("expected 'OMPL version <major.minor.patch>'");
  return true;
}

std::string multiline(LineReader& r) {
  std::string text, line;
  for (;;) {
    line = r.require("the end of a <<<| block");
    if (line.rfind("|>>>", 0) == 0) return text;
    text += line + "\n";
  }
}

// "<n> experiment properties" and the n lines after it (map_file, shard_index, shard_count are
// read; the others skipped); `line` is then the "Running on" line.
void readExperimentProperties(LineReader& r, std::string& line, LoggedExperiment& x) {
  const int n = leadingCount(r, line, "experiment properties");
  for (int i = 0; i < n; ++i) {
    line = r.require("an experiment property");
    const auto eq = line.find(" = ");
    const auto name =
        eq == std::string::npos ? decltype(tokens(line))() : tokens(line.substr(0, eq));
    if (name.empty()) r.fail("expected '<name> <TYPE> = <value>'");  // also " = x"
    const std::string key = name.front(), value = line.substr(eq + 3);
    try {
      if (key == "map_file") x.experiment.map_file = value == "-" ? "" : value;
      if (key == "shard_index") x.header.shard.index = static_cast<int>(readInteger(value, 1));
      if (key == "shard_count") x.header.shard.count = static_cast<int>(readInteger(value, 1));
    } catch (const std::exception& e) {
      r.fail(e.what());
    }
  }
  line = r.require("Running on");
}

// From "Running on" to "seconds spent to collect the data"; `line` is then the line after it.
void readRunHeader(LineReader& r, std::string& line, LoggedExperiment& x) {
  x.header.host = afterPrefix(r, line, "Running on ");
  x.header.start_time = afterPrefix(r, r.require("Starting at"), "Starting at ");
  if (r.require("<<<|") != "<<<|") r.fail("expected '<<<|' (the setup)");
  x.header.setup = multiline(r);
  line = r.require("the random seed");
  if (line == "<<<|") {
    x.header.cpu_info = multiline(r);
    line = r.require("the random seed");
  }
  if (!endsWith(line, " is the random seed")) r.fail("expected '<seed> is the random seed'");
  x.header.time_limit = leadingNumber(r, r.require("seconds per run"), "seconds per run");
  leadingNumber(r, r.require("MB per run"), "MB per run");
  line = r.require("runs per planner");
  if (endsWith(line, " runs per planner")) {
    x.header.runs_per_planner = leadingCount(r, line, "runs per planner");
    line = r.require("seconds spent to collect the data");
  }
  x.header.total_time = leadingNumber(r, line, "seconds spent to collect the data");
  line = r.require("planners");
}

// The "<n> enum types" block when `line` starts it; `line` is then the "planners" line.
EnumLists readEnums(LineReader& r, std::string& line) {
  EnumLists enums;
  if (tokens(line).size() >= 2 && tokens(line)[1] == "enum") {
    const int n = leadingCount(r, line, tokens(line).back());
    for (int i = 0; i < n; ++i) {
      std::istringstream fields(r.require("an enum"));
      std::string name, value;
      std::getline(fields, name, '|');
      auto& list = enums[name];
      while (std::getline(fields, value, '|')) list.push_back(value);
    }
    line = r.require("planners");
  }
  return enums;
}

// The run lines of one planner, in the order of `columns` (null: a column not read).
void readRuns(LineReader& r, const std::string& planner, std::size_t map,
              const std::vector<const RunProperty*>& columns, const EnumLists& enums,
              LoggedExperiment& x) {
  const int runs = leadingCount(r, r.require("runs"), "runs");
  for (int i = 0; i < runs; ++i) {
    const std::string line = r.require("a run");
    RunRecord record;
    record.planner = planner;
    record.map = map;
    std::size_t start = 0;
    for (const RunProperty* column : columns) {
      const auto end = line.find("; ", start);
      if (end == std::string::npos) r.fail("a run with fewer values than properties");
      try {
        if (column) column->set(record, line.substr(start, end - start), enums);
      } catch (const std::exception& e) {
        r.fail(std::string(column->name) + ": " + e.what());
      }
      start = end + 2;
    }
    if (record.outcome != Outcome::Verified) record.message = outcomeName(record.outcome);
    x.experiment.runs.push_back(record);
  }
}

// One planner's block: its name, common properties, run properties, runs and the closing '.'.
void readPlanner(LineReader& r, std::size_t map, const EnumLists& enums, LoggedExperiment& x) {
  std::string planner = r.require("a planner name");
  if (planner.rfind("control_", 0) == 0) planner = planner.substr(8);
  x.experiment.planners.push_back(planner);
  const int common = leadingCount(r, r.require("common properties"), "common properties");
  for (int i = 0; i < common; ++i) {
    const std::string line = r.require("a common property");
    if (line.rfind("plan_arguments = ", 0) == 0) x.header.plan_arguments = line.substr(17);
    if (line == "plan_arguments =") x.header.plan_arguments.clear();
  }
  const int count =
      leadingCount(r, r.require("properties for each run"), "properties for each run");
  std::vector<const RunProperty*> columns;
  for (int i = 0; i < count; ++i) {
    const std::string line = r.require("a run property");
    const RunProperty* known = nullptr;
    for (const auto& property : kRunProperties)
      if (line == property.name) known = &property;
    columns.push_back(known);  // unknown columns are skipped
  }
  readRuns(r, planner, map, columns, enums, x);
  if (r.require("'.'") != ".") r.fail("expected '.' after the runs (progress data is not read)");
}

}  // namespace

std::vector<LoggedExperiment> readOmplLog(std::istream& in, const std::string& source) {
  std::vector<LoggedExperiment> result;
  LineReader r(in, source);
  std::string line;
  while (r.next(line)) {
    if (tokens(line).empty()) continue;
    LoggedExperiment x;
    if (isVersionLine(r, line)) line = r.require("Experiment");
    x.experiment.name = afterPrefix(r, line, "Experiment ");
    line = r.require("Running on");
    if (endsWith(line, " experiment properties")) readExperimentProperties(r, line, x);
    readRunHeader(r, line, x);
    const EnumLists enums = readEnums(r, line);
    const int planners = leadingCount(r, line, "planners");
    for (int p = 0; p < planners; ++p) readPlanner(r, result.size(), enums, x);
    result.push_back(std::move(x));
  }
  return result;
}

std::vector<LoggedExperiment> mergeExperiments(const std::vector<LoggedExperiment>& parts) {
  std::vector<LoggedExperiment> merged;
  std::map<std::string, std::size_t> index_of;
  std::map<std::string, std::set<std::pair<std::string, unsigned long>>> seen;
  for (const auto& part : parts) {
    const std::string& name = part.experiment.name;
    const auto found = index_of.find(name);
    if (found == index_of.end()) {
      index_of[name] = merged.size();
      merged.push_back(part);
      merged.back().experiment.runs.clear();
      merged.back().header.shard = {1, 1};
    } else {
      auto& into = merged[found->second];
      auto differs = [&](const std::string& what) {
        throw InputError("experiment " + name, what + " differs between the logs merged");
      };
      if (into.header.time_limit != part.header.time_limit) differs("the time limit");
      if (into.header.plan_arguments != part.header.plan_arguments) differs("plan arguments");
      if (into.experiment.map_file != part.experiment.map_file) differs("the map file");
      into.header.total_time += part.header.total_time;
      into.header.runs_per_planner =
          std::max(into.header.runs_per_planner, part.header.runs_per_planner);
      if (part.header.host != into.header.host &&
          into.header.host.find(part.header.host) == std::string::npos)
        into.header.host += "," + part.header.host;
      into.header.start_time = std::min(into.header.start_time, part.header.start_time);
      for (const auto& planner : part.experiment.planners)
        if (std::find(into.experiment.planners.begin(), into.experiment.planners.end(), planner) ==
            into.experiment.planners.end())
          into.experiment.planners.push_back(planner);
    }
    auto& into = merged[index_of[name]];
    for (RunRecord run : part.experiment.runs) {
      if (!seen[name].insert({run.planner, run.seed}).second)
        throw InputError("experiment " + name, "run " + run.planner + " seed " +
                                                   std::to_string(run.seed) +
                                                   " appears in more than one log");
      run.map = index_of[name];
      into.experiment.runs.push_back(run);
    }
  }
  return merged;
}

}  // namespace omniplan::bench
