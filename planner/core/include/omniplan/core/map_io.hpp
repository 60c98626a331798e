#pragma once
// Map files (JSON, SI units, radians): docs/formats.md §2, schema maps/schema/map.schema.json.
// Every error is one InputError line naming the field, e.g.
// "map.obstacles[2].type: unknown obstacle type 'triangle' (circle, box, polygon)".
#include <nlohmann/json.hpp>
#include <string>

#include "omniplan/constraints/clearance.hpp"
// The start-state check's LP (bestWorstMarginInVoltageBox) is VoltagePolytope's.
#include "omniplan/constraints/voltage_polytope.hpp"
#include "omniplan/core/map.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan {

// Reads, parses and validates a map file; a vehicle given as a path is resolved relative to
// the map file's folder.
Map loadMap(const std::string& file);
// Validates a parsed map; `base_dir` resolves a relative vehicle path.
Map mapFromJson(const nlohmann::json& j, const std::string& base_dir);
// The map with its vehicle inline (obstacles listed circles, boxes, then polygons).
nlohmann::json mapToJson(const Map& map);

// The map with another uncertainty block (`plan --uncertainty`), checked against its vehicle and
// limits as the loader checks the map's own; InputError under `field_path`.
Map withUncertainty(const Map& map, const ParameterUncertainty& uncertainty,
                    const InputField& field_path);

// The footprint clearance of the map: its obstacles and bounds, the vehicle's footprint radius.
ClearanceCondition clearanceCondition(const Map& map);

// A map argument as a user gives it: an existing file, or the name of a shipped map
// ("slalom" → <maps dir>/slalom.json). Throws InputError("map", ...) when neither exists.
std::string resolveMapFile(const std::string& file_or_name);
// Folder of the shipped maps: OMNIPLAN_MAP_DIR when set, else the folder a host program set with
// setDefaultMapDir, else share/omniplan/maps beside the running program's bin folder (installed,
// or the build tree's copy).
std::string defaultMapDir();
// For a host whose executable is not omniplan's (python3): where its shipped maps are. Call it
// before any other thread reads defaultMapDir(); an empty string restores the default.
void setDefaultMapDir(std::string dir);

}  // namespace omniplan
