#pragma once
// Planner benchmark (docs/bench.md): every (map, planner, seed) run is one `omniplan plan`
// subprocess (OMPL's RNG seed is process-global, and a crash or hang must cost one run, not the
// benchmark). Results are written in OMPL's benchmark log format, one experiment per map, so that
// `ompl_benchmark_statistics` loads them into SQLite.
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace omniplan::bench {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------- which runs

struct RunSpec {
  std::size_t map = 0;  // index into the map list
  std::string planner;  // "SST", "RRT", ...
  unsigned long seed = 1;
};

// Every (map, planner, seed) with seeds 1..runs, ordered by map, then planner, then seed.
std::vector<RunSpec> enumerateRuns(std::size_t map_count, const std::vector<std::string>& planners,
                                   int runs);

struct Shard {
  int index = 1;  // I, 1-based
  int count = 1;  // N
};
// "I/N" with 1 ≤ I ≤ N; InputError::option("shard", ...) otherwise.
Shard parseShard(const std::string& text);
// The I-th of N disjoint slices: positions p (0-based) with p mod N = I − 1. Round robin keeps
// every shard's mix of maps and planners (and so its cost) close to the others'.
std::vector<RunSpec> shardRuns(const std::vector<RunSpec>& runs, const Shard& shard);

// ---------------------------------------------------------------- subprocesses

struct ProcessJob {
  std::vector<std::string> argv;  // argv[0] is the program path
  double timeout = 0;             // s of wall clock; the process is killed after it (0: none)
};

struct ProcessResult {
  bool started = false;  // false: the program could not be started (see `error`)
  bool timed_out = false;
  int exit_code = -1;        // when it exited normally
  int signal = 0;            // when it was killed by a signal (SIGKILL after a timeout)
  double wall_time = 0;      // s
  double max_rss_mb = kNaN;  // peak resident memory
  std::string out;           // everything it wrote to stdout
  std::string err_tail;      // the last lines it wrote to stderr (at most ~4 kB)
  std::string error;         // why it could not be started
};

// Runs the jobs, at most `parallel` at a time, each with stdin from /dev/null and its own
// captured stdout/stderr. `on_done(job index, result)` is called on the calling thread as each
// one finishes (completion order). `environment` entries "NAME=value" are added to (and override)
// the current environment of the children.
void runProcesses(const std::vector<ProcessJob>& jobs, int parallel,
                  const std::function<void(std::size_t, const ProcessResult&)>& on_done,
                  const std::vector<std::string>& environment = {});

// ---------------------------------------------------------------- one run's record

// What became of a run, as a whole (the log's "outcome" enum; the order is part of the format).
enum class Outcome {
  Verified,            // refined trajectory passed dense verification
  VerificationFailed,  // refined, but dense verification found violations
  RefinementFailed,    // the planner's trajectory could not be refined
  NoSolution,          // the planner found no exact solution within the time limit
  Timeout,             // killed by the watchdog
  Crashed,             // the run's process died on a signal
  Error,               // the run's process exited with an error
  InvalidOutput,       // it exited, but its JSON summary is missing or malformed
  NotRefined,          // verified kinodynamic trajectory, refinement not asked for (--no-refine)
};
const std::vector<std::string>& outcomeNames();
std::string outcomeName(Outcome outcome);

// Ipopt's ApplicationReturnStatus names, "not run" first and "other" last (the log's
// "ipopt_status" enum). ipoptStatusIndex maps a status text to its index ("other" if unknown).
const std::vector<std::string>& ipoptStatusNames();
int ipoptStatusIndex(const std::string& status);

// OMPL's PlannerStatus names in StatusType order (the log's "status" enum, as OMPL writes it).
const std::vector<std::string>& plannerStatusNames();

struct RunRecord {
  std::size_t map = 0;
  std::string planner;
  unsigned long seed = 0;
  Outcome outcome = Outcome::Error;
  int planner_status = 0;                // index into plannerStatusNames()
  bool solved = false;                   // as OMPL: an exact or approximate solution
  bool approximate = false;              // only an approximate one
  double time = kNaN;                    // s to the first exact solution, or spent without one
  double kinodynamic_duration = kNaN;    // s, of the planner's trajectory
  double solution_length = kNaN;         // m, path length of the planner's trajectory
  long solution_segments = -1;           // control segments of the planner's trajectory
  double min_margin_kinodynamic = kNaN;  // min_t,i N_i − ε [N] of the planner's trajectory
  double refined_duration = kNaN;        // s
  double refinement_time = kNaN;         // s, wall
  std::string ipopt_status = "not run";
  double min_margin_refined = kNaN;  // N, of the refined trajectory (replayed)
  bool verification_passed = false;  // the refined trajectory passed dense verification
  double memory_mb = kNaN;           // peak resident memory of the run's process
  double wall_time = kNaN;           // s, the whole run's process
  int exit_code = -1;
  std::string message;  // why it failed (last stderr line, watchdog, ...), empty on success
};

// The record of a finished run from its process result and its `plan --json` summary (read by
// omniplan::planner's readPlanSummary). Never throws: whatever went wrong becomes the outcome
// (timeout, crash, error, invalid output).
RunRecord recordFromProcess(const RunSpec& spec, const ProcessResult& process, double time_limit);

// ---------------------------------------------------------------- statistics

// Linear interpolation between order statistics (numpy's default); NaN for no values;
// +∞ values are allowed (censored data: a run without a solution has time-to-solution ∞).
double percentile(std::vector<double> values, double fraction);
double median(std::vector<double> values);

struct BoxStats {
  std::size_t n = 0;
  double q1 = kNaN, median = kNaN, q3 = kNaN;
  double whisker_low = kNaN, whisker_high = kNaN;  // extreme data within 1.5 IQR of the box
  std::vector<double> outliers;
};
BoxStats boxStats(std::vector<double> values);  // finite values only

struct PlannerSummary {
  std::string planner;
  std::size_t runs = 0, solved = 0, verified = 0;  // solved: exact planner solutions
  double time_median = kNaN, time_p90 = kNaN;      // s to first solution; ∞ where runs failed
  double kinodynamic_duration_median = kNaN;       // s, over solved runs
  double refined_duration_median = kNaN;           // s, over verified runs
  double refinement_time_median = kNaN;            // s, over runs that were refined
  double min_margin_kinodynamic = kNaN;            // N, min over solved runs
  double min_margin_refined = kNaN;                // N, min over verified runs
};
PlannerSummary summarizePlanner(const std::string& planner, const std::vector<RunRecord>& runs);

// ---------------------------------------------------------------- one experiment per map

struct Experiment {
  std::string name;  // one token (the OMPL log's experiment name is its last word)
  std::string map_file;
  std::vector<std::string> planners;
  std::vector<RunRecord> runs;  // this map's runs
};

struct LogHeader {
  std::string host;        // one token
  std::string start_time;  // ISO 8601
  std::string cpu_info;
  std::string setup;      // free text: command, versions, settings
  double time_limit = 0;  // s per run (OMPL stage)
  int runs_per_planner = 0;
  double total_time = 0;       // s spent on the whole benchmark
  std::string plan_arguments;  // extra `omniplan plan` arguments (a planner setting)
  Shard shard;
};

// One OMPL benchmark log experiment (the grammar of ompl::tools::Benchmark::saveResultsToStream
// as ompl_benchmark_statistics 1.5 parses it). The enums are fixed lists, so logs from shards or
// other machines load into one database.
void writeOmplLog(std::ostream& out, const Experiment& experiment, const LogHeader& header);

// ---------------------------------------------------------------- reading logs back

struct LoggedExperiment {
  Experiment experiment;
  LogHeader header;
};
// Every experiment in a stream of omniplan bench logs: one file, or several concatenated (which
// ompl_benchmark_statistics 1.5 cannot read: it takes the first experiment of each file only).
// Errors are InputError("<source>:<line>", reason).
std::vector<LoggedExperiment> readOmplLog(std::istream& in, const std::string& source);
// Experiments of the same name (shards of one benchmark) merged into one: their runs together,
// total times summed, shard 1/1. InputError when settings differ or a run appears twice.
std::vector<LoggedExperiment> mergeExperiments(const std::vector<LoggedExperiment>& parts);

// Markdown: a heading and one row per planner. Runs without an exact solution count as taking
// longer than `time_limit` (so a percentile they reach shows as "> limit").
std::string markdownTable(const Experiment& experiment, double time_limit);

// SVG: boxplots per planner of time to first solution and of refined duration.
std::string boxplotSvg(const Experiment& experiment, double time_limit);

// "<CPU model> x <logical CPUs>\nMemTotal: ...": the machine figures depend on.
std::string machineInfo();

// "[########------] 12/300  elapsed 1m05s  left ~26m10s"
std::string progressText(std::size_t done, std::size_t total, double elapsed_seconds,
                         int bar_width = 24);
std::string formatDuration(double seconds);  // "45s", "3m07s", "1h02m"

// ---------------------------------------------------------------- the whole benchmark

struct BenchmarkOptions {
  std::vector<std::string> maps;  // map files (or shipped map names)
  std::vector<std::string> planners = {"SST", "RRT", "KPIECE1", "EST", "PDST"};
  int runs = 10;           // seeds 1..runs
  double time_limit = 10;  // s per run, OMPL stage
  int jobs = 1;            // runs in parallel
  Shard shard;
  std::string out = "bench.log";
  double watchdog = 0;  // s of wall clock per run; 0: time_limit + refinement allowance
  std::vector<std::string> plan_arguments;  // passed on to every `omniplan plan`
  std::string command_line;                 // recorded in the log's setup text
};

void validate(const BenchmarkOptions& options);  // InputError naming the option

// `omniplan bench MAP... OPTIONS` as every log's setup records it (BenchmarkOptions::
// command_line): the maps listed when there are at most kListedMaps, else only their count, as
// each log's "map:" line names its own (a list in every map's log grows the logs with the square
// of the map count: 20 kB per log with 350 maps).
constexpr std::size_t kListedMaps = 4;
std::string commandLineForLog(const std::vector<std::string>& maps, const std::string& options);

// Where the results for map `name` go: with one map, `out` itself; with several, the map name
// before the extension ("results.log" → "results.corridor.log"). The SVG is always
// "<out stem>.<name>.svg".
std::string logFileFor(const std::string& out, const std::string& name, std::size_t map_count);
std::string svgFileFor(const std::string& out, const std::string& name);

struct BenchmarkResult {
  std::vector<LoggedExperiment> experiments;
  std::vector<std::string> files;    // written, in order
  std::size_t runs = 0, failed = 0;  // failed: anything but Outcome::Verified
};

// Runs the (sharded) benchmark with `executable` (the omniplan program) and writes the logs and
// plots; `on_run(record, done, total)` reports progress on the calling thread.
BenchmarkResult runBenchmark(
    const BenchmarkOptions& options, const std::string& executable,
    const std::function<void(const RunRecord&, std::size_t, std::size_t)>& on_run = {});

// Writes each experiment's log and boxplot SVG (logFileFor, svgFileFor); returns the files.
std::vector<std::string> writeResults(const std::vector<LoggedExperiment>& experiments,
                                      const std::string& out);

// `omniplan bench --merge`: reads logs (shards, or concatenated logs), merges experiments of the
// same map, and writes them (with plots) as one benchmark would have.
BenchmarkResult mergeLogs(const std::vector<std::string>& logs, const std::string& out);

// The argument vector of one run's `omniplan plan` (summary on stdout, trajectory to
// `trajectory_file`, no SVG report, no progress lines), `plan_arguments` last.
std::vector<std::string> planCommand(const std::string& executable, const std::string& map_file,
                                     const RunSpec& spec, const BenchmarkOptions& options,
                                     const std::string& trajectory_file);

}  // namespace omniplan::bench
