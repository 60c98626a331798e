#include "fuzz_json_loader.hpp"
#include "omniplan/core/map_io.hpp"

// Vehicle paths in the maps resolve against the shipped maps folder.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return omniplan::fuzz::runLoader(data, size, "map", [](const nlohmann::json& j) {
    omniplan::mapFromJson(j, OMNIPLAN_SOURCE_DIR "/maps");
  });
}
