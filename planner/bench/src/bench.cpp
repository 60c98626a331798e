// The benchmark as a whole: maps → runs → `omniplan plan` subprocesses → records → logs, plots.
#include <unistd.h>

#include <fmt/core.h>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "omniplan/bench/bench.hpp"
#include "omniplan/bench/summary.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/version.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/file_io.hpp"
#include "omniplan/kinodynamic/kinodynamic.hpp"
#include "temporary_folder.hpp"

namespace omniplan::bench {
namespace fs = std::filesystem;
namespace {

// Refinement and verification after the planner's time limit: the watchdog's allowance. Twice
// plan's --refine-time-limit (120 s): that limit is checked between mesh rounds and Ipopt's own
// counts wall-clock seconds per solve (ipopt_clock.hpp), so the time outside the solves, the
// verification and the process's start can run past it.
constexpr double kRefinementAllowance = 240;  // s
constexpr double kWatchdogSlack = 30;         // s: process start, map loading, writing

// The experiment name must be one word (the log grammar takes the line's last word).
std::string oneWord(const std::string& name, const std::string& file) {
  std::string word = name.empty() ? fs::path(file).stem().string() : name;
  for (char& c : word)
    if (std::isspace(static_cast<unsigned char>(c)) || c == '/' || c == ';') c = '_';
  return word;
}

std::string hostName() {
  char buffer[256] = {};
  if (::gethostname(buffer, sizeof buffer - 1) != 0) return "UNKNOWN";
  return oneWord(buffer, "UNKNOWN");
}

std::string isoNow() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  ::localtime_r(&now, &local);
  char buffer[64];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%S", &local);
  return buffer;
}

// The planners `omniplan plan --planner` takes, by their canonical names. (`plan` checks again;
// bench checks first so that a typo fails before hours of runs.)
std::string benchPlannerName(const std::string& name) {
  try {
    return canonicalPlannerName(name);
  } catch (const InputError& e) {
    throw InputError::option("planners", e.reason());  // the reason, renamed
  }
}

std::string joined(const std::vector<std::string>& items, const std::string& separator) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? separator : "") + items[i];
  return s;
}

}  // namespace

constexpr int kMaxRuns = 100000;  // seeds per planner and map

void validate(const BenchmarkOptions& options) {
  if (options.maps.empty()) throw InputError("maps", "give at least one map file");
  if (options.planners.empty()) throw InputError::option("planners", "give at least one planner");
  std::set<std::string> seen;
  for (const auto& p : options.planners) {
    const std::string name = benchPlannerName(p);
    if (!seen.insert(name).second) throw InputError::option("planners", "'" + p + "' given twice");
  }
  // Bounded so that the run list fits in memory and the benchmark ends (docs/bench.md).
  if (options.runs < 1 || options.runs > kMaxRuns)
    throw InputError::option("runs", "must be in [1, " + std::to_string(kMaxRuns) + "]");
  if (!(options.time_limit > 0 && options.time_limit <= 86400))
    throw InputError::option("time_limit", "must be in (0, 86400] s");
  if (options.jobs < 1 || options.jobs > 256)
    throw InputError::option("jobs", "must be in [1, 256]");
  if (options.shard.count < 1 || options.shard.index < 1 ||
      options.shard.index > options.shard.count)
    throw InputError::option("shard", "need 1 <= I <= N");
  if (!(options.watchdog >= 0 && options.watchdog <= 86400))
    throw InputError::option("watchdog", "must be in [0, 86400] s");
  if (options.out.empty()) throw InputError::option("out", "must not be empty");
  checkOutputPath(options.out, InputField::option("out"));
}

std::string commandLineForLog(const std::vector<std::string>& maps, const std::string& options) {
  std::string command = "omniplan bench";
  if (maps.size() <= kListedMaps)
    for (const auto& m : maps) command += " " + m;
  else
    command += " MAP... (" + std::to_string(maps.size()) + " maps)";
  return options.empty() ? command : command + " " + options;
}

std::string logFileFor(const std::string& out, const std::string& name, std::size_t map_count) {
  if (map_count == 1) return out;
  const fs::path p(out);
  return (p.parent_path() / (p.stem().string() + "." + name + p.extension().string())).string();
}

std::string svgFileFor(const std::string& out, const std::string& name) {
  const fs::path p(out);
  return (p.parent_path() / (p.stem().string() + "." + name + ".svg")).string();
}

std::vector<std::string> planCommand(const std::string& executable, const std::string& map_file,
                                     const RunSpec& spec, const BenchmarkOptions& options,
                                     const std::string& trajectory_file) {
  const std::string time_limit = fmt::format("{:.6g}", options.time_limit);
  std::vector<std::string> argv = {executable, "plan", map_file, "--planner", spec.planner,
                                   "--seed", std::to_string(spec.seed), "--time-limit", time_limit,
                                   "--json", "--quiet", "--out", trajectory_file,
                                   // No SVG per run: it costs time and would land in the
                                   // working directory (plan's default out/report.svg).
                                   "--report", ""};
  argv.insert(argv.end(), options.plan_arguments.begin(), options.plan_arguments.end());
  return argv;
}

namespace {
// Every log and boxplot that writeResults will write can be written (checked before the runs,
// so that a bad --out loses no results).
void checkResultPaths(const std::vector<std::string>& names, const std::string& out) {
  checkOutputPath(summarySvgFileFor(out), InputField::option("out"));
  for (const std::string& name : names) {
    if (svgFileFor(out, name) == summarySvgFileFor(out))
      throw InputError("maps", "map '" + name + "': its plot would be the summary's file " +
                                   summarySvgFileFor(out) + " (rename the map)");
    checkOutputPath(logFileFor(out, name, names.size()), InputField::option("out"));
    checkOutputPath(svgFileFor(out, name), InputField::option("out"));
  }
}
}  // namespace

std::vector<std::string> writeResults(const std::vector<LoggedExperiment>& experiments,
                                      const std::string& out) {
  std::vector<std::string> files;
  for (const auto& [e, header] : experiments) {
    std::ostringstream log;
    writeOmplLog(log, e, header);
    const std::string log_file = logFileFor(out, e.name, experiments.size());
    writeFileAtomically(log_file, log.str(), InputField::option("out"));
    files.push_back(log_file);
    const std::string svg_file = svgFileFor(out, e.name);
    writeFileAtomically(svg_file, boxplotSvg(e, header.time_limit), InputField::option("out"));
    files.push_back(svg_file);
  }
  const std::string summary_file = summarySvgFileFor(out);
  writeFileAtomically(summary_file, familyBoxplotSvg(summarizeFamilies(experiments)),
                      InputField::option("out"));
  files.push_back(summary_file);
  return files;
}

BenchmarkResult mergeLogs(const std::vector<std::string>& logs, const std::string& out) {
  if (logs.empty()) throw InputError("logs", "give at least one log to merge");
  if (out.empty()) throw InputError::option("out", "must not be empty");
  std::vector<LoggedExperiment> parts;
  for (const auto& file : logs) {
    std::ifstream in(file);
    if (!in) throw InputError(file, "cannot open the log");
    auto read = readOmplLog(in, file);
    if (read.empty()) throw InputError(file, "no experiment in the log");
    for (auto& x : read) {
      x.header.setup += "merged from: " + file + "\n";
      parts.push_back(std::move(x));
    }
  }
  BenchmarkResult result;
  result.experiments = mergeExperiments(parts);
  std::vector<std::string> names;
  for (const auto& [e, header] : result.experiments) names.push_back(e.name);
  checkResultPaths(names, out);
  for (const auto& [e, header] : result.experiments) {
    result.runs += e.runs.size();
    for (const auto& r : e.runs)
      if (r.outcome != Outcome::Verified) ++result.failed;
  }
  result.files = writeResults(result.experiments, out);
  return result;
}

namespace {

// Every map loaded (and so validated) before the first run starts, one experiment each.
std::vector<Experiment> loadExperiments(const BenchmarkOptions& options) {
  std::vector<Experiment> experiments;
  std::map<std::string, std::string> file_of_name;
  for (std::size_t i = 0; i < options.maps.size(); ++i) {
    const std::string file = resolveMapFile(options.maps[i]);
    const Map map = loadMap(file);
    Experiment e;
    e.name = oneWord(map.name, file);
    e.map_file = file;
    e.planners = options.planners;
    if (file_of_name.count(e.name))
      throw InputError("maps[" + std::to_string(i) + "]",
                       "map name '" + e.name + "' is also the name of " + file_of_name[e.name]);
    file_of_name[e.name] = file;
    experiments.push_back(e);
  }
  return experiments;
}

// The log header every experiment of a benchmark shares, and each one's setup text.
std::vector<LoggedExperiment> loggedExperiments(const std::vector<Experiment>& experiments,
                                                const BenchmarkOptions& options, double watchdog,
                                                const std::string& start_time, double total_time) {
  LogHeader header;
  header.host = hostName();
  header.start_time = start_time;
  header.cpu_info = machineInfo();
  header.time_limit = options.time_limit;
  header.runs_per_planner = options.runs;
  header.total_time = total_time;
  header.plan_arguments = joined(options.plan_arguments, " ");
  header.shard = options.shard;
  std::vector<LoggedExperiment> logged;
  for (const auto& e : experiments) {
    std::ostringstream setup;
    setup << "omniplan " << version() << " bench\n"
          << "command: " << options.command_line << "\n"
          << "map: " << e.map_file << "\n"
          << "planners: " << joined(options.planners, ",") << "\n"
          << "runs: seeds 1.." << options.runs << ", shard " << options.shard.index << "/"
          << options.shard.count << ", " << options.jobs << " in parallel\n"
          << "time limit: " << options.time_limit << " s (planner); watchdog " << watchdog
          << " s per run\n"
          << "plan arguments: " << header.plan_arguments << "\n";
    header.setup = setup.str();
    logged.push_back({e, header});
  }
  return logged;
}

}  // namespace

BenchmarkResult runBenchmark(
    const BenchmarkOptions& options_in, const std::string& executable,
    const std::function<void(const RunRecord&, std::size_t, std::size_t)>& on_run) {
  BenchmarkOptions options = options_in;
  validate(options);
  for (auto& p : options.planners) p = benchPlannerName(p);
  BenchmarkResult result;
  std::vector<Experiment> experiments = loadExperiments(options);
  std::vector<std::string> names;
  for (const Experiment& e : experiments) names.push_back(e.name);
  checkResultPaths(names, options.out);

  const std::vector<RunSpec> runs =
      shardRuns(enumerateRuns(options.maps.size(), options.planners, options.runs), options.shard);
  const double watchdog = options.watchdog > 0
                              ? options.watchdog
                              : options.time_limit + kRefinementAllowance + kWatchdogSlack;
  const TemporaryFolder scratch(fs::temp_directory_path(), "omniplan_bench_");
  std::vector<ProcessJob> jobs;
  std::vector<std::string> trajectory_files;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    trajectory_files.push_back((scratch.path() / ("run" + std::to_string(i) + ".json")).string());
    jobs.push_back({planCommand(executable, experiments[runs[i].map].map_file, runs[i], options,
                                trajectory_files.back()),
                    watchdog});
  }
  // One thread per run, so that --jobs decides how many cores a benchmark uses.
  std::vector<std::string> environment;
  for (const char* name : {"OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"})
    if (!std::getenv(name)) environment.push_back(std::string(name) + "=1");

  const auto start = std::chrono::steady_clock::now();
  const std::string start_time = isoNow();
  std::size_t done = 0;
  runProcesses(
      jobs, options.jobs,
      [&](std::size_t i, const ProcessResult& process) {
        RunRecord record = recordFromProcess(runs[i], process, options.time_limit);
        std::error_code ignored;
        fs::remove(trajectory_files[i], ignored);
        ++done;
        if (record.outcome != Outcome::Verified) ++result.failed;
        experiments[record.map].runs.push_back(record);
        if (on_run) on_run(record, done, runs.size());
      },
      environment);
  result.runs = runs.size();
  const double total_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.experiments = loggedExperiments(experiments, options, watchdog, start_time, total_time);
  result.files = writeResults(result.experiments, options.out);
  return result;
}

}  // namespace omniplan::bench
