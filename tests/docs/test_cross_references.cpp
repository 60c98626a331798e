// Cross-references in the sources and the docs resolve. Scans every source, header, CMake,
// Python and Markdown file under the source root (build folders, out/ and dot folders skipped)
// for
//   - section references: a docs page followed by a section sign and a number, e.g. the model
//     page's section 6 (a heading numbered 6 must exist in that page);
//   - anchors written as a docs page with #anchor (a heading with that GitHub slug must exist);
//   - README section references: README or README.md followed by a quoted heading title;
//   - Markdown links in Markdown files, [text](target) with a local target: the file must
//     exist, and an #anchor must match a heading's GitHub slug;
// and fails on any reference to the retired spec (the word spec and a section sign, or the
// spec's folder in the shared tree outside the repository). The unit cases below run the same
// checker on in-memory texts, so they show that a broken reference is detected.
//
// The example references in this file are split across string literals so that the scan of
// this very file does not see them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kSection = "\xC2\xA7";  // the section sign, U+00A7, in UTF-8

// ---- GitHub-style heading slugs ----

// Decodes one UTF-8 code point at s[i], advancing i; malformed bytes decode as themselves.
char32_t nextCodePoint(const std::string& s, std::size_t& i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  int extra = c >= 0xF0 ? 3 : c >= 0xE0 ? 2 : c >= 0xC0 ? 1 : 0;
  if (i + extra >= s.size() + (extra ? 0 : 1)) extra = 0;
  char32_t cp = extra == 0 ? c : extra == 1 ? (c & 0x1F) : extra == 2 ? (c & 0x0F) : (c & 0x07);
  for (int k = 1; k <= extra; ++k) cp = (cp << 6) | (byte(i + k) & 0x3F);
  i += 1 + extra;
  return cp;
}

void appendUtf8(std::string& out, char32_t cp) {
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

// Punctuation and symbols that GitHub drops from a slug (the ranges that occur in this
// project's headings: Latin-1 punctuation, ×, ÷, general punctuation, arrows, maths).
bool isDroppedSymbol(char32_t cp) {
  return (cp >= 0xA0 && cp <= 0xBF) || cp == 0xD7 || cp == 0xF7 || (cp >= 0x2000 && cp <= 0x2BFF) ||
         (cp >= 0x2E00 && cp <= 0x2E7F) || (cp >= 0x3000 && cp <= 0x303F);
}

char32_t lowerCase(char32_t cp) {
  if (cp >= 'A' && cp <= 'Z') return cp + 32;
  if (cp >= 0xC0 && cp <= 0xDE && cp != 0xD7) return cp + 32;     // Latin-1 capitals
  if (cp >= 0x391 && cp <= 0x3A9 && cp != 0x3A2) return cp + 32;  // Greek capitals
  return cp;
}

// Heading text as GitHub renders it: inline links reduced to their text.
std::string headingText(const std::string& raw) {
  static const std::regex link(R"(\[([^\]]*)\]\([^)]*\))");
  return std::regex_replace(raw, link, "$1");
}

// GitHub's anchor for a heading: lower case; letters, digits, '-', '_' kept; spaces become
// '-'; other punctuation dropped.
std::string slugOf(const std::string& heading) {
  const std::string text = headingText(heading);
  std::string slug;
  for (std::size_t i = 0; i < text.size();) {
    const char32_t cp = lowerCase(nextCodePoint(text, i));
    if (cp < 0x80) {
      const char c = static_cast<char>(cp);
      if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_') {
        slug += c;
      } else if (c == ' ') {
        slug += '-';
      }
    } else if (!isDroppedSymbol(cp)) {
      appendUtf8(slug, cp);
    }
  }
  return slug;
}

// ---- Markdown headings ----

struct Headings {
  std::set<std::string> slugs;  // with GitHub's -1, -2 suffixes for repeated headings
  std::set<std::string>
      sections;  // leading numbers: "6" for "## 6. Title", "6.1" for "### 6.1 Title"
  std::vector<std::string> titles;  // heading text with backticks removed
};

// Heading lines outside fenced code blocks.
Headings headingsOf(const std::string& markdown) {
  static const std::regex heading(R"(^#{1,6}[ \t]+(.*?)[ \t#]*$)");
  static const std::regex number(R"(^(\d+(?:\.\d+)*)\.?(?:[ \t]|$))");
  Headings h;
  std::map<std::string, int> seen;
  std::istringstream in(markdown);
  std::string line;
  bool fenced = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("```", 0) == 0 || line.rfind("~~~", 0) == 0) {
      fenced = !fenced;
      continue;
    }
    std::smatch m;
    if (fenced || !std::regex_match(line, m, heading)) continue;
    const std::string text = m[1];
    const std::string base = slugOf(text);
    const int n = seen[base]++;
    h.slugs.insert(n == 0 ? base : base + "-" + std::to_string(n));
    std::smatch num;
    if (std::regex_search(text, num, number)) h.sections.insert(num[1]);
    std::string title;
    for (char c : text)
      if (c != '`') title += c;
    h.titles.push_back(title);
  }
  return h;
}

// A README section reference names a heading by its title, or by the start of it: the README
// heading "Report (--report FILE.svg)" answers to the title "Report".
bool hasTitle(const Headings& h, const std::string& title) {
  return std::any_of(h.titles.begin(), h.titles.end(), [&](const std::string& t) {
    if (t.rfind(title, 0) != 0) return false;
    if (t.size() == title.size()) return true;
    const char next = t[title.size()];
    return next == ' ' || next == '(' || next == ':' || next == ',';
  });
}

// ---- The files: on disk, or in memory for the unit cases ----

class Files {
 public:
  explicit Files(fs::path root) : root_(std::move(root)) {}
  explicit Files(std::map<std::string, std::string> memory) : memory_(std::move(memory)) {}

  bool exists(const std::string& rel) const {
    if (!root_.empty()) return fs::exists(root_ / rel);
    if (rel.empty() || rel == ".") return true;
    if (memory_.count(rel)) return true;
    const std::string dir = rel.back() == '/' ? rel : rel + "/";
    return std::any_of(memory_.begin(), memory_.end(),
                       [&](const auto& f) { return f.first.rfind(dir, 0) == 0; });
  }

  std::optional<std::string> read(const std::string& rel) const {
    if (root_.empty()) {
      const auto it = memory_.find(rel);
      if (it == memory_.end()) return std::nullopt;
      return it->second;
    }
    std::ifstream in(root_ / rel, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }

  const Headings& headings(const std::string& rel) const {
    auto it = cache_.find(rel);
    if (it == cache_.end()) it = cache_.emplace(rel, headingsOf(read(rel).value_or(""))).first;
    return it->second;
  }

 private:
  fs::path root_;
  std::map<std::string, std::string> memory_;
  mutable std::map<std::string, Headings> cache_;
};

bool isMarkdown(const std::string& path) {
  return path.size() > 3 && path.compare(path.size() - 3, 3, ".md") == 0;
}

// "a/b/../c" → "a/c"; a path that leaves the root stays as it is (and then does not exist).
std::string normalise(const fs::path& p) {
  std::string s = p.lexically_normal().generic_string();
  if (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

// ---- The checker ----

struct Problem {
  std::string file;
  int line;
  std::string message;
};

std::string describe(const std::vector<Problem>& problems) {
  std::ostringstream out;
  for (const auto& p : problems) out << p.file << ":" << p.line << ": " << p.message << "\n";
  return out.str();
}

class Checker {
 public:
  explicit Checker(const Files& files) : files_(files) {}

  std::vector<Problem> check(const std::string& path, const std::string& text) const {
    std::vector<Problem> problems;
    std::istringstream in(text);
    std::string line;
    int number = 0;
    bool fenced = false;
    while (std::getline(in, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      const auto report = [&](const std::string& message) {
        problems.push_back({path, number, message});
      };
      const bool markdown = isMarkdown(path);
      if (markdown && (line.rfind("```", 0) == 0 || line.rfind("~~~", 0) == 0)) fenced = !fenced;
      checkRetiredSpec(line, report);
      // In Markdown a link's target is checked as a link (relative to the file), not as text.
      static const std::regex link_target(R"re(\]\([^)\s]*\))re");
      checkDocsReferences(markdown ? std::regex_replace(line, link_target, "]()") : line, report);
      checkReadmeReferences(line, report);
      if (markdown && !fenced) checkMarkdownLinks(path, line, report);
    }
    return problems;
  }

 private:
  template <class Report>
  void checkRetiredSpec(const std::string& line, Report& report) const {
    if (line.find("spec " + kSection) != std::string::npos)
      report("cites the retired spec by section; cite docs/model.md and its section instead");
    if (line.find("shared/"
                  "spec") != std::string::npos)
      report("cites a file outside the repository (the shared spec folder)");
  }

  // docs/<page>.md, optionally followed by a section list or an #anchor.
  template <class Report>
  void checkDocsReferences(const std::string& line, Report& report) const {
    static const std::regex ref(
        R"((^|[^A-Za-z0-9_./-])(docs/[A-Za-z0-9_./-]*[A-Za-z0-9_-]\.md)(#[A-Za-z0-9_-]+)?)");
    static const std::regex first("^[ \\t]*" + kSection + "[ \\t]*(\\d+(?:\\.\\d+)*)");
    static const std::regex more("^[ \\t]*(?:,|\xE2\x80\x93|-|and|to|or)[ \\t]*" + kSection +
                                 "[ \\t]*(\\d+(?:\\.\\d+)*)");
    for (auto it = std::sregex_iterator(line.begin(), line.end(), ref);
         it != std::sregex_iterator(); ++it) {
      const std::string page = normalise((*it)[2].str());
      if (!files_.exists(page)) {
        report("no such file: " + page);
        continue;
      }
      const Headings& h = files_.headings(page);
      if ((*it)[3].matched) {
        const std::string anchor = (*it)[3].str().substr(1);
        if (!h.slugs.count(anchor)) report(page + "#" + anchor + ": no heading with this anchor");
        continue;
      }
      std::string rest = line.substr((*it).position() + (*it).length());
      std::smatch m;
      if (!std::regex_search(rest, m, first)) continue;
      do {
        const std::string section = m[1];
        if (!h.sections.count(section))
          report(page + " " + kSection + section + ": no heading numbered " + section);
        rest = m.suffix().str();
      } while (std::regex_search(rest, m, more));
    }
  }

  // The top-level README: a section named by its quoted title, or an anchor after a hash sign.
  template <class Report>
  void checkReadmeReferences(const std::string& line, Report& report) const {
    static const std::regex title(
        R"re((^|[^A-Za-z0-9_/.-])README(\.md)?[ \t]*,?[ \t]*"([A-Za-z`][^"]*)")re");
    static const std::regex anchor(R"((^|[^A-Za-z0-9_/.-])README\.md#([A-Za-z0-9_-]+))");
    for (auto it = std::sregex_iterator(line.begin(), line.end(), title);
         it != std::sregex_iterator(); ++it) {
      const std::string wanted = (*it)[3];
      if (!files_.exists("README.md")) {
        report("no README.md for the section \"" + wanted + "\"");
      } else if (!hasTitle(files_.headings("README.md"), wanted)) {
        report("README.md has no section \"" + wanted + "\"");
      }
    }
    for (auto it = std::sregex_iterator(line.begin(), line.end(), anchor);
         it != std::sregex_iterator(); ++it) {
      const std::string a = (*it)[2];
      if (!files_.headings("README.md").slugs.count(a))
        report("README.md#" + a + ": no heading with this anchor");
    }
  }

  // [text](target) with a local target, relative to the Markdown file's folder.
  template <class Report>
  void checkMarkdownLinks(const std::string& path, const std::string& line, Report& report) const {
    static const std::regex link(R"(\[[^\]]*\]\(([^)\s]+)(?:[ \t]+"[^"]*")?\))");
    for (auto it = std::sregex_iterator(line.begin(), line.end(), link);
         it != std::sregex_iterator(); ++it) {
      const std::string target = (*it)[1];
      if (target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0) continue;
      const auto hash = target.find('#');
      const std::string file_part = target.substr(0, hash);
      const std::string anchor = hash == std::string::npos ? "" : target.substr(hash + 1);
      const std::string resolved =
          file_part.empty() ? path : normalise(fs::path(path).parent_path() / file_part);
      if (resolved.rfind("..", 0) == 0 || !files_.exists(resolved)) {
        report("link to a missing file: " + target);
        continue;
      }
      if (!anchor.empty() && isMarkdown(resolved) && !files_.headings(resolved).slugs.count(anchor))
        report("link " + target + ": no heading with the anchor #" + anchor + " in " + resolved);
    }
  }

  const Files& files_;
};

// ---- The repository's files ----

bool isScanned(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name == "CMakeLists.txt") return true;
  for (const char* ext : {".cpp", ".hpp", ".h", ".cmake", ".in", ".py", ".md"}) {
    const std::string e = ext;
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0)
      return true;
  }
  return false;
}

bool isSkippedFolder(const fs::path& rel) {
  const std::string name = rel.filename().string();
  if (!name.empty() && name[0] == '.') return true;  // .git, .cache, .ci, editors
  const bool top = rel.parent_path().empty();
  return top && (name.rfind("build", 0) == 0 || name == "out");
}

std::vector<std::string> scannedFiles(const fs::path& root) {
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const fs::path rel = fs::relative(it->path(), root);
    if (it->is_directory()) {
      if (isSkippedFolder(rel)) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && isScanned(rel)) files.push_back(rel.generic_string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// An in-memory project for the unit cases.
const std::map<std::string, std::string> kMemory = {
    {"README.md", "# demo\n\n## Layout\n\n## Report (`--report FILE.svg`)\n"},
    {"docs/model.md", "# Model\n\n## 1. Geometry\n\n## 6. The symmetric omnivehicle (paper " +
                          kSection +
                          "4)\n\n### 6.1 Closed forms\n\n```\n## 9. not a heading: fenced\n```\n"},
    {"docs/formats.md", "# Formats\n\n## 2. Map file\n\n## 2. Map file\n"},
    {"maps/schema/map.schema.json", "{}"},
};

std::vector<Problem> checkText(const std::string& path, const std::string& text) {
  static const Files files(kMemory);
  return Checker(files).check(path, text);
}

}  // namespace

TEST_CASE("slugs follow GitHub's rules", "[docs]") {
  CHECK(slugOf("6. The symmetric omnivehicle (paper " + kSection + "4)") ==
        "6-the-symmetric-omnivehicle-paper-4");
  CHECK(slugOf("7.4 `omniplan plan --json`") == "74-omniplan-plan---json");
  CHECK(slugOf("perf_profile") == "perf_profile");
  CHECK(slugOf("8. The paper's examples") == "8-the-papers-examples");
  CHECK(slugOf("Theorems 2\xE2\x80\x93"
               "4") == "theorems-24");  // en dash dropped
  CHECK(slugOf("See [the map](maps/x.md)") == "see-the-map");
}

TEST_CASE("headings give section numbers, slugs with suffixes, and skip fenced code", "[docs]") {
  const Headings h = headingsOf(kMemory.at("docs/model.md"));
  CHECK(h.sections == std::set<std::string>{"1", "6", "6.1"});
  const Headings f = headingsOf(kMemory.at("docs/formats.md"));
  CHECK(f.slugs == std::set<std::string>{"formats", "2-map-file", "2-map-file-1"});
}

TEST_CASE("good references in memory pass", "[docs]") {
  const std::string text =
      "// see docs/"
      "model.md " +
      kSection +
      "6 and docs/"
      "model.md " +
      kSection + "1, " + kSection +
      "6.1\n"
      "// docs/"
      "formats.md#2-map-file-1, README \"Report\", README.md \"Layout\"\n";
  const auto problems = checkText("src/a.cpp", text);
  INFO(describe(problems));
  CHECK(problems.empty());
  const std::string md =
      "[map](docs/formats.md#2-map-file) [schema](maps/schema/map.schema.json) [up](#demo) "
      "[web](https://example.org/x.md#nope)\n";
  CHECK(checkText("README.md", md).empty());
  CHECK(checkText("docs/"
                  "x.md",
                  "[model](model.md#1-geometry) [s](../maps/schema/)\n")
            .empty());
}

TEST_CASE("a broken reference is detected", "[docs]") {
  // A section that no heading carries (9 is only inside a fenced block).
  auto p = checkText("src/a.cpp",
                     "// docs/"
                     "model.md " +
                         kSection + "9\n");
  REQUIRE(p.size() == 1);
  CHECK(p[0].line == 1);
  // The second section of a list.
  CHECK(checkText("a.hpp",
                  "// docs/"
                  "model.md " +
                      kSection + "1\xE2\x80\x93" + kSection + "7\n")
            .size() == 1);
  // A page that does not exist.
  CHECK(checkText("a.hpp",
                  "// docs/"
                  "nosuch.md " +
                      kSection + "1\n")
            .size() == 1);
  // An anchor that no heading has.
  CHECK(checkText("a.hpp",
                  "// docs/"
                  "formats.md#3-path-file\n")
            .size() == 1);
  // A README section that does not exist.
  CHECK(checkText("a.hpp",
                  "// README \""
                  "Circle profiles\"\n")
            .size() == 1);
  // Markdown links: a missing file, a missing anchor, a path outside the root.
  CHECK(checkText("README.md",
                  "[x](docs/"
                  "nosuch.md)\n")
            .size() == 1);
  CHECK(checkText("docs/"
                  "y.md",
                  "[x](model.md#6-symmetric)\n")
            .size() == 1);
  CHECK(checkText("docs/"
                  "y.md",
                  "[x](../../outside.md)\n")
            .size() == 1);
  CHECK(checkText("README.md", "[x](#no-such-heading)\n").size() == 1);
  // Links inside fenced code are not links.
  CHECK(checkText("README.md", "```\n[x](nosuch/file.md)\n```\n").empty());
}

TEST_CASE("the retired spec is not cited", "[docs]") {
  CHECK(checkText("a.cpp", "// (spec " + kSection + "4)\n").size() == 1);
  CHECK(checkText("a.md",
                  "see ../shared/"
                  "spec/model.md\n")
            .size() == 1);
}

TEST_CASE("every cross-reference in the repository resolves", "[docs]") {
  const fs::path root = OMNIPLAN_SOURCE_DIR;
  REQUIRE(fs::exists(root / "README.md"));
  const Files files(root);
  const Checker checker(files);
  const auto paths = scannedFiles(root);
  REQUIRE(std::count(paths.begin(), paths.end(), "docs/model.md") == 1);
  REQUIRE(std::count(paths.begin(), paths.end(), "dynamics/src/vehicle.cpp") == 1);
  std::vector<Problem> problems;
  for (const auto& path : paths) {
    const auto found = checker.check(path, files.read(path).value_or(""));
    problems.insert(problems.end(), found.begin(), found.end());
  }
  INFO(paths.size() << " files scanned\n" << describe(problems));
  CHECK(problems.empty());
}
