// CLI property test (issue 12): the shipped files and command lines, mutated the way a careless
// user or a broken script would, through the real program. For every case: no signal, no hang
// (a per-case timeout), exit code 0-4, every failure of a bad input one line
// "omniplan: <field path>: <reason>" (3 and 4: lines "omniplan <command>: …"), valid UTF-8 on both
// streams, no nan/inf in any output for finite input, and a pre-existing output file untouched
// by a failed run. Deterministic (fixed seeds); OMNIPLAN_PROPERTY_CASES sets the number of cases
// (200 in the default suite; docs/formats.md §9.3 has the full run's numbers).
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "test_support/run_cli.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using Rng = std::mt19937_64;

const std::string kSource = OMNIPLAN_SOURCE_DIR;
constexpr int kCaseTimeout = 120;  // s; a case still running then is a hang

std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::size_t pick(Rng& rng, std::size_t n) {
  return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
}
bool chance(Rng& rng, double p) {
  return std::uniform_real_distribution<double>(0, 1)(rng) < p;
}

// Valid UTF-8 (no overlong forms, surrogates or code points above U+10FFFF).
bool validUtf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char b = static_cast<unsigned char>(s[i]);
    std::size_t n = b < 0x80                   ? 1
                    : (b >= 0xC2 && b <= 0xDF) ? 2
                    : (b >= 0xE0 && b <= 0xEF) ? 3
                    : (b >= 0xF0 && b <= 0xF4) ? 4
                                               : 0;
    if (n == 0 || i + n > s.size()) return false;
    unsigned lo = 0x80, hi = 0xBF;
    if (b == 0xE0) lo = 0xA0;
    if (b == 0xED) hi = 0x9F;
    if (b == 0xF0) lo = 0x90;
    if (b == 0xF4) hi = 0x8F;
    for (std::size_t k = 1; k < n; ++k) {
      const unsigned char c = static_cast<unsigned char>(s[i + k]);
      if (c < (k == 1 ? lo : 0x80) || c > (k == 1 ? hi : 0xBF)) return false;
    }
    i += n;
  }
  return true;
}

// "nan", "inf" or "infinity" as a word, in any case (no std::regex: the sanitizer build's GCC 12
// warns inside it).
bool hasNonFinite(const std::string& text) {
  const auto letter = [](char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
  };
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const std::string word : {"nan", "infinity", "inf"}) {
    for (std::size_t at = lower.find(word); at != std::string::npos;
         at = lower.find(word, at + 1)) {
      const std::size_t end = at + word.size();
      if ((at == 0 || !letter(lower[at - 1])) && (end == lower.size() || !letter(lower[end])))
        return true;
    }
  }
  return false;
}

// The field of a one-line message "omniplan: <field>: <reason>\n" ("" when it is not one).
std::string messageField(const std::string& err) {
  const std::string prefix = "omniplan: ";
  if (err.rfind(prefix, 0) != 0 || err.empty() || err.back() != '\n' ||
      err.find('\n') != err.size() - 1)
    return "";
  const std::size_t colon = err.find(": ", prefix.size());
  if (colon == std::string::npos || colon == prefix.size() || colon + 3 > err.size()) return "";
  return err.substr(prefix.size(), colon - prefix.size());
}

// ---- Mutations ----

const std::vector<std::string> kNumberTokens = {"0",
                                                "-0",
                                                "-1",
                                                "1e-300",
                                                "1e300",
                                                "1e308",
                                                "-1e308",
                                                "1e999",
                                                "1e-9",
                                                "1e9",
                                                "0.5",
                                                "3",
                                                "100",
                                                "-100",
                                                "2e9",
                                                "18446744073709551616",
                                                "-9223372036854775809",
                                                "4.9e-324",
                                                "1.7976931348623157e308"};
const std::vector<std::string> kOtherTokens = {"true",
                                               "false",
                                               "null",
                                               "[]",
                                               "{}",
                                               "\"\"",
                                               "\"x\"",
                                               "[1,2,3]",
                                               "[[0,0,0]]",
                                               "\"fr\\nction\"",
                                               "\"\\u0000\"",
                                               "{\"a\":1}",
                                               "[1e308,1e308,1e308]",
                                               "[0,0]"};

// Every JSON pointer in `j` (objects and arrays included).
void pointers(const json& j, const json::json_pointer& at, std::vector<json::json_pointer>& out) {
  out.push_back(at);
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) pointers(it.value(), at / it.key(), out);
  else if (j.is_array())
    for (std::size_t k = 0; k < j.size(); ++k) pointers(j[k], at / k, out);
}

// A structural mutation of a JSON document, written as text (a raw token may be one that JSON
// cannot hold as a double, e.g. 1e999, or a big integer).
std::string mutateJson(json j, Rng& rng) {
  std::vector<json::json_pointer> all;
  pointers(j, json::json_pointer(), all);
  const json::json_pointer target = all[pick(rng, all.size())];
  const std::string marker = "\"@@MUTATION@@\"";
  const int op = static_cast<int>(pick(rng, 7));
  std::string raw;
  if (op <= 2) {
    raw = kNumberTokens[pick(rng, kNumberTokens.size())];
  } else if (op == 3) {
    raw = kOtherTokens[pick(rng, kOtherTokens.size())];
  } else if (op == 4 && !target.empty()) {  // remove a member or element
    json& parent = j.at(target.parent_pointer());
    if (parent.is_object())
      parent.erase(target.back());
    else if (parent.is_array())
      parent.erase(static_cast<std::size_t>(std::stoul(target.back())));
    return j.dump(1);
  } else if (op == 5) {  // an unknown key in an object
    json::json_pointer at = target;
    while (!j.at(at).is_object() && !at.empty()) at = at.parent_pointer();
    if (j.at(at).is_object()) j.at(at)["unexpected_key"] = 1;
    return j.dump(1);
  } else {  // scale a number
    if (j.at(target).is_number())
      j.at(target) = j.at(target).get<double>() * (chance(rng, 0.5) ? 1e6 : -1e-6);
    return j.dump(1);
  }
  j.at(target) = "@@MUTATION@@";
  std::string text = j.dump(1);
  text.replace(text.find(marker), marker.size(), raw);
  return text;
}

// A byte-level mutation: truncation, a stray byte, trailing bytes or a repeated key.
std::string mutateText(std::string text, Rng& rng) {
  static const std::vector<std::string> bytes = {
      std::string(1, '\0'), "\xff", "\n", "\"", "{", "]", ",", "\xc3\x28", "\xed\xa0\x80", "1e999"};
  switch (pick(rng, 4)) {
    case 0:
      return text.substr(0, pick(rng, text.size() + 1));
    case 1:
      return text.insert(pick(rng, text.size() + 1), bytes[pick(rng, bytes.size())]);
    case 2:
      return text + (chance(rng, 0.5) ? std::string("x") : std::string(1, '\0'));
    default: {
      const std::size_t brace = text.find('{'), quote = text.find('"', brace);
      const std::size_t colon = text.find(':', quote);
      if (brace == std::string::npos || quote == std::string::npos || colon == std::string::npos)
        return text + "}";
      return text.insert(brace + 1, text.substr(quote, colon - quote) + ": 0, ");
    }
  }
}

// ---- The inputs ----

std::string readFile(const std::string& path) {
  return omniplan::test::readText(path);
}

// A shipped file's JSON with its vehicle path absolute (the mutated copy lives elsewhere).
json shipped(const std::string& file) {
  json j = json::parse(readFile(file));
  if (j.is_object() && j.contains("vehicle") && j["vehicle"].is_string())
    j["vehicle"] = (fs::path(file).parent_path() / j["vehicle"].get<std::string>())
                       .lexically_normal()
                       .string();
  return j;
}

struct Inputs {
  std::vector<std::string> vehicles, maps, scenarios, paths, trajectories, logs;
};

Inputs shippedInputs() {
  Inputs in;
  in.vehicles = {kSource + "/maps/vehicles/paper_symmetric.json",
                 kSource + "/maps/vehicles/paper_mecanum.json"};
  for (const char* m : {"corridor", "open_field", "pillar", "slalom", "hairpin", "cluttered"})
    in.maps.push_back(kSource + "/maps/" + m + ".json");
  in.scenarios = {kSource + "/benchmarks/paper/example1.json",
                  kSource + "/benchmarks/paper/example2.json"};
  in.paths = {kSource + "/maps/paths/s_curve.json"};
  in.trajectories = {kSource + "/tests/fuzz/seeds/trajectory_open_field.json"};
  in.logs = {kSource + "/benchmarks/results/results.corridor.log",
             kSource + "/benchmarks/results/results.pillar.log"};
  return in;
}

struct Case {
  std::string subcommand;
  std::string arguments;     // after the program name, quoted
  std::string output;        // an output file that exists before the run ("" none)
  bool finite_input = true;  // no inf/nan given on the command line
};

class CaseMaker {
 public:
  CaseMaker(const Inputs& inputs, const fs::path& folder) : in_(inputs), folder_(folder) {}

  Case make(std::size_t index, Rng& rng) {
    static const std::vector<std::string> commands = {"vehicle", "reactions", "simulate", "plan",
                                                      "circle",  "profile",   "bench"};
    Case c;
    c.subcommand = commands[index % commands.size()];
    output_ = (folder_ / ("out_" + std::to_string(index) + ".txt")).string();
    std::vector<std::string> args = {c.subcommand};
    if (c.subcommand == "vehicle") {
      args.push_back(file(in_.vehicles, rng));
      if (chance(rng, 0.5)) args.push_back("--json");
    } else if (c.subcommand == "reactions") {
      args.push_back(file(in_.vehicles, rng));
      args.insert(args.end(), {"--v", vector(rng, "0.3,-0.2,0.1"), "--u", vector(rng, "10,-5,3")});
      if (chance(rng, 0.3)) args.insert(args.end(), {"--margin", value(rng, "1")});
      if (chance(rng, 0.5)) args.push_back("--json");
    } else if (c.subcommand == "simulate") {
      args.push_back(file(in_.scenarios, rng));
      args.insert(args.end(), {"--samples", output_});
      c.output = output_;
      if (chance(rng, 0.2)) args.insert(args.end(), {"--margin", value(rng, "0.5")});
      if (chance(rng, 0.2)) args.insert(args.end(), {"--duration", value(rng, "1")});
      if (chance(rng, 0.3)) args.push_back("--json");
    } else if (c.subcommand == "plan") {
      args.push_back(file(in_.maps, rng));
      args.insert(args.end(),
                  {"--quiet", "--no-refine", "--max-iterations", value(rng, "60", 0.1),
                   "--time-limit", value(rng, "5", 0.1), "--out", output_, "--report", ""});
      c.output = output_;
      if (chance(rng, 0.2)) args.insert(args.end(), {"--seed", value(rng, "2")});
      if (chance(rng, 0.1)) args.insert(args.end(), {"--planner", word(rng, "RRT")});
      if (chance(rng, 0.1)) args.insert(args.end(), {"--nodes", value(rng, "20")});
      if (chance(rng, 0.3)) args.push_back("--json");
    } else if (c.subcommand == "circle") {
      if (chance(rng, 0.7)) args.push_back(file(in_.vehicles, rng));
      args.insert(args.end(), {"--radius", value(rng, "1")});
      if (chance(rng, 0.3)) args.insert(args.end(), {"--heading", word(rng, "fixed")});
      if (chance(rng, 0.2)) args.insert(args.end(), {"--friction", value(rng, "0.5")});
      if (chance(rng, 0.2)) args.insert(args.end(), {"--margin", value(rng, "1")});
      if (chance(rng, 0.2)) args.insert(args.end(), {"--voltage-limit", value(rng, "24")});
      if (chance(rng, 0.2)) args.insert(args.end(), {"--laps", value(rng, "0.5")});
      if (chance(rng, 0.1)) args.insert(args.end(), {"--samples", value(rng, "200")});
      if (chance(rng, 0.1)) args.insert(args.end(), {"--knot-interval", value(rng, "0.01")});
      args.insert(args.end(), {"--out", output_});
      c.output = output_;
      if (chance(rng, 0.3)) args.push_back("--json");
    } else if (c.subcommand == "profile") {
      args.push_back(chance(rng, 0.7) ? file(in_.paths, rng) : file(in_.trajectories, rng));
      if (chance(rng, 0.2)) args.insert(args.end(), {"--voltage-limit", value(rng, "24")});
      if (chance(rng, 0.2)) args.insert(args.end(), {"--margin", value(rng, "1")});
      if (chance(rng, 0.2)) args.insert(args.end(), {"--friction", value(rng, "0.5")});
      args.insert(args.end(), {"--out", output_});
      c.output = output_;
      if (chance(rng, 0.3)) args.push_back("--json");
    } else {  // bench: mostly --merge of (mutated) logs; runs only with a (mutated) map
      if (chance(rng, 0.7)) {
        args.insert(args.end(), {"--merge", file(in_.logs, rng)});
      } else {
        args.push_back(file(in_.maps, rng));
        args.insert(args.end(),
                    {"--planners", word(rng, "SST"), "--runs", value(rng, "1", 0.6), "--time-limit",
                     value(rng, "0.5", 0.6), "--plan-args", "--no-refine --max-iterations 30"});
      }
      args.insert(args.end(), {"--out", output_ + ".log"});
      c.output = output_ + ".log";
    }
    if (chance(rng, 0.03)) args.insert(args.begin() + 1, "--no-such-option");
    for (const std::string& a : args) {
      c.arguments += quoted(a) + " ";
      if (hasNonFinite(a)) c.finite_input = false;
    }
    return c;
  }

 private:
  // A shipped file, or (mostly) a mutated copy of one.
  std::string file(const std::vector<std::string>& choices, Rng& rng) {
    const std::string& base = choices[pick(rng, choices.size())];
    if (chance(rng, 0.15)) return base;
    if (chance(rng, 0.02)) return (folder_ / "no such file.json").string();
    if (chance(rng, 0.02)) return folder_.string();  // a folder given as a file
    std::string text;
    if (base.size() > 4 && base.substr(base.size() - 4) == ".log") {
      text = mutateText(readFile(base), rng);
    } else {
      const json j = shipped(base);
      text = chance(rng, 0.75) ? mutateJson(j, rng) : mutateText(j.dump(1), rng);
      if (chance(rng, 0.2))
        text = mutateJson(json::parse(text, nullptr, false).is_discarded()
                              ? j
                              : json::parse(text, nullptr, false),
                          rng);
    }
    const fs::path path =
        folder_ / ("in_" + std::to_string(counter_++) + fs::path(base).extension().string());
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }

  // An option value: the good one, or (with probability p) a bad one.
  static std::string value(Rng& rng, const std::string& good, double p = 0.5) {
    static const std::vector<std::string> bad = {
        "-1",   "0",   "1e-300",       "1e300",      "1e308", "-1e308",
        "nan",  "inf", "-inf",         "abc",        "",      "18446744073709551616",
        "0x10", "1,2", "\xff",         "2000000000", "1e-12", "1e9",
        "3.5",  "-0",  "\xef\xbc\x91", "1\n2"};
    return chance(rng, p) ? bad[pick(rng, bad.size())] : good;
  }
  static std::string word(Rng& rng, const std::string& good) {
    static const std::vector<std::string> bad = {"", "sst", "NOPE", "SST,SST", "\xff", "a\nb"};
    return chance(rng, 0.3) ? bad[pick(rng, bad.size())] : good;
  }
  static std::string vector(Rng& rng, const std::string& good) {
    static const std::vector<std::string> bad = {
        "1e308,1e308,1e308", "0,0",   "0,0,0,0", "nan,0,0", "1e3,-1e3,1e3",
        "1e4,1e4,1e4",       "a,b,c", "",        "0;0;0",   "1e-300,0,0",
        "0,0,1e300"};
    return chance(rng, 0.4) ? bad[pick(rng, bad.size())] : good;
  }

  const Inputs& in_;
  fs::path folder_;
  std::string output_;
  std::size_t counter_ = 0;
};

struct Outcome {
  int exit_code = -1;  // 128 + signal when killed; 124 when the timeout stopped it
  std::string out, err;
};

Outcome run(const Case& c, const fs::path& folder) {
  const fs::path out = folder / "stdout", err = folder / "stderr";
  // OMNIPLAN_PROPERTY_CLI: another copy of the program (a long run beside a rebuild).
  const char* cli = std::getenv("OMNIPLAN_PROPERTY_CLI");
  const std::string command = "cd " + quoted(folder.string()) + " && timeout -k 5 " +
                              std::to_string(kCaseTimeout) + " " +
                              quoted(cli ? cli : OMNIPLAN_CLI) + " " + c.arguments + " >" +
                              quoted(out.string()) + " 2>" + quoted(err.string()) + " </dev/null";
  const int status = std::system(command.c_str());
  Outcome o;
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.out = readFile(out.string());
  o.err = readFile(err.string());
  return o;
}

// "" when the case holds every property, else what broke.
std::string violation(const Case& c, const Outcome& o, const std::string& output_before) {
  if (o.exit_code == 124 || o.exit_code == 137) return "hang (timeout)";
  if (o.exit_code > 4) return "exit code " + std::to_string(o.exit_code) + " (signal or crash)";
  if (!validUtf8(o.out) || !validUtf8(o.err)) return "output is not valid UTF-8";
  if (c.finite_input && hasNonFinite(o.out)) return "nan/inf on stdout";
  if (o.exit_code == 1 || o.exit_code == 2) {
    const std::string field = messageField(o.err);
    if (field.empty()) return "message not one line with a field path";
    if (field == "error") return "message without a field path (omniplan: error: …)";
  }
  if (o.exit_code == 3 || o.exit_code == 4) {
    if (o.err.empty() || o.err.back() != '\n') return "no message for exit 3/4";
    std::size_t start = 0;
    while (start < o.err.size()) {
      const std::size_t end = o.err.find('\n', start);
      if (o.err.compare(start, 8, "omniplan") != 0) return "a line not from omniplan on stderr";
      start = end + 1;
    }
  }
  if (!c.output.empty()) {
    const std::string after = fs::exists(c.output) ? readFile(c.output) : "<missing>";
    if (o.exit_code != 0 && after != output_before) return "a failed run replaced its output";
    if (o.exit_code == 0 && c.finite_input && hasNonFinite(after) &&
        c.subcommand != "bench")  // a log holds nan for a run without a solution
      return "nan/inf in the output file";
  }
  return "";
}

}  // namespace

TEST_CASE("mutated files and command lines through omniplan keep every property",
          "[cli][property]") {
  // Each case has its own generator (seeded by its index), so a run can be split into slices:
  // OMNIPLAN_PROPERTY_FIRST=2500 OMNIPLAN_PROPERTY_CASES=2500 runs cases 2500..4999.
  const char* env = std::getenv("OMNIPLAN_PROPERTY_CASES");
  const char* first_env = std::getenv("OMNIPLAN_PROPERTY_FIRST");
  const std::size_t cases = env ? std::stoul(env) : 200;
  const std::size_t first = first_env ? std::stoul(first_env) : 0;
  const fs::path folder = omniplan::test::temporaryPath("omniplan_property", "");
  fs::create_directories(folder);
  const Inputs inputs = shippedInputs();
  CaseMaker maker(inputs, folder);
  std::map<std::string, std::map<int, int>> exits;  // subcommand -> exit code -> count
  std::vector<std::string> failures;
  for (std::size_t k = first; k < first + cases; ++k) {
    Rng rng(20261217 + k);
    const Case c = maker.make(k, rng);
    const std::string before = "existing output " + std::to_string(k) + "\n";
    if (!c.output.empty()) std::ofstream(c.output) << before;
    const Outcome o = run(c, folder);
    ++exits[c.subcommand][o.exit_code];
    const std::string broken = violation(c, o, before);
    if (!broken.empty() && failures.size() < 20)
      failures.push_back("case " + std::to_string(k) + ": " + broken + "\n  omniplan " +
                         c.arguments + "\n  exit " + std::to_string(o.exit_code) +
                         ", stderr: " + o.err.substr(0, 600));
    if (!broken.empty() && failures.size() >= 20) break;
  }
  std::string summary;
  for (const auto& [command, codes] : exits) {
    summary += command + ":";
    for (const auto& [code, n] : codes)
      summary += " exit " + std::to_string(code) + " x" + std::to_string(n);
    summary += "\n";
  }
  WARN(cases << " cases from " << first << "\n" << summary);
  for (const std::string& f : failures) UNSCOPED_INFO(f);
  CHECK(failures.empty());
  std::error_code ignored;
  fs::remove_all(folder, ignored);
}
