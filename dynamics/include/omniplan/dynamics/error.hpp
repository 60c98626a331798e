#pragma once
#include <stdexcept>
#include <string>

namespace omniplan {

// `text` as one line of valid UTF-8: control characters as JSON escapes (\n, \t, \u0000, …) and
// bytes that are not UTF-8 as \xNN, so that an echoed key, value or file name can never break a
// message into several lines or cut it at a NUL.
std::string printable(const std::string& text);

// Invalid user input. The message is one line: "<field path>: <reason>",
// e.g. "vehicle.wheels[1].roller_angle: sin(gamma) must not be 0".
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& field, const std::string& reason)
      : std::runtime_error(printable(field.empty() ? reason : field + ": " + reason)),
        field_(field) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace omniplan
