// The command-line options that library options stand for (InputField in
// dynamics/include/omniplan/dynamics/error.hpp): the only place that pairs the two names.
#include <map>
#include <string>

#include "commands.hpp"

namespace omniplan::cli {
namespace {

// A library option's name → the command-line option that sets it (the same in every
// subcommand that has it). Names missing here have no option and print as they are.
const std::map<std::string, std::string>& cliOptionNames() {
  static const std::map<std::string, std::string> names = {
      {"check_step", "--check-step"},
      {"clearance", "--clearance"},
      {"closed_loop_rounds", "--closed-loop-rounds"},
      {"coarse_intervals", "--coarse-nodes"},
      {"condition", "--condition"},
      {"count", "--count"},
      {"csv_file", "--out"},
      {"geometric_routes", "--geometric-routes"},
      {"goal", "--goal"},
      {"improvement_iterations", "--improvement-iterations"},
      {"initial_error", "--initial-error"},
      {"intervals", "--nodes"},
      {"family", "FAMILY"},
      {"format", "--format"},
      {"friction", "--friction"},
      {"jobs", "--jobs"},
      {"max_attempts", "--max-attempts"},
      {"json_file", "--out"},
      {"out", "--out"},
      {"param", "--param"},
      {"planner", "--planner"},
      {"planners", "--planners"},
      {"plot_file", "--plot"},
      {"radius", "--radius"},
      {"rate", "--rate"},
      {"reaction_margin", "--margin"},
      {"refine_time_limit", "--refine-time-limit"},
      {"report_file", "--report"},
      {"routes", "--routes"},
      {"runs", "--runs"},
      {"screen_intervals", "--screen-nodes"},
      {"screen_margin", "--screen-margin"},
      {"searches_with_geometric", "--geometric-searches"},
      {"shard", "--shard"},
      {"start", "--start"},
      {"time_limit", "--time-limit"},
      {"tracking_tolerance", "--tracking-tolerance"},
      {"trajectory_file", "--out"},
      {"uncertainty", "--uncertainty"},
      {"vehicle", "--vehicle"},
      {"velocity", "--v"},
      {"verification.state_deviation_tolerance", "--deviation-tolerance"},
      {"voltage", "--voltage"},
      {"watchdog", "--watchdog"},
  };
  return names;
}

}  // namespace

std::string cliOptionName(const std::string& field) {
  if (field.rfind("--", 0) == 0) return field;  // the CLI's own name already
  const auto& names = cliOptionNames();
  if (const auto whole = names.find(field); whole != names.end()) return whole->second;
  // A path into the option's value ("uncertainty.mass"): the option renamed, the path kept.
  const std::size_t end = field.find_first_of(".[");
  if (end != std::string::npos)
    if (const auto option = names.find(field.substr(0, end)); option != names.end())
      return option->second + field.substr(end);
  return field;
}

std::string messageOf(const InputError& e) {
  if (e.kind() != InputError::Kind::kOption) return e.what();
  const std::string field = cliOptionName(e.field());
  return printable(field.empty() ? e.reason() : field + ": " + e.reason());
}

}  // namespace omniplan::cli
