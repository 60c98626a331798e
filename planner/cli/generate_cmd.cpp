// omniplan generate: a benchmark set of N solvable maps of one family from a seed.
#include <unistd.h>

#include <fmt/core.h>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "omniplan/bench/bench.hpp"
#include "omniplan/bench/map_generator.hpp"

namespace omniplan::cli {
namespace {

struct GenerateArguments {
  std::string family;
  bench::GeneratorOptions options;
  bool json = false;
};

int runGenerate(GenerateArguments& a) {
  a.options.family = bench::parseMapFamily(a.family);
  const bool tty = ::isatty(2) == 1;
  const auto maps = bench::generateMaps(
      a.options, [&](const bench::GeneratedMap& m, std::size_t done, std::size_t total) {
        if (tty)
          std::cerr << "\r\033[K" << done << "/" << total << " " << m.name << std::flush;
        else if (done % 50 == 0 || done == total)
          std::cerr << "generated " << done << "/" << total << "\n";
      });
  if (tty) std::cerr << "\n";
  if (a.json) {
    std::cout << bench::generatedSetJson(a.options, maps).dump(2) << "\n";
    return kOk;
  }
  std::vector<double> attempts, obstacles, detour;
  for (const auto& m : maps) {
    attempts.push_back(m.attempts);
    obstacles.push_back(static_cast<double>(m.obstacles));
    detour.push_back(m.path_length / m.straight_distance);
  }
  std::cout << fmt::format(
      "{} {} maps (seed {}) in {}: {} {} median, lattice path / straight line {:.2f} median "
      "(max {:.2f}), {:.1f} candidates per map (unsolvable ones discarded)\n",
      maps.size(), a.family, a.options.seed, a.options.out, bench::median(obstacles),
      a.options.family == bench::MapFamily::Rooms ? "rooms" : "obstacles", bench::median(detour),
      bench::percentile(detour, 1.0), [&] {
        double sum = 0;
        for (double n : attempts) sum += n;
        return sum / static_cast<double>(attempts.size());
      }());
  for (const auto& m : maps) std::cout << "  " << m.files.front() << "  " << m.description << "\n";
  return kOk;
}

}  // namespace

void addGenerateCommand(CLI::App& app, Runner& run) {
  auto a = std::make_shared<GenerateArguments>();
  CLI::App* sub = app.add_subcommand(
      "generate",
      "Write a benchmark set: N maps of one family from a seed, each checked solvable for the "
      "vehicle's footprint by a lattice search (docs/bench.md §4)");
  sub->add_option("FAMILY", a->family,
                  "cylinders (a cellular automaton's cave of cylinders), boxes (boxes and "
                  "convex polygons) or rooms (rooms and corridors, an occupancy grid)")
      ->required();
  sub->add_option("--count", a->options.count, "Maps: <family>_001 ... <family>_N")
      ->check(wholeNumber(1, 100000))
      ->capture_default_str();
  sub->add_option("--seed", a->options.seed, "Seed of the set (map k depends on it and k only)")
      ->check(wholeNumber(0, UINT64_MAX))
      ->capture_default_str();
  sub->add_option("--out", a->options.out, "Folder to write the maps into (created)")
      ->capture_default_str();
  sub->add_option("--vehicle", a->options.vehicle_file,
                  "Vehicle file inlined into every map (default: the shipped paper_symmetric)");
  sub->add_option("--clearance", a->options.clearance,
                  "Footprint clearance [m] the checked passage keeps")
      ->capture_default_str();
  sub->add_option("--max-attempts", a->options.max_attempts, "Candidates per map before giving up")
      ->check(wholeNumber(1, 100000))
      ->capture_default_str();
  sub->add_flag("--json", a->json, "print one JSON object: the set's maps and their figures");
  sub->callback([a, &run] { run = [a] { return runGenerate(*a); }; });
}

}  // namespace omniplan::cli
