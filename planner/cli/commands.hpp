#pragma once
// One file per subcommand. Each add*Command registers its options on `app` and, when its
// subcommand is selected, `run` is what main calls. The CLI only parses and prints.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <string>

#include "omniplan/core/map_io.hpp"
#include "omniplan/core/map_overrides.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/types.hpp"

namespace omniplan::cli {

using Runner = std::function<int()>;

// Exit codes shared by every subcommand (the table in docs/formats.md §9.2).
enum ExitCode : int {
  kOk = 0,
  kInvalidInput = 1,        // an input file is invalid (or cannot be read)
  kUsage = 2,               // the command line is wrong, an option's value included
  kNoSolution = 3,          // the planner or profile found no answer
  kVerificationFailed = 4,  // an answer failed its verification; nothing was written
};

// An error naming an option (a library call's, or the command line's own) is a usage error; any
// other names a place in an input file.
inline int exitCodeOf(const InputError& e) {
  return e.kind() == InputError::Kind::kOption ? kUsage : kInvalidInput;
}

// The command-line option a library option's name stands for ("intervals" → "--nodes",
// "uncertainty.mass" → "--uncertainty.mass"); a name the CLI gave ("--radius") or one without
// an option as it is.
std::string cliOptionName(const std::string& field);
// The error's one line as the CLI prints it: an option under its command-line name.
std::string messageOf(const InputError& e);

// CLI11 check for a whole number in [min, max] written in decimal digits: "-1" and
// "18446744073709551616" are refused (exit 2) rather than wrapped into an unsigned option.
inline CLI::Validator wholeNumber(std::uint64_t min, std::uint64_t max) {
  return CLI::Validator(
      [min, max](std::string& text) {
        std::uint64_t value = 0;
        bool ok = !text.empty() && text.size() <= 20;
        for (char c : text) {
          if (!ok || c < '0' || c > '9') {
            ok = false;
            break;
          }
          const std::uint64_t digit = static_cast<std::uint64_t>(c - '0');
          ok = value <= (UINT64_MAX - digit) / 10;
          value = value * 10 + digit;
        }
        return ok && value >= min && value <= max
                   ? std::string()
                   : fmt::format("expected a whole number in [{}, {}], got '{}'", min, max,
                                 printable(text));
      },
      "N");
}

// CLI11 check for a number where inf means "no limit": only the literal "inf" may be infinite, so
// a number too large for a double (1e999) is refused (exit 2) as the JSON loaders refuse it,
// rather than read as no limit. Text that is no number is left to CLI11's own conversion error.
inline CLI::Validator finiteOrInf() {
  return CLI::Validator(
      [](std::string& text) {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        const bool number = !text.empty() && *end == '\0';
        return !number || !std::isinf(value) || text == "inf"
                   ? std::string()
                   : fmt::format("must be a finite number or inf (no limit), got '{}'",
                                 printable(text));
      },
      "");
}

// Parses "a,b,c" (three numbers of at most `limit` in size, spaces allowed); false if it is
// anything else.
inline bool parseVec3(const std::string& text, Vec3& out, double limit) {
  const char* p = text.c_str();
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(p, &end);
    if (end == p || errno == ERANGE || !(std::abs(x) <= limit)) return false;
    out(k) = x;
    p = end;
    while (*p == ' ') ++p;
    if (k < 2) {
      if (*p != ',') return false;
      ++p;
    }
  }
  return *p == '\0';
}

// CLI11 check of a vector option (reactions' and sweep's --v, --u): a bad one is a usage error
// (exit 2) raised while parsing. The ranges (docs/formats.md §9) keep N, F and f(v) finite:
// --v 1e308,… would print inf.
inline CLI::Validator threeNumbers(double limit, const char* unit) {
  return CLI::Validator(
      [limit, unit](std::string& text) {
        Vec3 ignored;
        return parseVec3(text, ignored, limit)
                   ? std::string()
                   : fmt::format(
                         "expected 3 comma-separated numbers in [-{0:g}, {0:g}] {1} (e.g. "
                         "0.3,-0.5,0.2), got '{2}'",
                         limit, unit, printable(text));
      },
      "X,Y,Z");
}

inline CLI::Validator finiteNonNegative() {
  return CLI::Validator(
      [](std::string& text) {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        return end != text.c_str() && *end == '\0' && std::isfinite(x) && x >= 0
                   ? std::string()
                   : "expected a finite number >= 0, got '" + text + "'";
      },
      "E>=0");
}

// plan's and verify's --feedback-weights: the LQR weights as a JSON object into `text`; `effect`
// ends the help with what they change there.
inline void addFeedbackWeightsOption(CLI::App* sub, std::string& text, const std::string& effect) {
  sub->add_option("--feedback-weights", text,
                  "LQR weights of the tracking gains as a JSON object like the trajectory file's "
                  "feedback.weights, e.g. '{\"position\": 0.002}'" +
                      effect + " (docs/feedback.md §1)");
}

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
void addExportCommand(CLI::App& app, Runner& run);
void addSweepCommand(CLI::App& app, Runner& run);
void addGenerateCommand(CLI::App& app, Runner& run);

// --start, --goal (text until parsed), --vehicle, --voltage and --margin (map_options.cpp).
struct MapOverrideArguments {
  std::string start, goal;  // "X,Y,THETA" over the map's ("": the map's)
  MapOverrides overrides;   // --vehicle, --voltage, --margin; start and goal from the above
};
void addMapOverrideOptions(CLI::App* sub, MapOverrideArguments& arguments);
// The map file or shipped map's name, with the overrides (the poses parsed here).
Map loadMapWith(const std::string& file, MapOverrideArguments& arguments);

}  // namespace omniplan::cli
