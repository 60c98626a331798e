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
  addExportCommand(app, run);
  addSweepCommand(app, run);
  addGenerateCommand(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 echoes the arguments: escaped, so the message stays one valid UTF-8 line. Its
    // messages that do not start with the option ("--seed: …") get the field "command line".
    const std::string what = omniplan::printable(e.what());
    const std::size_t colon = what.find(": ");
    const bool named =
        colon != std::string::npos && colon > 0 && what.find_first_of(" ,", 0) > colon;
    std::cerr << "omniplan: " << (named ? "" : "command line: ") << what << " (see --help)\n";
    return kUsage;
  }
  try {
    return run ? run() : kUsage;
  } catch (const omniplan::InputError& e) {
    std::cerr << "omniplan: " << messageOf(e) << "\n";
    return exitCodeOf(e);
  } catch (const std::exception& e) {
    std::cerr << "omniplan: error: " << omniplan::printable(e.what()) << "\n";
    return kInvalidInput;
  }
}
