#pragma once
// Vehicle JSON (SI units, radians): see docs/formats.md §1.
#include <nlohmann/json.hpp>
#include <string>

#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

// Parses and validates; errors name the field under `path` (default "vehicle").
VehicleParams vehicleParamsFromJson(const nlohmann::json& j, const std::string& path = "vehicle");
nlohmann::json vehicleParamsToJson(const VehicleParams& p);
// The vehicle file's motor block.
nlohmann::json motorToJson(const MotorDatasheet& motor);

// Reads, validates and builds the vehicle (throws InputError).
Vehicle loadVehicle(const std::string& filename);
Vehicle vehicleFromJson(const nlohmann::json& j, const std::string& path = "vehicle");

}  // namespace omniplan
