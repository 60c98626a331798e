#pragma once
// Output files that a reader never sees half-written.
#include <string>

#include "omniplan/dynamics/error.hpp"

namespace omniplan {

// Writes `content` to `path` through a temporary file in the same folder and a rename; creates
// missing parent folders. On failure throws InputError(field, "cannot write '<path>': ...")
// and leaves no temporary file behind.
void writeFileAtomically(const std::string& path, const std::string& content,
                         const InputField& field);

// Checks, before any work, that writeFileAtomically(path, …) can succeed: `path` is not a folder
// and the nearest existing folder on its way is a folder we may write into. Else throws
// InputError(field, "cannot write '<path>': <why>"). An empty path (no output) passes.
void checkOutputPath(const std::string& path, const InputField& field);

}  // namespace omniplan
