// Which runs a benchmark makes, how they are sharded, and the statistics over their records.
#include <algorithm>
#include <cmath>
#include <string>

#include "omniplan/bench/bench.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan::bench {

std::vector<RunSpec> enumerateRuns(std::size_t map_count, const std::vector<std::string>& planners,
                                   int runs) {
  std::vector<RunSpec> all;
  if (runs <= 0) return all;
  all.reserve(map_count * planners.size() * static_cast<std::size_t>(runs));
  for (std::size_t map = 0; map < map_count; ++map)
    for (const auto& planner : planners)
      for (int seed = 1; seed <= runs; ++seed)
        all.push_back({map, planner, static_cast<unsigned long>(seed)});
  return all;
}

Shard parseShard(const std::string& text) {
  const auto slash = text.find('/');
  auto whole = [](const std::string& s, int& value) {
    if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), ::isdigit)) return false;
    value = std::stoi(s);
    return true;
  };
  Shard shard;
  if (slash == std::string::npos || !whole(text.substr(0, slash), shard.index) ||
      !whole(text.substr(slash + 1), shard.count))
    throw InputError::option("shard", "expected I/N (e.g. 2/8), got '" + text + "'");
  if (shard.count < 1 || shard.index < 1 || shard.index > shard.count)
    throw InputError::option("shard", "need 1 <= I <= N, got '" + text + "'");
  return shard;
}

std::vector<RunSpec> shardRuns(const std::vector<RunSpec>& runs, const Shard& shard) {
  std::vector<RunSpec> slice;
  const auto n = static_cast<std::size_t>(shard.count);
  for (std::size_t p = static_cast<std::size_t>(shard.index - 1); p < runs.size(); p += n)
    slice.push_back(runs[p]);
  return slice;
}

double percentile(std::vector<double> values, double fraction) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double h = (static_cast<double>(values.size()) - 1) * std::clamp(fraction, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double w = h - static_cast<double>(lo);
  if (w == 0 || values[lo] == values[hi]) return values[lo];
  if (std::isinf(values[hi])) return values[hi];  // interpolating towards ∞ (censored runs)
  return values[lo] + w * (values[hi] - values[lo]);
}

double median(std::vector<double> values) {
  return percentile(std::move(values), 0.5);
}

BoxStats boxStats(std::vector<double> values) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  BoxStats box;
  box.n = values.size();
  if (values.empty()) return box;
  std::sort(values.begin(), values.end());
  box.q1 = percentile(values, 0.25);
  box.median = percentile(values, 0.5);
  box.q3 = percentile(values, 0.75);
  const double reach = 1.5 * (box.q3 - box.q1);  // Tukey's whiskers
  box.whisker_low = box.q1;
  box.whisker_high = box.q3;
  for (double v : values) {
    if (v < box.q1 - reach || v > box.q3 + reach) {
      box.outliers.push_back(v);
      continue;
    }
    box.whisker_low = std::min(box.whisker_low, v);
    box.whisker_high = std::max(box.whisker_high, v);
  }
  return box;
}

PlannerSummary summarizePlanner(const std::string& planner, const std::vector<RunRecord>& runs) {
  PlannerSummary s;
  s.planner = planner;
  std::vector<double> times, kinodynamic, refined, refinement_times, margins_k, margins_r;
  for (const auto& r : runs) {
    if (r.planner != planner) continue;
    ++s.runs;
    const bool exact = r.solved && !r.approximate && std::isfinite(r.kinodynamic_duration);
    // A run without an exact solution has an unknown time to solution beyond its limit: ∞.
    times.push_back(exact && std::isfinite(r.time) ? r.time : kInfinity);
    if (exact) {
      ++s.solved;
      kinodynamic.push_back(r.kinodynamic_duration);
      if (std::isfinite(r.min_margin_kinodynamic)) margins_k.push_back(r.min_margin_kinodynamic);
    }
    if (std::isfinite(r.refinement_time)) refinement_times.push_back(r.refinement_time);
    if (r.outcome == Outcome::Verified) {
      ++s.verified;
      refined.push_back(r.refined_duration);
      if (std::isfinite(r.min_margin_refined)) margins_r.push_back(r.min_margin_refined);
    }
  }
  s.time_median = median(times);
  s.time_p90 = percentile(times, 0.9);
  s.kinodynamic_duration_median = median(kinodynamic);
  s.refined_duration_median = median(refined);
  s.refinement_time_median = median(refinement_times);
  if (!margins_k.empty())
    s.min_margin_kinodynamic = *std::min_element(margins_k.begin(), margins_k.end());
  if (!margins_r.empty())
    s.min_margin_refined = *std::min_element(margins_r.begin(), margins_r.end());
  return s;
}

}  // namespace omniplan::bench
