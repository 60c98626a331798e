#pragma once
// Generated benchmark maps (docs/bench.md §4): N maps of one family from a seed, each checked
// solvable for the vehicle's footprint by a lattice search before it is written. Map k depends
// only on (seed, k) and the options, never on N or on the machine: the random numbers are
// std::mt19937_64's (fully specified by the standard), mapped to numbers by our own code rather
// than by <random>'s distributions (whose output the standard leaves to the library).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace omniplan::bench {

enum class MapFamily {
  Cylinders,  // a cellular automaton's cave on a grid of small cylinders (BARN-like)
  Boxes,      // random boxes and convex polygons
  Rooms,      // rooms and corridors, as an occupancy grid (map_server YAML + PGM)
};
const std::vector<std::string>& mapFamilyNames();  // "cylinders", "boxes", "rooms"
// InputError::option("family", ...) for a name not in mapFamilyNames().
MapFamily parseMapFamily(const std::string& name);
std::string mapFamilyName(MapFamily family);

// The family a map belongs to, from its name: the name without a trailing "_<digits>"
// ("cylinders_017" → "cylinders"); a hand-made map ("corridor") is a family of its own.
std::string mapFamilyOf(const std::string& map_name);

struct GeneratorOptions {
  MapFamily family = MapFamily::Cylinders;
  int count = 10;                 // maps, named <family>_<k> for k = 1..count
  std::uint64_t seed = 1;         // of the whole set
  std::string out = "generated";  // folder (created)
  std::string vehicle_file;       // inlined into every map; empty: the shipped paper_symmetric
  double clearance = 0.05;        // m of footprint clearance the checked passage keeps
  double check_step = 0.05;       // m, the solvability check's lattice
  int max_attempts = 200;         // candidates per map before giving up
};

struct GeneratedMap {
  std::string name;                // "cylinders_007"
  std::vector<std::string> files;  // the map file first, then its grid's YAML and PGM
  std::uint64_t seed = 0;          // of the candidate that was kept
  int attempts = 0;                // candidates drawn (the unsolvable ones discarded)
  std::size_t obstacles = 0;       // circles, boxes and polygons; rooms: rooms
  double straight_distance = 0;    // m, start to goal
  double path_length = 0;          // m, of the check's lattice path
  std::string description;         // what the map file's "description" says
};

// Validates the options (InputError naming the option), then writes the maps: every file first
// into a hidden folder inside `out`, moved into `out` when all are done, so that a failure
// leaves no partial set. InputError("count", ...) when map k has no solvable candidate within
// max_attempts. `on_map(map, done, total)` reports progress on the calling thread.
std::vector<GeneratedMap> generateMaps(
    const GeneratorOptions& options,
    const std::function<void(const GeneratedMap&, std::size_t, std::size_t)>& on_map = {});

// The set as `omniplan generate --json` prints it.
nlohmann::json generatedSetJson(const GeneratorOptions& options,
                                const std::vector<GeneratedMap>& maps);

}  // namespace omniplan::bench
