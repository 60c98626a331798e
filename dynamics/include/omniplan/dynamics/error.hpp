#pragma once
#include <stdexcept>
#include <string>

namespace omniplan {

// `text` as one line of valid UTF-8: control characters as JSON escapes (\n, \t, \u0000, …) and
// bytes that are not UTF-8 as \xNN, so that an echoed key, value or file name can never break a
// message into several lines or cut it at a NUL.
std::string printable(const std::string& text);

// What an InputError names, one of two kinds:
// - kFile: a place in an input file, "vehicle.wheels[1].roller_angle";
// - kOption: an option of a library call by its name there, PlanOptions' "intervals", with a
//   path into its value when that is structured ("uncertainty.mass").
// Libraries never spell a command-line option: the CLI (planner/cli/) turns an option's name
// into its own when it prints ("intervals" → "--nodes") and picks the exit code by the kind.
// The CLI does hand its own option names to library helpers as their `field` ("--radius"): a
// name that begins with "--" is such an option, and so of kind kOption.
class InputField {
 public:
  enum class Kind { kFile, kOption };
  InputField(const std::string& name)  // NOLINT(google-explicit-constructor): a path is a field
      : kind_(name.rfind("--", 0) == 0 ? Kind::kOption : Kind::kFile), name_(name) {}
  InputField(const char* name) : InputField(std::string(name)) {}  // NOLINT
  static InputField option(const std::string& name) { return InputField(Kind::kOption, name); }
  Kind kind() const { return kind_; }
  const std::string& name() const { return name_; }
  // The field `key` inside this one ("uncertainty" → "uncertainty.mass"), of the same kind.
  InputField join(const std::string& key) const {
    return InputField(kind_, name_.empty() ? key : name_ + "." + key);
  }

 private:
  InputField(Kind kind, const std::string& name) : kind_(kind), name_(name) {}
  Kind kind_;
  std::string name_;
};

// Invalid user input. The message is one line: "<field>: <reason>",
// e.g. "vehicle.wheels[1].roller_angle: sin(gamma) must not be 0" (see InputField).
class InputError : public std::runtime_error {
 public:
  using Kind = InputField::Kind;
  InputError(const InputField& field, const std::string& reason)
      : std::runtime_error(printable(field.name().empty() ? reason : field.name() + ": " + reason)),
        field_(field),
        reason_(reason) {}
  // An option of a library call, by its name there: InputError::option("intervals", ...).
  static InputError option(const std::string& name, const std::string& reason) {
    return InputError(InputField::option(name), reason);
  }
  Kind kind() const { return field_.kind(); }
  const std::string& field() const { return field_.name(); }
  const std::string& reason() const { return reason_; }

 private:
  InputField field_;
  std::string reason_;
};

}  // namespace omniplan
