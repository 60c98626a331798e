#pragma once
// Shared timing for the benchmark programs in benchmarks/: every figure is a median over
// repetitions, each repetition timing a batch of calls so that nanosecond-scale work is resolved.
//
//   using namespace omniplan::timing;
//   Summary s = measurePerCall([&] { doNotOptimize(vehicle.reactions(v, U)); });
//   printFigure("reactions with Jacobians", s.median * 1e9, "ns", s);
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace omniplan::timing {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Keeps the compiler from discarding a computed value (the idiom of Google Benchmark).
template <class T>
inline void doNotOptimize(const T& value) {
  asm volatile("" : : "r,m"(value) : "memory");
}

inline double median(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("median of no values");
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct Summary {
  double median = 0;  // s per call
  double min = 0;     // s per call
  double max = 0;     // s per call
  int repetitions = 0;
  long calls_per_repetition = 0;
};

inline Summary summarize(const std::vector<double>& seconds_per_call, long calls) {
  Summary s;
  s.median = median(seconds_per_call);
  s.min = *std::min_element(seconds_per_call.begin(), seconds_per_call.end());
  s.max = *std::max_element(seconds_per_call.begin(), seconds_per_call.end());
  s.repetitions = static_cast<int>(seconds_per_call.size());
  s.calls_per_repetition = calls;
  return s;
}

// Times `body` (no arguments) per call: the batch size doubles until one batch takes at least
// `min_batch_seconds`, then `repetitions` batches are timed and the median is reported.
template <class Body>
Summary measurePerCall(Body&& body, int repetitions = 15, double min_batch_seconds = 0.01) {
  long calls = 1;
  for (;;) {
    const auto start = Clock::now();
    for (long i = 0; i < calls; ++i) body();
    if (secondsSince(start) >= min_batch_seconds || calls >= (1L << 30)) break;
    calls *= 2;
  }
  std::vector<double> per_call;
  per_call.reserve(repetitions);
  for (int r = 0; r < repetitions; ++r) {
    const auto start = Clock::now();
    for (long i = 0; i < calls; ++i) body();
    per_call.push_back(secondsSince(start) / static_cast<double>(calls));
  }
  return summarize(per_call, calls);
}

// Times `body` once per repetition (for work of milliseconds or more: a solve, a plan).
template <class Body>
Summary measureEach(Body&& body, int repetitions) {
  std::vector<double> seconds;
  seconds.reserve(repetitions);
  for (int r = 0; r < repetitions; ++r) {
    const auto start = Clock::now();
    body();
    seconds.push_back(secondsSince(start));
  }
  return summarize(seconds, 1);
}

// One line per figure, the same layout in every program:
//   <name>: <value> <unit>  (median of <R> x <calls>; min <..>, max <..>)
// `scale` converts seconds to `unit` (1e9 for ns, 1e3 for ms).
inline void printFigure(const std::string& name, const Summary& s, double scale,
                        const std::string& unit) {
  std::printf("%-48s %12.4g %-3s (median of %d x %ld; min %.4g, max %.4g)\n", (name + ":").c_str(),
              s.median * scale, unit.c_str(), s.repetitions, s.calls_per_repetition, s.min * scale,
              s.max * scale);
  std::fflush(stdout);
}

inline void printValue(const std::string& name, double value, const std::string& unit) {
  std::printf("%-48s %12.4g %s\n", (name + ":").c_str(), value, unit.c_str());
  std::fflush(stdout);
}

}  // namespace omniplan::timing
