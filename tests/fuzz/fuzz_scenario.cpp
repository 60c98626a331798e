#include "fuzz_json_loader.hpp"
#include "omniplan/constraints/scenario.hpp"

// Only the loader: a scenario's simulation is bounded by its own checks, not fuzzed here.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return omniplan::fuzz::runLoader(data, size, "scenario", [](const nlohmann::json& j) {
    omniplan::scenarioFromJson(j, OMNIPLAN_SOURCE_DIR "/benchmarks/paper", "scenario");
  });
}
