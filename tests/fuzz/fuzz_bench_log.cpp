// The OMPL benchmark log reader (omniplan bench --merge): text, not JSON.
#include <sstream>

#include "fuzz_json_loader.hpp"
#include "omniplan/bench/bench.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    omniplan::bench::readOmplLog(in, "fuzz.log");
  } catch (const omniplan::InputError& e) {
    omniplan::fuzz::requireOneLine(e.what());
  }
  return 0;
}
