// What a person reads from a benchmark: the progress line, the Markdown table, the boxplots.
#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "boxplot_panel.hpp"
#include "omniplan/bench/bench.hpp"

namespace omniplan::bench {

std::string tableCell(double value, double limit) {
  if (std::isnan(value)) return "–";
  if (std::isinf(value)) return std::isnan(limit) ? "∞" : "> " + fmt::format("{:.6g}", limit);
  return fmt::format("{:.3g}", value);
}

void drawPanel(svg::Document& doc, const Panel& panel, const std::vector<std::string>& planners,
               const svg::Rect& frame) {
  std::vector<double> all;
  for (const auto& v : panel.values) all.insert(all.end(), v.begin(), v.end());
  svg::Range y = svg::rangeOf(all);
  if (panel.from_zero) y = y.including(0);
  if (std::isfinite(panel.reference)) y = y.including(panel.reference);
  if (!(y.span() > 0)) y.hi = y.lo + 1;
  y.hi += 0.06 * y.span();
  svg::Plot plot(doc, frame, {0.5, static_cast<double>(planners.size()) + 0.5}, y);
  plot.axes("", panel.axis, panel.title, true, false);
  if (std::isfinite(panel.reference))
    plot.horizontal(panel.reference, svg::Style::line("#c0392b", 1).dashed(),
                    panel.reference_label);
  const svg::Style outline = svg::Style::line("#333", 1);
  svg::Style box_style = svg::Style::filled("#aed6f1", "#1f618d", 1);
  box_style.extra = "class=\"box\"";
  svg::TextStyle name_style, note_style, empty_style;
  name_style.anchor = note_style.anchor = empty_style.anchor = "middle";
  note_style.size = 10;
  note_style.fill = "#555";
  empty_style.fill = "#999";
  for (std::size_t p = 0; p < planners.size(); ++p) {
    const double x = static_cast<double>(p) + 1, half = 0.22;
    doc.text(plot.px(x), frame.bottom() + 16, planners[p], name_style);
    doc.text(plot.px(x), frame.bottom() + 30, panel.notes[p], note_style);
    const BoxStats box = boxStats(panel.values[p]);
    if (box.n == 0) {
      doc.text(plot.px(x), frame.y + frame.height / 2, "no data", empty_style);
      continue;
    }
    plot.line({x, x}, {box.whisker_low, box.q1}, outline);
    plot.line({x, x}, {box.q3, box.whisker_high}, outline);
    for (double w : {box.whisker_low, box.whisker_high})
      plot.line({x - half / 2, x + half / 2}, {w, w}, outline);
    plot.rect(x - half, box.q1, x + half, box.q3, box_style);
    plot.line({x - half, x + half}, {box.median, box.median}, svg::Style::line("#1f618d", 2.5));
    for (double o : box.outliers) plot.marker(x, o, 2.5, outline, svg::num(o, 3));
  }
}

// "<model name> x <count>\n<MemTotal>": what the figures depend on.
std::string machineInfo() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line, model;
  int count = 0;
  while (std::getline(cpu, line)) {
    if (line.rfind("processor", 0) == 0) ++count;
    if (model.empty() && line.rfind("model name", 0) == 0)
      model = line.substr(line.find(':') == std::string::npos ? 0 : line.find(':') + 2);
  }
  std::string info = (model.empty() ? "unknown CPU" : model) + " x " + std::to_string(count);
  std::ifstream mem("/proc/meminfo");
  while (std::getline(mem, line))
    if (line.rfind("MemTotal", 0) == 0) {
      std::istringstream words(line);
      std::string w, tidy;
      while (words >> w) tidy += (tidy.empty() ? "" : " ") + w;
      info += "\n" + tidy;
    }
  return info;
}

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
}

std::string progressText(std::size_t done, std::size_t total, double elapsed_seconds,
                         int bar_width) {
  const double fraction = total == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(total);
  const int filled = static_cast<int>(std::floor(fraction * bar_width));
  std::string bar = "[" + std::string(filled, '#') + std::string(bar_width - filled, '.') + "]";
  const double left =
      done == 0 ? kNaN
                : elapsed_seconds / static_cast<double>(done) * static_cast<double>(total - done);
  return bar + " " + std::to_string(done) + "/" + std::to_string(total) + "  elapsed " +
         formatDuration(elapsed_seconds) + "  left ~" + formatDuration(left);
}

std::string markdownTable(const Experiment& experiment, double time_limit) {
  std::ostringstream md;
  md << "### " << experiment.name;
  if (!experiment.map_file.empty()) md << " (" << experiment.map_file << ")";
  md << "\n\n";
  md << "| planner | runs | solved | verified | t₁ median [s] | t₁ p90 [s] | T kinodynamic "
        "median [s] | T refined median [s] | refinement median [s] | min margin kinodynamic "
        "[N] | min margin refined [N] |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& planner : experiment.planners) {
    const PlannerSummary s = summarizePlanner(planner, experiment.runs);
    md << "| " << planner << " | " << s.runs << " | " << s.solved << " | " << s.verified << " | "
       << tableCell(s.time_median, time_limit) << " | " << tableCell(s.time_p90, time_limit)
       << " | " << tableCell(s.kinodynamic_duration_median) << " | "
       << tableCell(s.refined_duration_median) << " | " << tableCell(s.refinement_time_median)
       << " | " << tableCell(s.min_margin_kinodynamic) << " | " << tableCell(s.min_margin_refined)
       << " |\n";
  }
  // What became of the runs that were not verified, so that no failure hides in a rate.
  std::string outcomes;
  for (const auto& planner : experiment.planners) {
    std::vector<std::size_t> count(outcomeNames().size(), 0);
    for (const auto& r : experiment.runs)
      if (r.planner == planner) ++count[static_cast<std::size_t>(r.outcome)];
    std::string parts;
    for (std::size_t o = 0; o < count.size(); ++o)
      if (count[o] > 0)
        parts += (parts.empty() ? "" : ", ") + std::to_string(count[o]) + " " + outcomeNames()[o];
    if (!parts.empty()) outcomes += (outcomes.empty() ? "" : "; ") + planner + ": " + parts;
  }
  if (!outcomes.empty()) md << "\nOutcomes: " << outcomes << ".\n";
  return md.str();
}

std::string boxplotSvg(const Experiment& experiment, double time_limit) {
  const auto& planners = experiment.planners;
  Panel time{"Time to first solution (solved runs)",
             "time to first solution [s]",
             {},
             {},
             time_limit,
             fmt::format("time limit {:.6g} s", time_limit)};
  Panel refined{"Refined duration (verified runs)", "refined duration [s]", {}, {}, kNaN, ""};
  for (const auto& planner : planners) {
    const PlannerSummary s = summarizePlanner(planner, experiment.runs);
    std::vector<double> t, d;
    for (const auto& r : experiment.runs) {
      if (r.planner != planner) continue;
      if (r.solved && !r.approximate && std::isfinite(r.kinodynamic_duration)) t.push_back(r.time);
      if (r.outcome == Outcome::Verified) d.push_back(r.refined_duration);
    }
    time.values.push_back(t);
    time.notes.push_back(std::to_string(s.solved) + "/" + std::to_string(s.runs) + " solved");
    refined.values.push_back(d);
    refined.notes.push_back(std::to_string(s.verified) + "/" + std::to_string(s.runs) +
                            " verified");
  }
  const double panel_width = std::max(380.0, 90.0 * static_cast<double>(planners.size()) + 110);
  svg::Document doc(2 * panel_width, 420);
  svg::TextStyle heading;
  heading.size = 15;
  heading.anchor = "middle";
  heading.bold = true;
  doc.text(panel_width, 22, "Benchmark: " + experiment.name, heading);
  drawPanel(doc, time, planners, {70, 70, panel_width - 90, 290});
  drawPanel(doc, refined, planners, {panel_width + 70, 70, panel_width - 90, 290});
  return doc.str();
}

}  // namespace omniplan::bench
