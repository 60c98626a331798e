#pragma once
// The candidate maps of each generated family (map_generator.hpp), before the solvability check.
// Private to the bench library.
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace omniplan::bench {

// Random numbers that are the same on every standard library: mt19937_64's output is fixed by
// the standard, and these mappings are ours.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }
  int integer(int lo, int hi) {  // lo..hi inclusive
    const auto span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<int>(engine_() % span);  // bias < 2^-50 for small spans
  }
  bool chance(double p) { return uniform(0, 1) < p; }

 private:
  std::mt19937_64 engine_;
};

struct Candidate {
  nlohmann::json map;  // the map file's content, vehicle still to be inlined
  std::vector<std::pair<std::string, std::string>> files;  // (file name, bytes) besides it
  std::size_t obstacles = 0;
};

// Rounded to the millimetre, as the map file will hold it (the check sees the written map).
double millimetres(double value);

// The start or goal block of a map file at (x, y), heading 0, at rest.
nlohmann::json startAt(double x, double y);
nlohmann::json goalAt(double x, double y);
// The limits every generated map shares (those of maps/cluttered.json).
nlohmann::json generatedLimits();

Candidate cylinderField(Random& random, const std::string& name, double footprint_radius);
Candidate boxField(Random& random, const std::string& name, double footprint_radius);
Candidate roomGrid(Random& random, const std::string& name);

}  // namespace omniplan::bench
