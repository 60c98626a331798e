// Subcommands still under construction. Each is removed from here when its own file lands.
#include <iostream>

#include "commands.hpp"

namespace omniplan::cli {
namespace {
void pending(CLI::App& app, Runner& run, const char* name, const char* what) {
  CLI::App* sub = app.add_subcommand(name, std::string(what) + " (not available yet)");
  sub->allow_extras();
  sub->callback([&run, name] {
    run = [name] {
      std::cerr << "omniplan " << name << ": not available in this build yet\n";
      return 1;
    };
  });
}
}  // namespace

void addPlanCommand(CLI::App& app, Runner& run) {
  pending(app, run, "plan", "Plan a time-optimal trajectory on a map");
}

}  // namespace omniplan::cli
