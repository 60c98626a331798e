#include "fuzz_json_loader.hpp"
#include "omniplan/core/trajectory_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return omniplan::fuzz::runLoader(data, size, "trajectory", [](const nlohmann::json& j) {
    omniplan::trajectoryFromJson(j, "trajectory");
  });
}
