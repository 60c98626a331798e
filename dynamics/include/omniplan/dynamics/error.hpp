#pragma once
#include <stdexcept>
#include <string>

namespace omniplan {

// Invalid user input. The message is one line: "<field path>: <reason>",
// e.g. "vehicle.wheels[1].roller_angle: sin(gamma) must not be 0".
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& field, const std::string& reason)
      : std::runtime_error(field.empty() ? reason : field + ": " + reason), field_(field) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace omniplan
