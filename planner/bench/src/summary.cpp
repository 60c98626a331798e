// The benchmark per map family (summary.hpp): table, box plots, JSON.
#include "omniplan/bench/summary.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "boxplot_panel.hpp"
#include "omniplan/bench/map_generator.hpp"

namespace omniplan::bench {
namespace {

// Per map: the shortest refined duration of any verified run.
std::map<std::string, double> bestKnownDurations(const std::vector<LoggedExperiment>& experiments) {
  std::map<std::string, double> best;
  for (const auto& [e, header] : experiments)
    for (const RunRecord& r : e.runs)
      if (r.outcome == Outcome::Verified && std::isfinite(r.refined_duration)) {
        auto [at, inserted] = best.emplace(e.name, r.refined_duration);
        if (!inserted) at->second = std::min(at->second, r.refined_duration);
      }
  return best;
}

void finish(FamilySummary& s, const std::vector<double>& censored_times,
            const std::vector<double>& censored_verified) {
  s.success_rate =
      s.runs == 0 ? kNaN : static_cast<double>(s.verified) / static_cast<double>(s.runs);
  s.time_median = median(censored_times);
  s.time_p90 = percentile(censored_times, 0.9);
  s.verified_time_median = median(censored_verified);
  s.verified_time_p90 = percentile(censored_verified, 0.9);
  s.relative_duration_median = median(s.relative_durations);
  s.relative_duration_p90 = percentile(s.relative_durations, 0.9);
  s.relative_duration_max = percentile(s.relative_durations, 1.0);
}

nlohmann::json number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

}  // namespace

std::vector<FamilySummary> summarizeFamilies(const std::vector<LoggedExperiment>& experiments) {
  const auto best = bestKnownDurations(experiments);
  std::vector<FamilySummary> summaries;
  std::vector<std::vector<double>> times, verified_times;  // censored, beside each summary
  for (const auto& [e, header] : experiments) {
    const std::string family = mapFamilyOf(e.name);
    for (const std::string& planner : e.planners) {
      auto at = std::find_if(summaries.begin(), summaries.end(), [&](const FamilySummary& s) {
        return s.family == family && s.planner == planner;
      });
      if (at == summaries.end()) {
        summaries.push_back({});
        summaries.back().family = family;
        summaries.back().planner = planner;
        times.emplace_back();
        verified_times.emplace_back();
        at = summaries.end() - 1;
      }
      const auto k = static_cast<std::size_t>(at - summaries.begin());
      FamilySummary& s = *at;
      ++s.maps;
      s.time_limit = std::max(s.time_limit, header.time_limit);
      for (const RunRecord& r : e.runs) {
        if (r.planner != planner) continue;
        ++s.runs;
        const bool exact = r.solved && !r.approximate && std::isfinite(r.kinodynamic_duration);
        s.solved += exact ? 1 : 0;
        times[k].push_back(exact && std::isfinite(r.time) ? r.time : kInfinity);
        if (exact && std::isfinite(r.time)) s.times.push_back(r.time);
        const bool verified = r.outcome == Outcome::Verified;
        s.verified += verified ? 1 : 0;
        verified_times[k].push_back(verified && std::isfinite(r.wall_time) ? r.wall_time
                                                                           : kInfinity);
        if (!verified) continue;
        if (std::isfinite(r.wall_time)) s.verified_times.push_back(r.wall_time);
        if (std::isfinite(r.refined_duration))
          s.relative_durations.push_back(r.refined_duration / best.at(e.name));
      }
    }
  }
  for (std::size_t k = 0; k < summaries.size(); ++k)
    finish(summaries[k], times[k], verified_times[k]);
  return summaries;
}

std::string familyTable(const std::vector<FamilySummary>& summaries) {
  std::ostringstream md;
  md << "| family | planner | maps | runs | solved | verified | success | t₁ median [s] | t₁ p90 "
        "[s] | t verified median [s] | t verified p90 [s] | T / best median | T / best p90 | "
        "T / best max |\n";
  md << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const FamilySummary& s : summaries)
    md << "| " << s.family << " | " << s.planner << " | " << s.maps << " | " << s.runs << " | "
       << s.solved << " | " << s.verified << " | "
       << (std::isnan(s.success_rate) ? "–" : fmt::format("{:.1f} %", 100 * s.success_rate))
       << " | " << tableCell(s.time_median, s.time_limit) << " | "
       << tableCell(s.time_p90, s.time_limit) << " | " << tableCell(s.verified_time_median) << " | "
       << tableCell(s.verified_time_p90) << " | " << tableCell(s.relative_duration_median) << " | "
       << tableCell(s.relative_duration_p90) << " | " << tableCell(s.relative_duration_max)
       << " |\n";
  return md.str();
}

std::string familyBoxplotSvg(const std::vector<FamilySummary>& summaries) {
  std::vector<std::string> families;
  std::size_t most_planners = 1;
  for (const FamilySummary& s : summaries)
    if (std::find(families.begin(), families.end(), s.family) == families.end())
      families.push_back(s.family);
  for (const std::string& f : families)
    most_planners = std::max<std::size_t>(
        most_planners, std::count_if(summaries.begin(), summaries.end(),
                                     [&](const FamilySummary& s) { return s.family == f; }));
  const double panel_width = std::max(340.0, 90.0 * static_cast<double>(most_planners) + 110);
  const double row_height = 410;
  svg::Document doc(3 * panel_width, 40 + row_height * static_cast<double>(families.size()));
  svg::TextStyle heading;
  heading.size = 15;
  heading.anchor = "middle";
  heading.bold = true;
  for (std::size_t f = 0; f < families.size(); ++f) {
    std::vector<std::string> planners;
    Panel time{"Time to first solution (solved runs)", "time to first solution [s]", {}, {}, 0, ""};
    Panel verified{"Time to the verified refinement", "run's wall time [s]", {}, {}, kNaN, ""};
    Panel relative{"Refined duration / best known", "T / best on its map", {}, {}, 1, "best"};
    relative.from_zero = false;
    std::size_t maps = 0;
    for (const FamilySummary& s : summaries) {
      if (s.family != families[f]) continue;
      planners.push_back(s.planner);
      maps = std::max(maps, s.maps);
      time.reference = s.time_limit;
      time.reference_label = fmt::format("time limit {:.6g} s", s.time_limit);
      time.values.push_back(s.times);
      time.notes.push_back(fmt::format("{}/{} solved", s.solved, s.runs));
      verified.values.push_back(s.verified_times);
      verified.notes.push_back(fmt::format("{}/{} verified", s.verified, s.runs));
      relative.values.push_back(s.relative_durations);
      const std::size_t n = s.relative_durations.size();
      relative.notes.push_back(fmt::format("{} run{}", n, n == 1 ? "" : "s"));
    }
    const double top = 40 + row_height * static_cast<double>(f);
    doc.text(1.5 * panel_width, top + 8,
             fmt::format("{}: {} map{}", families[f], maps, maps == 1 ? "" : "s"), heading);
    const double y = top + 62;
    drawPanel(doc, time, planners, {70, y, panel_width - 90, 290});
    drawPanel(doc, verified, planners, {panel_width + 70, y, panel_width - 90, 290});
    drawPanel(doc, relative, planners, {2 * panel_width + 70, y, panel_width - 90, 290});
  }
  return doc.str();
}

std::string summarySvgFileFor(const std::string& out) {
  const std::filesystem::path p(out);
  return (p.parent_path() / (p.stem().string() + ".summary.svg")).string();
}

nlohmann::json benchmarkJson(const BenchmarkResult& result,
                             const std::vector<FamilySummary>& summaries) {
  nlohmann::json families = nlohmann::json::array(), maps = nlohmann::json::array();
  for (const FamilySummary& s : summaries)
    families.push_back({{"family", s.family},
                        {"planner", s.planner},
                        {"maps", s.maps},
                        {"runs", s.runs},
                        {"solved", s.solved},
                        {"verified", s.verified},
                        {"success_rate", number(s.success_rate)},
                        {"time_limit", s.time_limit},
                        {"time_median", number(s.time_median)},
                        {"time_p90", number(s.time_p90)},
                        {"verified_time_median", number(s.verified_time_median)},
                        {"verified_time_p90", number(s.verified_time_p90)},
                        {"relative_duration_median", number(s.relative_duration_median)},
                        {"relative_duration_p90", number(s.relative_duration_p90)},
                        {"relative_duration_max", number(s.relative_duration_max)}});
  for (const auto& [e, header] : result.experiments) {
    nlohmann::json planners = nlohmann::json::array();
    for (const std::string& planner : e.planners) {
      const PlannerSummary p = summarizePlanner(planner, e.runs);
      planners.push_back({{"planner", p.planner},
                          {"runs", p.runs},
                          {"solved", p.solved},
                          {"verified", p.verified},
                          {"time_median", number(p.time_median)},
                          {"time_p90", number(p.time_p90)},
                          {"kinodynamic_duration_median", number(p.kinodynamic_duration_median)},
                          {"refined_duration_median", number(p.refined_duration_median)},
                          {"refinement_time_median", number(p.refinement_time_median)},
                          {"min_margin_kinodynamic", number(p.min_margin_kinodynamic)},
                          {"min_margin_refined", number(p.min_margin_refined)}});
    }
    maps.push_back({{"name", e.name},
                    {"map_file", e.map_file},
                    {"family", mapFamilyOf(e.name)},
                    {"time_limit", header.time_limit},
                    {"planners", planners}});
  }
  return {{"runs", result.runs},
          {"failed", result.failed},
          {"files", result.files},
          {"families", families},
          {"maps", maps}};
}

}  // namespace omniplan::bench
