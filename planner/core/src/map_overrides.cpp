#include "omniplan/core/map_overrides.hpp"

#include <filesystem>

#include "omniplan/core/map_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"

namespace omniplan {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A bare grid's map: the shipped maps' limits and vehicle; start and goal come from overrides.
json bareGridJson(const std::string& yaml_file, const MapOverrides& o) {
  if (!o.start) throw InputError::option("start", "a bare occupancy grid needs a start pose");
  if (!o.goal) throw InputError::option("goal", "a bare occupancy grid needs a goal pose");
  return {{"name", fs::path(yaml_file).stem().string()},
          {"description", "occupancy grid " + yaml_file},
          {"vehicle", (fs::path(defaultMapDir()) / "vehicles" / "paper_symmetric.json").string()},
          {"occupancy_grid", fs::absolute(yaml_file).lexically_normal().string()},
          {"obstacles", json::array()},
          {"limits", {{"voltage", 40.0}, {"reaction_margin", 1.0}, {"friction", nullptr}}}};
}

json pose(const Eigen::Vector3d& p) {
  return {{"x", p(0)}, {"y", p(1)}, {"theta", p(2)}};
}

// The option that set a field, or the field itself: a start in a wall is the --start's fault.
InputField blame(const InputError& e, const MapOverrides& o) {
  const std::string& f = e.field();
  const auto under = [&f](const std::string& key) {
    return f == key || f.rfind(key + ".", 0) == 0 || f.rfind(key + "[", 0) == 0;
  };
  if (o.start && under("map.start")) return InputField::option("start");
  if (o.goal && under("map.goal")) return InputField::option("goal");
  if (!o.vehicle_file.empty() && under("map.vehicle")) return InputField::option("vehicle");
  if (o.voltage && f == "map.limits.voltage") return InputField::option("voltage");
  if (o.reaction_margin && f == "map.limits.reaction_margin")
    return InputField::option("reaction_margin");
  return e.field();
}

}  // namespace

bool isGridFile(const std::string& file) {
  const std::string ext = fs::path(file).extension().string();
  return ext == ".yaml" || ext == ".yml";
}

Map loadMapWith(const std::string& file, const MapOverrides& o) {
  if (o.empty() && !isGridFile(file)) return loadMap(file);
  json j = isGridFile(file) ? bareGridJson(file, o) : json_fields::readFile(file, "map");
  if (!j.is_object()) return loadMap(file);  // its own error
  if (o.start) j["start"] = pose(*o.start);
  if (o.goal) {
    json goal = pose(*o.goal);
    if (j.contains("goal") && j["goal"].is_object())  // keep the map's tolerances and rules
      for (const auto& [key, value] : j["goal"].items())
        if (key != "x" && key != "y" && key != "theta") goal[key] = value;
    j["goal"] = goal;
  }
  if (!o.vehicle_file.empty())
    j["vehicle"] = fs::absolute(o.vehicle_file).lexically_normal().string();
  if (o.voltage) j["limits"]["voltage"] = *o.voltage;
  if (o.reaction_margin) j["limits"]["reaction_margin"] = *o.reaction_margin;
  try {
    Map map = mapFromJson(j, fs::path(file).parent_path().string());
    map.source = file;
    return map;
  } catch (const InputError& e) {
    const InputField field = blame(e, o);
    if (field.name() == e.field()) throw;
    throw InputError(field, e.reason());
  }
}

}  // namespace omniplan
