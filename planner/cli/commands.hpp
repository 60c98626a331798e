#pragma once
// One file per subcommand. Each add*Command registers its options on `app` and, when its
// subcommand is selected, `run` is what main calls. The CLI only parses and prints.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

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

// Fixed-point text of a number, as the subcommands print seconds, metres and newtons.
inline std::string fixed(double value, int digits = 2) {
  return fmt::format("{:.{}f}", value, digits);
}

void addVehicleCommand(CLI::App& app, Runner& run);
void addReactionsCommand(CLI::App& app, Runner& run);
void addSimulateCommand(CLI::App& app, Runner& run);
void addPlanCommand(CLI::App& app, Runner& run);
void addCircleCommand(CLI::App& app, Runner& run);
void addProfileCommand(CLI::App& app, Runner& run);
void addBenchCommand(CLI::App& app, Runner& run);
void addVerifyCommand(CLI::App& app, Runner& run);

}  // namespace omniplan::cli
