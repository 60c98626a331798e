#pragma once
// Command-line helpers shared by the benchmark programs.
#include <sstream>
#include <string>
#include <vector>

namespace omniplan::bench_args {

// "a,b,,c" -> {"a", "b", "c"}.
inline std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');)
    if (!part.empty()) parts.push_back(part);
  return parts;
}

}  // namespace omniplan::bench_args
