#pragma once
// The trajectory report (docs/planning.md §6): one self-contained SVG with the map (waypoints with
// their tolerances and passage times, keep-in regions), the path with the footprint drawn at
// intervals and coloured by reaction margin (and the heading a rule asks for, where one applies),
// and beside it N_i(t) with the ε line, U_i(t) with the limits, the friction needed against μ
// (when the map sets μ) and the speed and yaw rate with their caps, all from the dense replay of
// the controls; with a closed-loop report also the band
// of N_i(t) over its runs and the tracking error.
#include <limits>
#include <string>
#include <vector>

#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/core/trajectory.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/report/svg.hpp"

namespace omniplan {

// One row of the report's route table (plan's best of several routes, docs/planning.md §1.2).
struct ReportCandidate {
  int index = 0;
  unsigned long seed = 0;
  std::string signature;   // homotopy signature as printed (shortSignature, docs/planning.md §3.2)
  double search_time = 0;  // s, wall
  double kinodynamic_duration = std::numeric_limits<double>::quiet_NaN();  // s, when solved
  double refined_duration = std::numeric_limits<double>::quiet_NaN();      // s, when verified
  std::string outcome;                                                     // "verified", or why not
  bool chosen = false;
};

struct ReportOptions {
  int footprints = 32;                      // footprint disks drawn along the path
  double replay_resolution = 2e-3;          // s between replay samples drawn
  std::vector<ReportCandidate> candidates;  // the route table; none drawn when empty
  // When given: the min–max band of N_i(t) over its runs beside the nominal curves, and a plot
  // of the tracking error (docs/feedback.md §4).
  const ClosedLoopReport* closed_loop = nullptr;
};

std::string trajectoryReportSvg(const Map& map, const Trajectory& trajectory,
                                const VerificationReport& verification,
                                const ReportOptions& options = {});
// Atomic (temporary file + rename); InputError::option("report_file", ...) when it cannot be
// written.
void writeReport(const std::string& path, const Map& map, const Trajectory& trajectory,
                 const VerificationReport& verification, const ReportOptions& options = {});

// The map into a plot whose data ranges are the map's bounds (equal aspect): bounds, obstacles,
// start footprint and goal region. For every report that shows a map.
void drawMap(svg::Plot& plot, const Map& map);
// The "start", "goal" and waypoint ("W1", ...) labels, to be drawn after whatever is drawn over
// the map; the waypoints' with their passage times when given.
void drawMapLabels(svg::Plot& plot, const Map& map, const std::vector<double>& passage_times = {});
// A plot frame fitted to the map's bounds inside `area` (equal aspect, small margin).
svg::Plot mapPlot(svg::Document& doc, const svg::Rect& area, const Map& map);

}  // namespace omniplan
