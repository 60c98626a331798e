// Generated benchmark maps (map_generator.hpp): the seeds, the solvability check, the files.
#include "omniplan/bench/map_generator.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "map_families.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"
#include "omniplan/planner/geometric_routes.hpp"
#include "temporary_folder.hpp"

namespace omniplan::bench {
namespace fs = std::filesystem;
namespace {

// SplitMix64's finaliser: nearby (seed, map, attempt) triples give unrelated streams.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t candidateSeed(std::uint64_t set_seed, int map, int attempt) {
  return mix(mix(mix(set_seed) ^ static_cast<std::uint64_t>(map)) ^
             static_cast<std::uint64_t>(attempt));
}

void validate(const GeneratorOptions& o) {
  if (o.count < 1 || o.count > 100000)
    throw InputError::option("count", fmt::format("must be in [1, 100000], got {}", o.count));
  if (o.out.empty()) throw InputError::option("out", "must name a folder");
  if (!(o.clearance >= 0 && o.clearance <= 1))
    throw InputError::option("clearance", fmt::format("must be in [0, 1] m, got {}", o.clearance));
  if (!(o.check_step >= 0.01 && o.check_step <= 0.5))
    throw InputError::option("check_step",
                             fmt::format("must be in [0.01, 0.5] m, got {}", o.check_step));
  if (o.max_attempts < 1 || o.max_attempts > 100000)
    throw InputError::option("max_attempts",
                             fmt::format("must be in [1, 100000], got {}", o.max_attempts));
  std::error_code error;
  if (fs::exists(o.out, error) && !fs::is_directory(o.out, error))
    throw InputError::option("out", "'" + o.out + "' exists and is not a folder");
}

void writeFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

Candidate drawCandidate(MapFamily family, Random& random, const std::string& name,
                        double footprint_radius) {
  switch (family) {
    case MapFamily::Cylinders:
      return cylinderField(random, name, footprint_radius);
    case MapFamily::Boxes:
      return boxField(random, name, footprint_radius);
    case MapFamily::Rooms:
      return roomGrid(random, name);
  }
  throw std::logic_error("unknown map family");
}

// Map `index`'s first solvable candidate, its files written into `folder`.
GeneratedMap generateOne(const GeneratorOptions& o, const nlohmann::json& vehicle,
                         double footprint_radius, int index, const fs::path& folder) {
  const int digits = std::max(3, static_cast<int>(std::to_string(o.count).size()));
  GeneratedMap generated;
  generated.name = fmt::format("{}_{:0{}}", mapFamilyName(o.family), index, digits);
  for (int attempt = 1; attempt <= o.max_attempts; ++attempt) {
    generated.seed = candidateSeed(o.seed, index, attempt);
    generated.attempts = attempt;
    Random random(generated.seed);
    Candidate candidate = drawCandidate(o.family, random, generated.name, footprint_radius);
    candidate.map["vehicle"] = vehicle;
    for (const auto& [file, bytes] : candidate.files) writeFile(folder / file, bytes);
    std::vector<Eigen::Vector2d> path;
    Map map;
    try {  // a start or goal in an obstacle is one more unsolvable candidate
      map = mapFromJson(candidate.map, folder.string());
      path = footprintLatticePath(map, o.clearance, o.check_step);
    } catch (const InputError&) {
      path.clear();
    }
    if (path.size() < 2) {
      for (const auto& entry : candidate.files) fs::remove(folder / entry.first);
      continue;
    }
    for (std::size_t k = 1; k < path.size(); ++k)
      generated.path_length += (path[k] - path[k - 1]).norm();
    generated.straight_distance = std::hypot(map.goal.x - map.start.x, map.goal.y - map.start.y);
    generated.obstacles = candidate.obstacles;
    generated.description = candidate.map["description"].get<std::string>();
    generated.files = {generated.name + ".json"};
    for (const auto& entry : candidate.files) generated.files.push_back(entry.first);
    writeFile(folder / generated.files.front(), candidate.map.dump(2) + "\n");
    return generated;
  }
  throw InputError::option(
      "count", fmt::format("map {} ({}): no candidate of {} was solvable for the footprint", index,
                           generated.name, o.max_attempts));
}

}  // namespace

const std::vector<std::string>& mapFamilyNames() {
  static const std::vector<std::string> names = {"cylinders", "boxes", "rooms"};
  return names;
}

MapFamily parseMapFamily(const std::string& name) {
  const auto& names = mapFamilyNames();
  const auto at = std::find(names.begin(), names.end(), name);
  if (at == names.end())
    throw InputError::option("family",
                             "unknown family '" + printable(name) + "' (cylinders, boxes, rooms)");
  return static_cast<MapFamily>(at - names.begin());
}

std::string mapFamilyName(MapFamily family) {
  return mapFamilyNames().at(static_cast<std::size_t>(family));
}

std::string mapFamilyOf(const std::string& map_name) {
  const auto underscore = map_name.find_last_of('_');
  if (underscore == std::string::npos || underscore == 0 || underscore + 1 == map_name.size())
    return map_name;
  const bool digits = std::all_of(map_name.begin() + static_cast<long>(underscore) + 1,
                                  map_name.end(), [](char c) { return c >= '0' && c <= '9'; });
  return digits ? map_name.substr(0, underscore) : map_name;
}

std::vector<GeneratedMap> generateMaps(
    const GeneratorOptions& o,
    const std::function<void(const GeneratedMap&, std::size_t, std::size_t)>& on_map) {
  validate(o);
  const std::string vehicle_file =
      o.vehicle_file.empty() ? defaultMapDir() + "/vehicles/paper_symmetric.json" : o.vehicle_file;
  const Vehicle vehicle = loadVehicle(vehicle_file);
  const nlohmann::json vehicle_json = vehicleParamsToJson(vehicle.givenParams());
  // Inside `out`, so that the final moves are renames on one file system.
  const TemporaryFolder staging(o.out, ".generate_");
  std::vector<GeneratedMap> maps;
  for (int k = 1; k <= o.count; ++k) {
    maps.push_back(
        generateOne(o, vehicle_json, vehicle.params().footprint_radius, k, staging.path()));
    if (on_map) on_map(maps.back(), maps.size(), static_cast<std::size_t>(o.count));
  }
  // Every map is solvable: only now do they replace what the folder held under their names.
  for (const GeneratedMap& m : maps)
    for (const std::string& file : m.files)
      fs::rename(staging.path() / file, fs::path(o.out) / file);
  return maps;
}

nlohmann::json generatedSetJson(const GeneratorOptions& o, const std::vector<GeneratedMap>& maps) {
  nlohmann::json list = nlohmann::json::array();
  for (const GeneratedMap& m : maps)
    list.push_back({{"name", m.name},
                    {"file", (fs::path(o.out) / m.files.front()).string()},
                    {"files", m.files},
                    {"seed", m.seed},
                    {"attempts", m.attempts},
                    {"obstacles", m.obstacles},
                    {"straight_distance", m.straight_distance},
                    {"path_length", m.path_length},
                    {"description", m.description}});
  return {{"family", mapFamilyName(o.family)},
          {"count", o.count},
          {"seed", o.seed},
          {"out", o.out},
          {"clearance", o.clearance},
          {"check_step", o.check_step},
          {"maps", list}};
}

}  // namespace omniplan::bench
