#pragma once
// Output files that a reader never sees half-written.
#include <string>

namespace omniplan {

// Writes `content` to `path` through a temporary file in the same folder and a rename; creates
// missing parent folders. On failure throws InputError(field, "cannot write '<path>': ...")
// and leaves no temporary file behind.
void writeFileAtomically(const std::string& path, const std::string& content,
                         const std::string& field);

}  // namespace omniplan
