#include "omniplan/core/version.hpp"

namespace omniplan {
const char* version() {
  return "0.1.0";
}
}  // namespace omniplan
