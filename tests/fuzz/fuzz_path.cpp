#include "fuzz_json_loader.hpp"
#include "omniplan/profile/path_profile_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return omniplan::fuzz::runLoader(data, size, "path", [](const nlohmann::json& j) {
    omniplan::pathProblemFromJson(j, OMNIPLAN_SOURCE_DIR "/maps/paths");
  });
}
