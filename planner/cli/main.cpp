// omniplan: time-optimal, no-overturn trajectory planning for three-wheeled omnivehicles.
#include <iostream>

#include "commands.hpp"
#include "omniplan/core/version.hpp"
#include "omniplan/dynamics/error.hpp"

int main(int argc, char** argv) {
  using namespace omniplan::cli;
  CLI::App app{"omniplan: time-optimal trajectory planning for omnivehicles that never tip over"};
  app.set_version_flag("--version", omniplan::version());
  app.require_subcommand(1);
  Runner run;
  addVehicleCommand(app, run);
  addReactionsCommand(app, run);
  addSimulateCommand(app, run);
  addPlanCommand(app, run);
  addCircleCommand(app, run);
  addProfileCommand(app, run);
  addBenchCommand(app, run);
  addVerifyCommand(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "omniplan: " << e.what() << " (see --help)\n";
    return kUsage;
  }
  try {
    return run ? run() : kUsage;
  } catch (const omniplan::InputError& e) {
    std::cerr << "omniplan: " << e.what() << "\n";
    return kInvalidInput;
  } catch (const std::exception& e) {
    std::cerr << "omniplan: error: " << e.what() << "\n";
    return kInvalidInput;
  }
}
