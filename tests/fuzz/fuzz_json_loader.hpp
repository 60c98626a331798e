#pragma once
// One libFuzzer target per loader: the input is a file's bytes, parsed as the program parses a
// file and handed to the loader. A loader may refuse its input only with InputError (one line);
// anything else — a crash, another exception, a hang, a sanitizer report — is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <string>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/json_fields.hpp"

namespace omniplan::fuzz {

inline void requireOneLine(const char* what) {
  for (const char* c = what; *c; ++c)
    if (*c == '\n' || *c == '\r') {
      std::fprintf(stderr, "multi-line InputError: %s\n", what);
      std::abort();
    }
}

// Runs `load(json)` on the input; InputError is the only accepted way to refuse it.
template <class Load>
int runLoader(const std::uint8_t* data, std::size_t size, const char* what, Load&& load) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    load(json_fields::parseText(text, what, "'fuzz input'"));
  } catch (const InputError& e) {
    requireOneLine(e.what());
  }
  return 0;
}

}  // namespace omniplan::fuzz
