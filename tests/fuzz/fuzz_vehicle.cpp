#include "fuzz_json_loader.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return omniplan::fuzz::runLoader(data, size, "vehicle", [](const nlohmann::json& j) {
    omniplan::vehicleFromJson(j, "vehicle");
  });
}
