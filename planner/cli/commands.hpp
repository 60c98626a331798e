#pragma once
// One file per subcommand. Each add*Command registers its options on `app` and, when its
// subcommand is selected, `run` is what main calls. The CLI only parses and prints.
#include <CLI/CLI.hpp>
#include <functional>

namespace omniplan::cli {

using Runner = std::function<int()>;

// Exit codes shared by every subcommand.
enum ExitCode : int {
  kOk = 0,
  kInvalidInput = 1,
  kUsage = 2,
  kNoSolution = 3,
  kVerificationFailed = 4,
};

void addVehicleCommand(CLI::App& app, Runner& run);
void addReactionsCommand(CLI::App& app, Runner& run);
void addSimulateCommand(CLI::App& app, Runner& run);
void addPlanCommand(CLI::App& app, Runner& run);
void addCircleCommand(CLI::App& app, Runner& run);
void addProfileCommand(CLI::App& app, Runner& run);
void addBenchCommand(CLI::App& app, Runner& run);

}  // namespace omniplan::cli
