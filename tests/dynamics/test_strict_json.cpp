// Strict JSON input and one-line messages (issue 12 findings 4–7, 11): every echoed key, value and
// file name is escaped, and a file is refused for a NUL byte, a repeated key or trailing bytes.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/json_fields.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"

using namespace omniplan;
namespace jf = omniplan::json_fields;

namespace {

std::string parseMessage(const std::string& text) {
  try {
    jf::parseText(text, "map", "'m.json'");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool isOneValidLine(const std::string& s) {
  for (unsigned char c : s)
    if (c < 0x20 || c == 0x7F || c >= 0x80) return false;  // the escapes keep it ASCII here
  return true;
}

}  // namespace

TEST_CASE("printable escapes control characters and bytes that are not UTF-8") {
  CHECK(printable("plain") == "plain");
  CHECK(printable("fr\nction") == "fr\\nction");
  CHECK(printable(std::string("a\0b", 3)) == "a\\u0000b");
  CHECK(printable("tab\there\r") == "tab\\there\\r");
  CHECK(printable("\x7f") == "\\u007f");
  CHECK(printable("\xff") == "\\xff");
  CHECK(printable("\xc3\xa9t\xc3\xa9") == "\xc3\xa9t\xc3\xa9");  // valid UTF-8 stays
  CHECK(printable("\xce\xbb\xc2\xb2") == "\xce\xbb\xc2\xb2");    // λ²
  CHECK(printable("\xc0\xaf") == "\\xc0\\xaf");                  // overlong '/'
  CHECK(printable("\xed\xa0\x80") == "\\xed\\xa0\\x80");         // a UTF-16 surrogate
  CHECK(printable("\xe2\x82") == "\\xe2\\x82");                  // cut sequence
}

TEST_CASE("InputError messages are one line whatever the field and reason hold") {
  const InputError e("limits.fr\nction", std::string("unknown field \xff\0!", 17));
  const std::string what = e.what();
  CHECK(what.find('\n') == std::string::npos);
  CHECK(what == "limits.fr\\nction: unknown field \\xff\\u0000!");
  CHECK(e.field() == "limits.fr\nction");  // the raw field stays available to code
}

TEST_CASE("a key that is a NUL character is reported whole") {
  const std::string msg = parseMessage(std::string("{\"\\u0000\": 1, \"\\u0000\": 2}"));
  CHECK(msg == "map.\\u0000: repeated key (each key may appear once)");
}

TEST_CASE("strict parsing refuses a NUL byte, trailing bytes and repeated keys") {
  CHECK(parseMessage(std::string("{\"a\": 1}\0junk", 13)) ==
        "map: malformed JSON in 'm.json': a NUL byte at offset 8");
  CHECK(parseMessage("{\"a\": 1} x").rfind("map: malformed JSON in 'm.json': ", 0) == 0);
  CHECK(parseMessage("{\"a\": {\"b\": 1, \"b\": 2}}") ==
        "map.a.b: repeated key (each key may appear once)");
  CHECK(parseMessage("{\"a\": [{\"c\": 1}, {\"c\": 2, \"c\": 3}]}") ==
        "map.a[1].c: repeated key (each key may appear once)");
  CHECK(parseMessage("{\"a\": [1, 1e999]}").rfind("map.a[1]: must be finite", 0) == 0);
  CHECK(parseMessage("{\"a\": {\"b\": 1}, \"c\": {\"b\": 2}}").empty());  // same key, two objects
  CHECK(parseMessage(" {\"a\": 1}\n\t ").empty());                        // white space is fine
}

TEST_CASE("a folder given as a file is named as such") {
  const auto dir = std::filesystem::temp_directory_path() / "omniplan_strict_json_dir";
  std::filesystem::create_directories(dir);
  try {
    loadVehicle(dir.string());
    FAIL("a folder loaded as a vehicle");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) == "vehicle: '" + dir.string() + "' is a folder, not a file");
  }
}

TEST_CASE("a file name with a newline and raw non-UTF-8 bytes are echoed escaped") {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string name = (dir / "no\nsuch.json").string();
  try {
    loadVehicle(name);
    FAIL("a missing file loaded");
  } catch (const InputError& e) {
    CHECK(isOneValidLine(e.what()));
  }
  const std::string bad = (dir / "omniplan_bad_bytes.json").string();
  std::ofstream(bad) << "{\"name\":\"\xff\"}";
  try {
    loadVehicle(bad);
    FAIL("a vehicle with no mass loaded");
  } catch (const InputError& e) {
    CHECK(isOneValidLine(e.what()));
  }
}

TEST_CASE("InputError names a place in a file or an option of a library call") {
  const InputError file("vehicle.wheels[1].roller_angle", "sin(gamma) must not be 0");
  CHECK(file.kind() == InputError::Kind::kFile);
  CHECK(file.field() == "vehicle.wheels[1].roller_angle");
  CHECK(file.reason() == "sin(gamma) must not be 0");
  CHECK(std::string(file.what()) == "vehicle.wheels[1].roller_angle: sin(gamma) must not be 0");

  const InputError option = InputError::option("intervals", "must be at least 2");
  CHECK(option.kind() == InputError::Kind::kOption);
  CHECK(option.field() == "intervals");
  CHECK(std::string(option.what()) == "intervals: must be at least 2");

  // A path into an option's value keeps the kind; a name the CLI spells itself is an option.
  const InputError nested(InputField::option("uncertainty").join("mass"), "must be finite");
  CHECK(nested.kind() == InputError::Kind::kOption);
  CHECK(nested.field() == "uncertainty.mass");
  CHECK(InputError("--radius", "must be positive").kind() == InputError::Kind::kOption);
  CHECK(InputError(InputField("vehicle").join("mass"), "x").kind() == InputError::Kind::kFile);
}
