#pragma once

namespace omniplan {
const char* version();
}  // namespace omniplan
