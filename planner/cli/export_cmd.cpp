// omniplan export TRAJ.json --rate HZ | --knots [--format csv|json] [--out FILE]: the
// trajectory's samples for a robot's log or a motor driver (docs/feedback.md §7).
#include <iostream>

#include "commands.hpp"
#include "omniplan/core/trajectory_export.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/file_io.hpp"

namespace omniplan::cli {
namespace {

struct ExportOptions {
  std::string file;
  double rate = 100;
  bool knots = false;
  std::string format = "csv";
  std::string out;  // "": standard output
};

int runExport(const ExportOptions& o) {
  const ExportFormat format = exportFormatFromName(o.format);
  checkOutputPath(o.out, "--out");
  const TrajectorySampler sampler(readTrajectoryFile(o.file));
  const std::vector<TrajectorySample> samples =
      o.knots ? sampler.samplesAtKnots() : sampler.samplesAtRate(o.rate);
  const std::string text = format == ExportFormat::Csv
                               ? samplesToCsv(samples)
                               : samplesToJsonText(sampler.trajectory(), samples);
  if (o.out.empty())
    std::cout << text;
  else
    writeFileAtomically(o.out, text, "--out");
  return kOk;
}

}  // namespace

void addExportCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand(
      "export", "Sample a trajectory file at a rate: pose, velocities, voltages, wheel rates, N_i");
  sub->add_option("TRAJ", opts->file, "trajectory file (omniplan plan's --out)")->required();
  auto* rate =
      sub->add_option("--rate", opts->rate, "samples per second [Hz]")->capture_default_str();
  sub->add_flag("--knots", opts->knots, "one sample at each knot of the file instead of a rate")
      ->excludes(rate);
  sub->add_option("--format", opts->format, "csv or json")
      ->capture_default_str()
      ->check(CLI::IsMember({"csv", "json"}));
  sub->add_option("--out", opts->out, "output file (default: standard output)");
  sub->callback([opts, &run] { run = [opts] { return runExport(*opts); }; });
}

}  // namespace omniplan::cli
