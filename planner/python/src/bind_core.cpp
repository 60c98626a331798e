// The data the module passes around (docs/python.md §2): vehicles, maps, trajectories and profile
// paths, each read from a file or a dict exactly as the omniplan program reads its files.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <optional>
#include <string>

#include "convert.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/map_overrides.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/parameter_uncertainty.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"
#include "omniplan/profile/path_profile_io.hpp"

namespace omniplan::python {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Vehicle loadVehicleArgument(const py::object& source) {
  if (isDict(source)) return vehicleFromJson(fromPython(source, "vehicle"));
  return loadVehicle(pathString(source, "vehicle"));
}

// A copy with some parameters replaced, checked as a vehicle file is.
Vehicle perturbedVehicle(const Vehicle& vehicle, const py::kwargs& changes) {
  json j = vehicleParamsToJson(vehicle.params());
  for (const auto& [key, value] : changes) {
    const std::string name = key.cast<std::string>();
    j[name] = fromPython(value, "vehicle." + name);
  }
  return vehicleFromJson(j);
}

void bindVehicle(py::module_& m) {
  py::class_<VehicleParams>(m, "VehicleParams",
                            "A vehicle's parameters (docs/formats.md §1), read-only; SI units.")
      .def_readonly("name", &VehicleParams::name, "The vehicle's name.")
      .def_readonly("mass", &VehicleParams::mass, "m [kg]")
      .def_readonly("com_height", &VehicleParams::com_height, "h [m]")
      .def_readonly("com_offset", &VehicleParams::com_offset, "Δ_η [m], S along Qη")
      .def_readonly("com_offset_xi", &VehicleParams::com_offset_xi, "Δ_ξ [m], S along Qξ")
      .def_readonly("wheel_radius", &VehicleParams::wheel_radius, "R [m]")
      .def_readonly("yaw_inertia", &VehicleParams::yaw_inertia, "Λ² [m²]")
      .def_readonly("wheel_spin_inertia", &VehicleParams::wheel_spin_inertia, "λ²")
      .def_readonly("motor_c1", &VehicleParams::motor_c1, "c1, torque per volt")
      .def_readonly("motor_c2", &VehicleParams::motor_c2, "c2, back-EMF coefficient")
      .def_readonly("gravity", &VehicleParams::gravity, "g [m/s²]")
      .def_readonly("footprint_radius", &VehicleParams::footprint_radius, "[m]")
      .def_property_readonly(
          "wheels",
          [](const VehicleParams& p) { return toPython(vehicleParamsToJson(p)["wheels"]); },
          "The three wheels as dicts, as in the vehicle file.")
      .def(
          "to_dict", [](const VehicleParams& p) { return toPython(vehicleParamsToJson(p)); },
          "The parameters as a vehicle file's dict.")
      .def("__repr__", [](const VehicleParams& p) {
        return "<omniplan.VehicleParams " + p.name + ", mass " + std::to_string(p.mass) + " kg>";
      });

  py::class_<Vehicle>(m, "Vehicle",
                      "A validated vehicle with its derived matrices (load_vehicle makes one).")
      .def_property_readonly("params", &Vehicle::params, "The parameters (VehicleParams).")
      .def_property_readonly(
          "name", [](const Vehicle& v) { return v.params().name; }, "The vehicle's name.")
      .def_property_readonly("yaw_scale", &Vehicle::lambda, "Λ = sqrt(yaw_inertia) [m].")
      .def_property_readonly(
          "CN", [](const Vehicle& v) { return matrixToArray<3, 3>(v.CN()); },
          "C^N (3, 3): N = f(v) + C^N U, rows per wheel [N/V].")
      .def_property_readonly(
          "static_reactions",
          [](const Vehicle& v) { return toArray(Eigen::VectorXd(v.staticReactions())); },
          "D^N g (3,): the reactions at rest [N].")
      .def_property_readonly("static_margin", &Vehicle::staticMargin,
                             "min_i of the static reactions [N].")
      .def_property_readonly("support_determinant", &Vehicle::supportDeterminant, "det A [m²].")
      .def(
          "to_dict", [](const Vehicle& v) { return toPython(vehicleParamsToJson(v.params())); },
          "The vehicle as a vehicle file's dict (load_vehicle reads it back).")
      .def("perturbed", &perturbedVehicle,
           "A copy with parameters replaced by keyword (v.perturbed(mass=1.1 * v.params.mass)), "
           "checked as a vehicle file is.")
      .def("__repr__",
           [](const Vehicle& v) { return "<omniplan.Vehicle " + v.params().name + ">"; });

  m.def("load_vehicle", &loadVehicleArgument, py::arg("source"),
        "Reads a vehicle file (str or os.PathLike) or a vehicle file's dict (docs/formats.md "
        "§1) → Vehicle. InputError as the omniplan program reports a bad file.");
}

// load_map's overrides, as the program's --start, --goal, --vehicle, --voltage and --margin.
struct MapArguments {
  MapOverrides overrides;
  std::optional<Vehicle> vehicle;  // a Vehicle object instead of a file
};

MapArguments mapArguments(const py::object& start, const py::object& goal,
                          const py::object& vehicle, std::optional<double> voltage,
                          std::optional<double> margin) {
  MapArguments a;
  if (!start.is_none()) a.overrides.start = vectorArgument(start, 3, "start");
  if (!goal.is_none()) a.overrides.goal = vectorArgument(goal, 3, "goal");
  if (py::isinstance<Vehicle>(vehicle))
    a.vehicle = vehicle.cast<Vehicle>();
  else if (!vehicle.is_none())
    a.overrides.vehicle_file = pathString(vehicle, "vehicle");
  a.overrides.voltage = voltage;
  a.overrides.reaction_margin = margin;
  return a;
}

json pose(const Eigen::Vector3d& p) {
  return {{"x", p(0)}, {"y", p(1)}, {"theta", p(2)}};
}

// The overrides over a map's dict, as loadMapWith applies them over a file's.
void applyOverrides(json& j, const MapArguments& a) {
  const MapOverrides& o = a.overrides;
  if (o.start) j["start"] = pose(*o.start);
  if (o.goal) {
    json goal = pose(*o.goal);
    if (j.contains("goal") && j["goal"].is_object())
      for (const auto& [key, value] : j["goal"].items())
        if (key != "x" && key != "y" && key != "theta") goal[key] = value;
    j["goal"] = goal;
  }
  if (!o.vehicle_file.empty())
    j["vehicle"] = fs::absolute(o.vehicle_file).lexically_normal().string();
  if (a.vehicle) j["vehicle"] = vehicleParamsToJson(a.vehicle->params());
  if (o.voltage) j["limits"]["voltage"] = *o.voltage;
  if (o.reaction_margin) j["limits"]["reaction_margin"] = *o.reaction_margin;
}

Map loadMapArgument(const py::object& source, const py::object& start, const py::object& goal,
                    const py::object& vehicle, std::optional<double> voltage,
                    std::optional<double> margin) {
  const MapArguments a = mapArguments(start, goal, vehicle, voltage, margin);
  if (isDict(source)) {
    json j = fromPython(source, "map");
    if (j.is_object()) applyOverrides(j, a);
    return mapFromJson(j, "");
  }
  const std::string file = resolveMapFile(pathString(source, "map"));
  Map map = loadMapWith(file, a.overrides);  // exactly `omniplan plan FILE --start ...`
  if (!a.vehicle) return map;
  json j = mapToJson(map);
  j["vehicle"] = vehicleParamsToJson(a.vehicle->params());
  Map with_vehicle = mapFromJson(j, fs::path(file).parent_path().string());
  with_vehicle.source = map.source;
  return with_vehicle;
}

py::dict mapStart(const Map& map) {
  py::dict d;
  d["x"] = map.start.x, d["y"] = map.start.y, d["theta"] = map.start.theta;
  d["v"] = toArray(Eigen::VectorXd(map.start.v));
  return d;
}

void bindMap(py::module_& m) {
  py::class_<Map>(m, "Map", "A validated map (load_map makes one).")
      .def_readonly("name", &Map::name, "The map's name.")
      .def_readonly("source", &Map::source, "The file it was read from ('' for a dict).")
      .def_readonly("description", &Map::description, "What the map is for.")
      .def_property_readonly(
          "vehicle", [](const Map& map) { return *map.vehicle; }, "The map's Vehicle.")
      .def_property_readonly("start", &mapStart, "{'x', 'y', 'theta', 'v'}: the start state.")
      .def_property_readonly(
          "goal", [](const Map& map) { return toPython(mapToJson(map)["goal"]); },
          "The goal as in the map file.")
      .def_property_readonly(
          "limits", [](const Map& map) { return toPython(mapToJson(map)["limits"]); },
          "{'voltage', 'reaction_margin', 'friction', ...} as in the map file.")
      .def_property_readonly(
          "uncertainty", [](const Map& map) { return toPython(toJson(map.uncertainty)); },
          "The map's uncertainty block (docs/robust.md §1).")
      .def_property_readonly(
          "is_grid", [](const Map& map) { return map.grid.has_value(); },
          "Whether it plans on an occupancy grid (docs/grids.md).")
      .def(
          "with_uncertainty",
          [](const Map& map, const py::dict& block) {
            return withUncertainty(
                map, parseUncertainty(fromPython(block, "uncertainty"), "uncertainty"),
                "uncertainty");
          },
          py::arg("uncertainty"),
          "A copy with another uncertainty block, checked as the loader checks the map's own.")
      .def(
          "to_dict", [](const Map& map) { return toPython(mapToJson(map)); },
          "The map as a map file's dict, its vehicle inline (load_map reads it back).")
      .def("__repr__", [](const Map& map) { return "<omniplan.Map " + map.name + ">"; });

  m.def("load_map", &loadMapArgument, py::arg("source"), py::arg("start") = py::none(),
        py::arg("goal") = py::none(), py::arg("vehicle") = py::none(),
        py::arg("voltage") = py::none(), py::arg("margin") = py::none(),
        "Reads a map: a JSON map file, a map_server YAML occupancy grid, the name of a shipped "
        "map ('slalom'), or a map file's dict. start and goal are (x, y, θ) poses, vehicle a "
        "vehicle file or a Vehicle, voltage U_max [V], margin ε [N]: the program's --start, "
        "--goal, --vehicle, --voltage and --margin (a bare grid needs start and goal). → Map.");
}

py::object gainsArray(const Trajectory& trajectory) {
  if (!trajectory.feedback) return py::none();
  const auto& gains = trajectory.feedback->gains;
  py::array_t<double> out({static_cast<py::ssize_t>(gains.size()), py::ssize_t{3}, py::ssize_t{6}});
  auto view = out.mutable_unchecked<3>();
  for (std::size_t k = 0; k < gains.size(); ++k)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 6; ++c) view(static_cast<py::ssize_t>(k), r, c) = gains[k](r, c);
  return std::move(out);
}

Trajectory loadTrajectoryArgument(const py::object& source) {
  if (isDict(source)) return trajectoryFromJson(fromPython(source, "trajectory"));
  return readTrajectoryFile(pathString(source, "trajectory"));
}

void bindTrajectory(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory",
                         "A trajectory (docs/formats.md §6): knots, states, voltages, reactions "
                         "and, refined, the LQR gains. Arrays are copies.")
      .def_property_readonly(
          "t", [](const Trajectory& tr) { return toArray(tr.t); }, "Knot times (K,) [s].")
      .def_property_readonly(
          "states", [](const Trajectory& tr) { return rowsToArray<6>(tr.states); },
          "(K, 6): x, y, θ, v1, v2, v3 at the knots.")
      .def_property_readonly(
          "controls", [](const Trajectory& tr) { return rowsToArray<3>(tr.controls); },
          "(K, 3) voltages U [V] (see control_interpolation).")
      .def_property_readonly(
          "reactions", [](const Trajectory& tr) { return rowsToArray<3>(tr.reactions); },
          "(K, 3) normal reactions N at the knots [N].")
      .def_property_readonly("gains", &gainsArray,
                             "(K, 3, 6) LQR gains [V per unit of state error], or None.")
      .def_readonly("stage", &Trajectory::stage, "'kinodynamic' or 'refined'.")
      .def_property_readonly("duration", &Trajectory::duration, "[s]")
      .def_property_readonly(
          "vehicle", [](const Trajectory& tr) { return Vehicle(tr.vehicle); },
          "The trajectory's Vehicle.")
      .def_readonly("map", &Trajectory::map, "The map's name.")
      .def_readonly("planner", &Trajectory::planner, "The planner that made it.")
      .def_readonly("seed", &Trajectory::seed, "The seed of its search (--seed reproduces it).")
      .def_readonly("reaction_margin", &Trajectory::reaction_margin, "ε [N]")
      .def_readonly("voltage_limit", &Trajectory::voltage_limit, "U_max [V]")
      .def_property_readonly(
          "control_interpolation",
          [](const Trajectory& tr) { return controlInterpolationName(tr.control_interpolation); },
          "'zero_order_hold' or 'linear'.")
      .def_property_readonly(
          "verification", [](const Trajectory& tr) { return toPython(tr.verification); },
          "The verification block the trajectory carries.")
      .def(
          "to_dict", [](const Trajectory& tr) { return toPython(trajectoryToJson(tr)); },
          "The trajectory file's dict.")
      .def(
          "save",
          [](const Trajectory& tr, const py::object& path) {
            writeTrajectoryFile(pathString(path, "path"), tr);
          },
          py::arg("path"),
          "Writes the trajectory file `omniplan plan --out` writes (atomically). RuntimeError "
          "for a trajectory that did not pass its verification; InputError when the path "
          "cannot be written.")
      .def("__len__", [](const Trajectory& tr) { return tr.t.size(); })
      .def("__repr__", [](const Trajectory& tr) {
        return "<omniplan.Trajectory " + tr.stage + " on " + tr.map + ", " +
               std::to_string(tr.t.size()) + " knots, " + std::to_string(tr.duration()) + " s>";
      });

  m.def("load_trajectory", &loadTrajectoryArgument, py::arg("source"),
        "Reads a trajectory file (str or os.PathLike) or its dict → Trajectory.");
}

py::dict profileLimits(const ProfileLimits& l) {
  py::dict d;
  d["voltage"] = std::isinf(l.voltage_limit) ? py::object(py::none()) : py::float_(l.voltage_limit);
  d["reaction_margin"] = l.reaction_margin;
  const auto optional = [](const std::optional<double>& x) {
    return x ? py::object(py::float_(*x)) : py::object(py::none());
  };
  d["friction"] = optional(l.friction);
  d["max_speed"] = optional(l.max_speed);
  d["max_yaw_rate"] = optional(l.max_yaw_rate);
  d["max_acceleration"] = optional(l.max_acceleration);
  d["max_yaw_acceleration"] = optional(l.max_yaw_acceleration);
  return d;
}

void bindPath(py::module_& m) {
  py::class_<PathProblem>(m, "Path",
                          "A path for profile(): poses along it, the vehicle and the limits "
                          "(docs/formats.md §5).")
      .def_readonly("name", &PathProblem::name, "The path's name.")
      .def_property_readonly(
          "samples", [](const PathProblem& p) { return rowsToArray<3>(p.samples); },
          "(n, 3): x, y, θ of the samples.")
      .def_readonly("closed", &PathProblem::closed, "The path returns to its first sample.")
      .def_readonly("from_trajectory", &PathProblem::from_trajectory,
                    "It was read from a trajectory file.")
      .def_property_readonly(
          "vehicle", [](const PathProblem& p) { return *p.vehicle; }, "The path's Vehicle.")
      .def_property_readonly(
          "limits", [](const PathProblem& p) { return profileLimits(p.limits); },
          "{'voltage' (None: none), 'reaction_margin', 'friction', 'max_speed', ...}.")
      .def("__repr__", [](const PathProblem& p) {
        return "<omniplan.Path " + p.name + ", " + std::to_string(p.samples.size()) + " samples>";
      });

  m.def("load_path", &loadPathArgument, py::arg("source"),
        "Reads a path file or a trajectory file (str or os.PathLike), or a path file's dict "
        "(docs/formats.md §5) → Path, for profile().");
}

}  // namespace

PathProblem loadPathArgument(const py::object& source) {
  if (isDict(source)) return pathProblemFromJson(fromPython(source, "path"), "");
  return loadPathProblem(pathString(source, "path"));
}

void bindCore(py::module_& m) {
  bindVehicle(m);
  bindMap(m);
  bindTrajectory(m);
  bindPath(m);
}

}  // namespace omniplan::python
