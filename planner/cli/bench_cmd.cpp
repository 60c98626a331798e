// omniplan bench: every planner on every map, N seeds each, into OMPL benchmark logs.
#include <unistd.h>

#include <fmt/core.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "omniplan/bench/bench.hpp"
#include "omniplan/bench/summary.hpp"

namespace omniplan::cli {
namespace {

struct BenchArguments {
  std::vector<std::string> maps;
  std::string planners = "SST,RRT,KPIECE1,EST,PDST";
  int runs = 10;
  double time_limit = 10;
  int jobs = 1;
  std::string shard = "1/1";
  std::string out = "bench.log";
  double watchdog = 0;
  std::string plan_args;
  bool merge = false;
  bool json = false;
};

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> items;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, separator))
    if (!item.empty()) items.push_back(item);
  return items;
}

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> items;
  std::istringstream in(text);
  for (std::string w; in >> w;) items.push_back(w);
  return items;
}

std::string selfExecutable() {
  std::string path(4096, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", path.data(), path.size() - 1);
  if (n <= 0) throw std::runtime_error("cannot find the omniplan program (/proc/self/exe)");
  path.resize(static_cast<std::size_t>(n));
  return path;
}

std::string describe(const bench::RunRecord& r, const std::vector<std::string>& map_names) {
  std::string text = map_names.at(r.map) + " " + r.planner + " seed " + std::to_string(r.seed) +
                     ": " + bench::outcomeName(r.outcome);
  if (r.outcome == bench::Outcome::Verified) {
    text += fmt::format(" (t1 {:.2f} s, T {:.2f} -> {:.2f} s, margin {:.3g} N)", r.time,
                        r.kinodynamic_duration, r.refined_duration, r.min_margin_refined);
  } else if (r.outcome == bench::Outcome::NotRefined) {  // plan --no-refine: nothing failed
    text += fmt::format(" (t1 {:.2f} s, T {:.2f} s, margin {:.3g} N)", r.time,
                        r.kinodynamic_duration, r.min_margin_kinodynamic);
  } else if (!r.message.empty() && r.message != bench::outcomeName(r.outcome)) {
    text += " -- " + r.message;
  }
  return text;
}

void printSummary(const bench::BenchmarkResult& result, double elapsed, bool json);

int runBench(const BenchArguments& a) {
  bench::BenchmarkOptions options;
  options.maps = a.maps;
  options.planners = split(a.planners, ',');
  options.runs = a.runs;
  options.time_limit = a.time_limit;
  options.jobs = a.jobs;
  options.shard = bench::parseShard(a.shard);
  options.out = a.out;
  options.watchdog = a.watchdog;
  options.plan_arguments = words(a.plan_args);
  std::ostringstream command;
  command << "--planners " << a.planners << " --runs " << a.runs << " --time-limit " << a.time_limit
          << " --jobs " << a.jobs << " --shard " << a.shard << " --out " << a.out;
  if (a.watchdog > 0) command << " --watchdog " << a.watchdog;
  if (!a.plan_args.empty()) command << " --plan-args '" << a.plan_args << "'";
  options.command_line = bench::commandLineForLog(a.maps, command.str());
  bench::validate(options);

  // Progress lines name a map by its file's stem.
  std::vector<std::string> names;
  for (const auto& m : a.maps) names.push_back(std::filesystem::path(m).stem().string());
  const bool tty = ::isatty(2) == 1;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const auto result = bench::runBenchmark(
      options, selfExecutable(),
      [&](const bench::RunRecord& r, std::size_t done, std::size_t total) {
        const std::string bar = bench::progressText(done, total, elapsed());
        if (tty) {
          // Failures stay on screen above the bar; successes only move the bar.
          if (r.outcome != bench::Outcome::Verified && r.outcome != bench::Outcome::NotRefined)
            std::cerr << "\r\033[K" << describe(r, names) << "\n";
          std::cerr << "\r\033[K" << bar << std::flush;
        } else {
          std::cerr << bar << "  " << describe(r, names) << "\n";
        }
      });
  if (tty) std::cerr << "\n";

  printSummary(result, elapsed(), a.json);
  return kOk;
}

int mergeBench(const BenchArguments& a) {
  const auto start = std::chrono::steady_clock::now();
  const auto result = bench::mergeLogs(a.maps, a.out);
  printSummary(result,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
               a.json);
  return kOk;
}

// Beyond this many maps the per-map tables are left to the logs: the family table is the view.
constexpr std::size_t kMaxMapTables = 12;

void printSummary(const bench::BenchmarkResult& result, double elapsed, bool json) {
  const auto families = bench::summarizeFamilies(result.experiments);
  if (json) {
    std::cout << bench::benchmarkJson(result, families).dump(2) << "\n";
  } else {
    if (result.experiments.size() <= kMaxMapTables)
      for (const auto& [e, header] : result.experiments)
        std::cout << bench::markdownTable(e, header.time_limit) << "\n";
    else
      std::cout << result.experiments.size()
                << " maps: their tables are in the logs' SQLite database; per family:\n\n";
    std::cout << "### Per map family\n\n" << bench::familyTable(families) << "\n";
    std::cout << "solved: exact planner solution within the time limit; verified: refined "
                 "trajectory passed dense verification; t1: time to first solution (runs without "
                 "one count as > time limit); t verified: the run's wall time to its verified "
                 "trajectory (infinite for runs that did not end verified); T / best: refined "
                 "duration over the shortest verified one on its "
                 "map; margins: min over runs of min_t,i N_i - eps.\n";
  }
  std::cerr << result.runs << " runs (" << result.failed << " not verified) in "
            << bench::formatDuration(elapsed) << "; wrote";
  for (const auto& f : result.files) std::cerr << " " << f;
  std::cerr << "\n";
}

}  // namespace

void addBenchCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<BenchArguments>();
  CLI::App* sub = app.add_subcommand(
      "bench",
      "Benchmark planners over maps: every planner on every map with seeds 1..N, each run "
      "followed by the refinement, into OMPL benchmark logs (ompl_benchmark_statistics)");
  sub->add_option("maps", a->maps, "Map files (or shipped map names); with --merge, logs")
      ->required();
  sub->add_option("--planners", a->planners, "Comma-separated planners")->capture_default_str();
  sub->add_option("--runs", a->runs, "Runs per planner and map (seeds 1..N)")
      ->capture_default_str();
  sub->add_option("--time-limit", a->time_limit, "Planner time limit per run [s]")
      ->capture_default_str();
  sub->add_option("--jobs", a->jobs, "Runs in parallel")->capture_default_str();
  sub->add_option("--shard", a->shard,
                  "Run only the I-th of N disjoint slices of the (map, planner, seed) runs")
      ->capture_default_str();
  sub->add_option("--out", a->out,
                  "Log file; with several maps one per map, the map name before the extension "
                  "(results.log -> results.<map>.log); boxplots in <stem>.<map>.svg")
      ->capture_default_str();
  sub->add_option("--watchdog", a->watchdog,
                  "Wall-clock limit per run [s] after which it is killed and logged as a "
                  "timeout (0: time limit + 270 s)")
      ->capture_default_str();
  sub->add_option("--plan-args", a->plan_args,
                  "Extra arguments for every `omniplan plan` run, e.g. \"--nodes 50\"");
  sub->add_flag("--merge", a->merge,
                "Merge logs instead of running: the positional arguments are bench logs (shards, "
                "or shards concatenated); writes one log per map with all their runs, the "
                "boxplots and the tables");
  sub->add_flag("--json", a->json,
                "print one JSON object instead of the tables: per family and planner, and per "
                "map (docs/bench.md §1)");
  sub->callback([&run, a] { run = [a] { return a->merge ? mergeBench(*a) : runBench(*a); }; });
}

}  // namespace omniplan::cli
