// The map_server YAML subset (docs/grids.md §1). No YAML library: a strict line parser for
// what map_saver writes and people type — flat `key: value` lines, `#` comments, plain or quoted
// scalars, one-line flow sequences — and the checks of nav2's loadMapYaml and map_saver.
#include "grid_yaml.hpp"

#include <fmt/core.h>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>
#include <vector>

#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan::grid_io {

namespace fs = std::filesystem;
namespace ranges = input_ranges;

namespace {

const InputField kRoot("grid");

struct Scalar {
  std::string text;
  bool quoted = false;
};

// A top-level entry. kNone: nothing after the colon (null, or the head of a nested block);
// kOther: a value this reader does not interpret (flow mapping, block scalar, anchor, alias, tag,
// nested flow collection), fine for a key it skips.
struct Entry {
  enum class Kind { kScalar, kSequence, kNone, kOther };
  Kind kind = Kind::kNone;
  Scalar scalar;
  std::vector<Scalar> items;
  std::string other;  // what a kOther value is, for messages
  int line = 0;
  bool nested = false;  // indented lines (or "- " items) follow it
};

bool isBlank(char c) {
  return c == ' ' || c == '\t';
}

// One line of the file, for parsing and for syntax errors that name the line.
struct Line {
  std::string_view text;
  int number;
  const std::string& source;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(
        kRoot, "malformed YAML in " + source + " at line " + std::to_string(number) + ": " + what);
  }
  void skipBlanks(std::size_t& i) const {
    while (i < text.size() && isBlank(text[i])) ++i;
  }
  // Only blanks, then the end or a comment, from i on.
  void requireEnd(std::size_t i, const char* after) const {
    const std::size_t start = i;
    skipBlanks(i);
    if (i == text.size() || (text[i] == '#' && i > start)) return;
    fail(std::string("unexpected text after ") + after + ": '" + std::string(text.substr(i)) + "'");
  }
};

void appendUtf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// The escape after a backslash at text[i] (i on the letter; i ends on its last character).
void decodeEscape(const Line& line, std::size_t& i, std::string& out) {
  const char c = line.text[i];
  // No \0: a NUL would cut a file name short.
  const std::string_view from = "\\\"/ntr", to = "\\\"/\n\t\r";
  if (const std::size_t k = from.find(c); k != std::string_view::npos) {
    out += to[k];
    return;
  }
  const int digits = c == 'x' ? 2 : c == 'u' ? 4 : c == 'U' ? 8 : 0;
  if (digits == 0) line.fail(std::string("unsupported escape '\\") + c + "' in a quoted value");
  std::uint32_t cp = 0;
  for (int k = 1; k <= digits; ++k) {
    const char h = i + k < line.text.size() ? line.text[i + k] : '\0';
    if (!std::isxdigit(static_cast<unsigned char>(h)))
      line.fail(std::string("escape '\\") + c + "' needs " + std::to_string(digits) +
                " hexadecimal digits");
    cp = cp * 16 +
         static_cast<std::uint32_t>(std::isdigit(static_cast<unsigned char>(h))
                                        ? h - '0'
                                        : std::tolower(static_cast<unsigned char>(h)) - 'a' + 10);
  }
  if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
    line.fail("escape '\\" + std::string(1, c) + "' is not a Unicode scalar value");
  appendUtf8(out, cp);
  i += static_cast<std::size_t>(digits);
}

// The quoted scalar whose opening quote is text[i]; i ends after the closing quote.
std::string quotedScalar(const Line& line, std::size_t& i) {
  const char quote = line.text[i++];
  std::string out;
  for (; i < line.text.size(); ++i) {
    const char c = line.text[i];
    if (c == quote) {
      if (quote == '\'' && i + 1 < line.text.size() && line.text[i + 1] == '\'') {
        out += '\'';  // '' is a single quote inside '...'
        ++i;
        continue;
      }
      ++i;
      return out;
    }
    if (quote == '"' && c == '\\') {
      if (++i == line.text.size()) break;
      decodeEscape(line, i, out);
      continue;
    }
    out += c;
  }
  line.fail("a quoted value must close on its line");
}

// A plain scalar from text[i] to a comment or the end of the line, trailing blanks cut.
std::string plainScalar(const Line& line, std::size_t i) {
  std::size_t end = i;
  for (; end < line.text.size(); ++end)
    if (line.text[end] == '#' && end > i && isBlank(line.text[end - 1])) break;
  std::string text(line.text.substr(i, end - i));
  while (!text.empty() && isBlank(text.back())) text.pop_back();
  for (std::size_t k = 0; k < text.size(); ++k)
    if (text[k] == ':' && (k + 1 == text.size() || isBlank(text[k + 1])))
      line.fail("a plain value cannot contain ': ' (quote it): '" + text + "'");
  return text;
}

// A flow sequence [a, b, ...] starting at text[i] == '['. A nested collection, or one that does
// not close on its line, is an Entry::kOther.
Entry flowSequence(const Line& line, std::size_t i) {
  Entry e;
  e.kind = Entry::Kind::kSequence;
  ++i;
  line.skipBlanks(i);
  if (i < line.text.size() && line.text[i] == ']') {
    line.requireEnd(i + 1, "the sequence");
    return e;
  }
  while (true) {
    line.skipBlanks(i);
    if (i == line.text.size() || line.text[i] == '#') break;
    const char c = line.text[i];
    if (c == '[' || c == '{') {
      e.kind = Entry::Kind::kOther;
      e.other = "a sequence of collections";
      return e;
    }
    Scalar item;
    if (c == '"' || c == '\'') {
      item.text = quotedScalar(line, i);
      item.quoted = true;
    } else {
      const std::size_t start = i;
      while (i < line.text.size() && line.text[i] != ',' && line.text[i] != ']' &&
             !(line.text[i] == '#' && isBlank(line.text[i - 1])))
        ++i;
      item.text = std::string(line.text.substr(start, i - start));
      while (!item.text.empty() && isBlank(item.text.back())) item.text.pop_back();
      if (item.text.empty()) line.fail("an empty item in a flow sequence");
    }
    e.items.push_back(item);
    line.skipBlanks(i);
    if (i < line.text.size() && line.text[i] == ',') {
      ++i;
      continue;
    }
    if (i < line.text.size() && line.text[i] == ']') {
      line.requireEnd(i + 1, "the sequence");
      return e;
    }
    break;
  }
  e.kind = Entry::Kind::kOther;
  e.other = "a flow sequence that does not close on its line";
  return e;
}

// The value after "key:", from text[i].
Entry parseValue(const Line& line, std::size_t i) {
  Entry e;
  line.skipBlanks(i);
  if (i == line.text.size() || line.text[i] == '#') return e;  // kNone
  const char c = line.text[i];
  if (c == '"' || c == '\'') {
    e.kind = Entry::Kind::kScalar;
    e.scalar.text = quotedScalar(line, i);
    e.scalar.quoted = true;
    line.requireEnd(i, "the quoted value");
    return e;
  }
  if (c == '[') return flowSequence(line, i);
  const std::map<char, const char*> others = {{'{', "a flow mapping"}, {'|', "a block scalar"},
                                              {'>', "a block scalar"}, {'&', "an anchor"},
                                              {'*', "an alias"},       {'!', "a tag"}};
  if (const auto it = others.find(c); it != others.end()) {
    e.kind = Entry::Kind::kOther;
    e.other = it->second;
    return e;
  }
  if (c == '@' || c == '`') line.fail(std::string("'") + c + "' is reserved in YAML (quote it)");
  if (c == '-' && (i + 1 == line.text.size() || isBlank(line.text[i + 1])))
    line.fail("a sequence item cannot follow 'key:' on the same line");
  e.kind = Entry::Kind::kScalar;
  e.scalar.text = plainScalar(line, i);
  return e;
}

// The key of a top-level line; i ends after its colon.
std::string parseKey(const Line& line, std::size_t& i) {
  const std::string_view t = line.text;
  std::string key;
  if (t[0] == '"' || t[0] == '\'') {
    key = quotedScalar(line, i);
    line.skipBlanks(i);
    if (i == t.size() || t[i] != ':') line.fail("expected ':' after the quoted key");
    ++i;
  } else {
    if (std::string_view("[]{},&*!|>?@`").find(t[0]) != std::string_view::npos)
      line.fail("expected 'key: value', found '" + std::string(t) + "'");
    std::size_t colon = 0;
    while (colon < t.size() &&
           !(t[colon] == ':' && (colon + 1 == t.size() || isBlank(t[colon + 1]))))
      ++colon;
    const std::size_t comment = t.find(" #");
    if (colon == t.size() || (comment != std::string_view::npos && comment < colon))
      line.fail("expected 'key: value', found '" + std::string(t) + "'");
    key = std::string(t.substr(0, colon));
    while (!key.empty() && isBlank(key.back())) key.pop_back();
    if (key.empty()) line.fail("expected 'key: value', found '" + std::string(t) + "'");
    i = colon + 1;
  }
  if (i < t.size() && !isBlank(t[i])) line.fail("expected a blank after the key's ':'");
  return key;
}

// "---" or "..." alone on a line (a comment may follow).
bool isMarker(const Line& line, std::string_view marker) {
  if (line.text.substr(0, 3) != marker) return false;
  if (line.text.size() > 3 && !isBlank(line.text[3])) return false;
  line.requireEnd(3, "the document marker");
  return true;
}

std::map<std::string, Entry> parseEntries(const std::string& text, const std::string& source) {
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw InputError(
        kRoot, "malformed YAML in " + source + ": a NUL byte at offset " + std::to_string(nul));
  std::map<std::string, Entry> entries;
  Entry* open = nullptr;  // the last entry, while indented lines may belong to it
  bool started = false, content = false, ended = false;
  std::string_view rest(text);
  if (rest.substr(0, 3) == "\xEF\xBB\xBF") rest.remove_prefix(3);  // a UTF-8 byte order mark
  for (int number = 1; !rest.empty() || number == 1; ++number) {
    const std::size_t eol = rest.find('\n');
    std::string_view t = rest.substr(0, eol);
    rest.remove_prefix(eol == std::string_view::npos ? rest.size() : eol + 1);
    if (!t.empty() && t.back() == '\r') t.remove_suffix(1);
    const Line line{t, number, source};
    const std::size_t first = t.find_first_not_of(" \t");
    if (first == std::string_view::npos || t[first] == '#') continue;
    if (ended) line.fail("text after the document's end ('...')");
    const bool item = t[0] == '-' && (t.size() == 1 || isBlank(t[1]));
    if (first > 0 || item) {
      if (!open)
        line.fail(first > 0 ? "unexpected indentation (a flat 'key: value' file)"
                            : "a sequence item outside any key");
      open->nested = true;
      continue;
    }
    open = nullptr;
    if (isMarker(line, "---")) {
      if (started || content) line.fail("a second YAML document ('---')");
      started = true;
      continue;
    }
    if (isMarker(line, "...")) {
      ended = true;
      continue;
    }
    if (t[0] == '%') line.fail("YAML directives ('%') are not read");
    content = true;
    std::size_t i = 0;
    const std::string key = parseKey(line, i);
    Entry entry = parseValue(line, i);
    entry.line = number;
    if (const auto it = entries.find(key); it != entries.end())
      throw InputError(kRoot.join(key), "repeated key (lines " + std::to_string(it->second.line) +
                                            " and " + std::to_string(number) +
                                            "; each key may appear once)");
    Entry& stored = entries[key] = entry;
    if (entry.kind == Entry::Kind::kNone || entry.kind == Entry::Kind::kOther) open = &stored;
  }
  return entries;
}

// ---- the keys map_server reads ----

const Entry& required(const std::map<std::string, Entry>& entries, const std::string& key) {
  const auto it = entries.find(key);
  if (it == entries.end())
    throw InputError(kRoot.join(key),
                     "missing (a map_server YAML file needs image, resolution, origin, negate, "
                     "occupied_thresh and free_thresh)");
  return it->second;
}

// The value of a key that takes one scalar.
const Scalar& scalarOf(const Entry& e, const InputField& field) {
  if (e.kind == Entry::Kind::kScalar) return e.scalar;
  if (e.kind == Entry::Kind::kNone)
    throw InputError(
        field, e.nested ? "must be a value on the key's line, not a nested block" : "has no value");
  throw InputError(field,
                   "must be a single value, not " +
                       (e.kind == Entry::Kind::kSequence ? std::string("a sequence") : e.other));
}

// A YAML float as yaml-cpp's as<double> reads one: decimal, optional sign, fraction and exponent,
// or .inf / .nan (refused later as not finite).
double numberOf(const Scalar& s, const InputField& field) {
  const std::string& t = s.text;
  for (const char* inf : {".inf", ".Inf", ".INF"}) {
    if (t == inf || t == std::string("+") + inf) return std::numeric_limits<double>::infinity();
    if (t == std::string("-") + inf) return -std::numeric_limits<double>::infinity();
  }
  for (const char* nan : {".nan", ".NaN", ".NAN"})
    if (t == nan) return std::numeric_limits<double>::quiet_NaN();
  std::size_t i = t.size() > 0 && (t[0] == '+' || t[0] == '-') ? 1 : 0;
  const std::size_t body = i;
  std::size_t digits = 0;
  const auto run = [&] {
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
  };
  run();
  if (i < t.size() && t[i] == '.') ++i, run();
  bool ok = digits > 0;
  if (ok && i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    const std::size_t exponent = digits;
    run();
    ok = digits > exponent;
  }
  if (!ok || i != t.size()) throw InputError(field, "must be a number, is '" + t + "'");
  double value = 0;
  const auto [end, ec] = std::from_chars(t.data() + body, t.data() + t.size(), value);
  if (ec != std::errc() || end != t.data() + t.size())
    throw InputError(field, "must be a finite number (out of range of a double: '" + t + "')");
  return t[0] == '-' ? -value : value;
}

double number(const std::map<std::string, Entry>& entries, const std::string& key) {
  const InputField field = kRoot.join(key);
  return numberOf(scalarOf(required(entries, key), field), field);
}

Eigen::Vector2d origin(const std::map<std::string, Entry>& entries) {
  const InputField field = kRoot.join("origin");
  const Entry& e = required(entries, "origin");
  if (e.kind != Entry::Kind::kSequence)
    throw InputError(field, "must be a flow sequence [x, y, yaw] on the key's line");
  if (e.items.size() != 3)
    throw InputError(field,
                     "must have 3 elements [x, y, yaw], has " + std::to_string(e.items.size()));
  double v[3];
  for (int k = 0; k < 3; ++k) {
    const InputField item = kRoot.join("origin[" + std::to_string(k) + "]");
    v[k] = numberOf(e.items[static_cast<std::size_t>(k)], item);
    if (k < 2)
      ranges::inRange(v[k], -ranges::kMaxCoordinate, ranges::kMaxCoordinate, item.name(), "m");
  }
  if (v[2] != 0)
    throw InputError(field, fmt::format("the yaw is {} rad: rotated grids are not supported (the "
                                        "yaw must be 0)",
                                        v[2]));
  return {v[0], v[1]};
}

bool negate(const std::map<std::string, Entry>& entries) {
  const InputField field = kRoot.join("negate");
  const std::string& t = scalarOf(required(entries, "negate"), field).text;
  if (t == "1" || t == "true" || t == "True" || t == "TRUE") return true;
  if (t == "0" || t == "false" || t == "False" || t == "FALSE") return false;
  throw InputError(field, "must be 0 or 1 (or true, false), is '" + t + "'");
}

GridMode mode(const std::map<std::string, Entry>& entries) {
  const auto it = entries.find("mode");
  if (it == entries.end()) return GridMode::kTrinary;
  const InputField field = kRoot.join("mode");
  const std::string& t = scalarOf(it->second, field).text;
  std::string lower = t;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "trinary") return GridMode::kTrinary;
  if (lower == "scale") return GridMode::kScale;
  if (lower == "raw") return GridMode::kRaw;
  throw InputError(field, "unknown mode '" + t + "' (trinary, scale, raw)");
}

}  // namespace

GridYaml parseGridYaml(const std::string& text, const std::string& source,
                       const std::string& folder) {
  const std::map<std::string, Entry> entries = parseEntries(text, source);
  GridYaml g;
  // In nav2's order: image, resolution, origin, free_thresh, occupied_thresh, mode, negate.
  const InputField image_field = kRoot.join("image");
  g.image = scalarOf(required(entries, "image"), image_field).text;
  if (g.image.empty()) throw InputError(image_field, "must not be empty");
  if (g.image.find('\0') != std::string::npos)
    throw InputError(image_field, "must not contain a NUL character");
  const fs::path image(g.image);
  g.image_path =
      image.is_absolute() || folder.empty() ? image.string() : (fs::path(folder) / image).string();
  g.resolution = ranges::positiveNumber(number(entries, "resolution"), kRoot.join("resolution"),
                                        "metres per cell");
  g.origin = origin(entries);
  const std::string probability = "(an occupancy probability)";
  g.free_thresh = ranges::inRange(number(entries, "free_thresh"), 0, 1,
                                  kRoot.join("free_thresh").name(), probability);
  g.occupied_thresh = ranges::inRange(number(entries, "occupied_thresh"), 0, 1,
                                      kRoot.join("occupied_thresh").name(), probability);
  if (!(g.free_thresh < g.occupied_thresh))
    throw InputError(
        kRoot.join("free_thresh"),
        fmt::format("must be below occupied_thresh ({}), is {}", g.occupied_thresh, g.free_thresh));
  g.mode = mode(entries);
  g.negate = negate(entries);
  return g;
}

GridYaml readGridYaml(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) throw InputError(kRoot, "'" + path + "' is a folder, not a file");
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw InputError(kRoot, "'" + path + "' is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(kRoot, "cannot read file '" + path + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(kRoot, "cannot read file '" + path + "'");
  return parseGridYaml(buffer.str(), "'" + path + "'", fs::path(path).parent_path().string());
}

}  // namespace omniplan::grid_io
