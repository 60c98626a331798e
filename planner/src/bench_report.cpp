// What a person reads from a benchmark: the progress line, the Markdown table, the boxplots.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "omniplan/planner/bench.hpp"

namespace omniplan::bench {
namespace {

std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

// Three significant digits; "–" for no value, "> limit" for a censored percentile.
std::string cell(double value, double limit = kNaN) {
  if (std::isnan(value)) return "–";
  if (std::isinf(value)) return std::isnan(limit) ? "∞" : "> " + format("%g", limit);
  return format("%.3g", value);
}

std::string escapeXml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A tick step of 1, 2 or 5 × 10^k giving about `count` intervals over [0, top].
double niceStep(double top, int count) {
  const double raw = top / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * magnitude >= raw) return m * magnitude;
  return 10 * magnitude;
}

struct Panel {
  std::string title;                        // "time to first solution [s]"
  std::vector<std::vector<double>> values;  // per planner
  std::vector<std::string> notes;           // per planner, under the label ("7/10 solved")
  double reference = kNaN;                  // a dashed horizontal line (the time limit)
  std::string reference_label;
};

void drawPanel(std::ostringstream& svg, const Panel& panel,
               const std::vector<std::string>& planners, double x0, double y0, double width,
               double height) {
  const double left = x0 + 56, right = x0 + width - 12, top = y0 + 34, bottom = y0 + height - 48;
  double ymax = 0;
  for (const auto& v : panel.values)
    for (double x : v)
      if (std::isfinite(x)) ymax = std::max(ymax, x);
  if (std::isfinite(panel.reference)) ymax = std::max(ymax, panel.reference);
  if (ymax <= 0) ymax = 1;
  const double step = niceStep(ymax * 1.05, 5);
  const double ytop = std::ceil(ymax * 1.05 / step) * step;
  auto Y = [&](double v) { return bottom - (bottom - top) * v / ytop; };

  svg << "<text x=\"" << (left + right) / 2 << "\" y=\"" << y0 + 20
      << "\" text-anchor=\"middle\" font-size=\"14\">" << escapeXml(panel.title) << "</text>\n";
  for (double t = 0; t <= ytop * (1 + 1e-9); t += step) {
    svg << "<line x1=\"" << left << "\" x2=\"" << right << "\" y1=\"" << Y(t) << "\" y2=\"" << Y(t)
        << "\" stroke=\"#e4e4e4\"/>\n";
    svg << "<text x=\"" << left - 6 << "\" y=\"" << Y(t) + 4
        << "\" text-anchor=\"end\" font-size=\"11\">" << format("%g", t) << "</text>\n";
  }
  svg << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << right - left << "\" height=\""
      << bottom - top << "\" fill=\"none\" stroke=\"#888\"/>\n";
  if (std::isfinite(panel.reference)) {
    svg << "<line x1=\"" << left << "\" x2=\"" << right << "\" y1=\"" << Y(panel.reference)
        << "\" y2=\"" << Y(panel.reference) << "\" stroke=\"#c0392b\" stroke-dasharray=\"5,4\"/>\n";
    svg << "<text x=\"" << right - 4 << "\" y=\"" << Y(panel.reference) - 4
        << "\" text-anchor=\"end\" font-size=\"10\" fill=\"#c0392b\">"
        << escapeXml(panel.reference_label) << "</text>\n";
  }
  const double slot = (right - left) / std::max<std::size_t>(1, planners.size());
  for (std::size_t p = 0; p < planners.size(); ++p) {
    const double cx = left + slot * (static_cast<double>(p) + 0.5), half = std::min(24.0, slot / 4);
    svg << "<text x=\"" << cx << "\" y=\"" << bottom + 16
        << "\" text-anchor=\"middle\" font-size=\"12\">" << escapeXml(planners[p]) << "</text>\n";
    svg << "<text x=\"" << cx << "\" y=\"" << bottom + 30
        << "\" text-anchor=\"middle\" font-size=\"10\" fill=\"#555\">" << escapeXml(panel.notes[p])
        << "</text>\n";
    const BoxStats box = boxStats(panel.values[p]);
    if (box.n == 0) {
      svg << "<text x=\"" << cx << "\" y=\"" << (top + bottom) / 2
          << "\" text-anchor=\"middle\" font-size=\"11\" fill=\"#999\">no data</text>\n";
      continue;
    }
    // whiskers, box (Q1..Q3), median, outliers
    svg << "<line x1=\"" << cx << "\" x2=\"" << cx << "\" y1=\"" << Y(box.whisker_low) << "\" y2=\""
        << Y(box.whisker_high) << "\" stroke=\"#333\"/>\n";
    for (double w : {box.whisker_low, box.whisker_high})
      svg << "<line x1=\"" << cx - half / 2 << "\" x2=\"" << cx + half / 2 << "\" y1=\"" << Y(w)
          << "\" y2=\"" << Y(w) << "\" stroke=\"#333\"/>\n";
    svg << "<rect class=\"box\" x=\"" << cx - half << "\" y=\"" << Y(box.q3) << "\" width=\""
        << 2 * half << "\" height=\"" << std::max(0.5, Y(box.q1) - Y(box.q3))
        << "\" fill=\"#aed6f1\" stroke=\"#1f618d\"/>\n";
    svg << "<line class=\"median\" x1=\"" << cx - half << "\" x2=\"" << cx + half << "\" y1=\""
        << Y(box.median) << "\" y2=\"" << Y(box.median)
        << "\" stroke=\"#1f618d\" stroke-width=\"2.5\"/>\n";
    for (double o : box.outliers)
      svg << "<circle cx=\"" << cx << "\" cy=\"" << Y(o)
          << "\" r=\"2.5\" fill=\"none\" stroke=\"#333\"/>\n";
  }
}

}  // namespace

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buffer[32];
  if (s < 60)
    std::snprintf(buffer, sizeof buffer, "%lds", s);
  else if (s < 3600)
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  return buffer;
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
       << cell(s.time_median, time_limit) << " | " << cell(s.time_p90, time_limit) << " | "
       << cell(s.kinodynamic_duration_median) << " | " << cell(s.refined_duration_median) << " | "
       << cell(s.refinement_time_median) << " | " << cell(s.min_margin_kinodynamic) << " | "
       << cell(s.min_margin_refined) << " |\n";
  }
  return md.str();
}

std::string boxplotSvg(const Experiment& experiment, double time_limit) {
  const auto& planners = experiment.planners;
  Panel time{"time to first solution [s]",
             {},
             {},
             time_limit,
             "time limit " + format("%g", time_limit) + " s"};
  Panel refined{"refined duration [s]", {}, {}, kNaN, ""};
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
  const double panel_width = std::max(360.0, 90.0 * static_cast<double>(planners.size()) + 80);
  const double width = 2 * panel_width, height = 360;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\""
      << height + 30 << "\" viewBox=\"0 0 " << width << " " << height + 30
      << "\" font-family=\"sans-serif\">\n";
  svg << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"" << width / 2 << "\" y=\"20\" text-anchor=\"middle\" font-size=\"16\">"
      << escapeXml("Benchmark: " + experiment.name) << "</text>\n";
  drawPanel(svg, time, planners, 0, 30, panel_width, height);
  drawPanel(svg, refined, planners, panel_width, 30, panel_width, height);
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace omniplan::bench
