// map_server occupancy grids (docs/grids.md): small PGM and PNG images written by hand
// (the PNGs with zlib alone, not libpng), checked cell by cell against values worked out from
// nav2's map_server formulas; every refused file names its key; the shipped maps/grid/ maps,
// against pixel counts and cells read from the PGMs independently (python3).
#include <zlib.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "omniplan/core/occupancy_grid_io.hpp"
#include "test_support/run_cli.hpp"

using namespace omniplan;
namespace fs = std::filesystem;

namespace {

// A scratch folder, removed with its files when the test case ends.
class Scratch {
 public:
  Scratch() : dir_(test::temporaryPath("omniplan_grid", "")) { fs::create_directories(dir_); }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& bytes) const {
    fs::create_directories((dir_ / name).parent_path());
    std::ofstream(dir_ / name, std::ios::binary) << bytes;
    return path(name);
  }

 private:
  fs::path dir_;
};

const std::string kRemove = "(remove)";

// A map_server YAML file, as map_saver writes one, with keys changed, added or (kRemove) left out.
std::string yaml(const std::map<std::string, std::string>& changes = {}) {
  std::vector<std::pair<std::string, std::string>> keys = {
      {"image", "image.pgm"}, {"resolution", "0.05"},      {"origin", "[1.5, -2, 0]"},
      {"negate", "0"},        {"occupied_thresh", "0.65"}, {"free_thresh", "0.196"}};
  for (const auto& [key, value] : changes) {
    bool found = false;
    for (auto& entry : keys)
      if (entry.first == key) entry.second = value, found = true;
    if (!found) keys.emplace_back(key, value);
  }
  std::string text;
  for (const auto& [key, value] : keys)
    if (value != kRemove) text += key + ": " + value + "\n";
  return text;
}

// A binary PGM with a comment in its header; samples row by row from the top.
std::string pgm5(int width, int height, int maxval, const std::vector<int>& samples) {
  std::string out = "P5\n# CREATOR: test\n" + std::to_string(width) + " " + std::to_string(height) +
                    "\n" + std::to_string(maxval) + "\n";
  for (int v : samples) {
    if (maxval > 255) out += static_cast<char>(v >> 8);
    out += static_cast<char>(v & 0xFF);
  }
  return out;
}

std::string be32(std::uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>((v >> 16) & 0xFF),
          static_cast<char>((v >> 8) & 0xFF), static_cast<char>(v & 0xFF)};
}

std::string pngChunk(const std::string& type, const std::string& data) {
  const std::string body = type + data;
  const uLong crc = crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()));
  return be32(std::uint32_t(data.size())) + body + be32(std::uint32_t(crc));
}

// A PNG (no interlace): color type 0 gray, 2 RGB, 3 palette, 4 gray + alpha, 6 RGBA; `samples`
// row by row from the top, channel by channel; `before_idat` holds PLTE / tRNS chunks.
std::string png(int width, int height, int depth, int color, const std::vector<int>& samples,
                const std::string& before_idat = "") {
  const int channels = color == 2 ? 3 : color == 4 ? 2 : color == 6 ? 4 : 1;
  std::string raw;
  std::size_t k = 0;
  for (int r = 0; r < height; ++r) {
    raw += '\0';  // filter: none
    std::string row;
    int bits = 0, acc = 0;
    for (int s = 0; s < width * channels; ++s, ++k) {
      const int v = samples.at(k);
      if (depth == 16) {
        row += static_cast<char>(v >> 8);
        row += static_cast<char>(v & 0xFF);
      } else if (depth == 8) {
        row += static_cast<char>(v);
      } else {  // 1, 2, 4 bits, most significant first
        acc = (acc << depth) | v;
        bits += depth;
        if (bits == 8) row += static_cast<char>(acc), bits = 0, acc = 0;
      }
    }
    if (bits > 0) row += static_cast<char>(acc << (8 - bits));
    raw += row;
  }
  uLongf size = compressBound(uLong(raw.size()));
  std::string z(size, '\0');
  REQUIRE(compress2(reinterpret_cast<Bytef*>(&z[0]), &size,
                    reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size()), 9) == Z_OK);
  z.resize(size);
  const std::string ihdr = be32(std::uint32_t(width)) + be32(std::uint32_t(height)) +
                           static_cast<char>(depth) + static_cast<char>(color) +
                           std::string(3, '\0');
  return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + before_idat +
         pngChunk("IDAT", z) + pngChunk("IEND", "");
}

OccupancyGrid load(const std::string& yaml_text, const std::string& image_name,
                   const std::string& image, const GridLoadLimits& limits = {}) {
  Scratch scratch;
  scratch.write(image_name, image);
  return loadOccupancyGrid(scratch.write("map.yaml", yaml_text), limits);
}

// The InputError of a load (FAIL when it loads).
InputError loadError(const std::string& yaml_text, const std::string& image_name,
                     const std::string& image, const GridLoadLimits& limits = {}) {
  try {
    load(yaml_text, image_name, image, limits);
  } catch (const InputError& e) {
    return e;
  }
  FAIL("loaded without an error: " << yaml_text);
  throw std::logic_error("unreachable");
}

// The cells in the image's order: its top row (the grid's row height - 1) first.
std::vector<int> imageOrder(const OccupancyGrid& grid) {
  std::vector<int> cells;
  for (int row = grid.height - 1; row >= 0; --row)
    for (int column = 0; column < grid.width; ++column) cells.push_back(grid.at(column, row));
  return cells;
}

long count(const OccupancyGrid& grid, int value) {
  return std::count(grid.data.begin(), grid.data.end(), static_cast<std::int8_t>(value));
}

// Pixels 0, 205, 254 (top row) and 255, 100, 51 (bottom row): occ = (255 - v) / 255 is 1,
// 0.196078, 0.00392 and 0, 0.608, 0.8.
const std::vector<int> kGray = {0, 205, 254, 255, 100, 51};

}  // namespace

TEST_CASE("trinary: occupied above occupied_thresh, free below free_thresh, row 0 at the bottom",
          "[grid]") {
  const OccupancyGrid grid = load(yaml(), "image.pgm", pgm5(3, 2, 255, kGray));
  REQUIRE(grid.width == 3);
  REQUIRE(grid.height == 2);
  REQUIRE(grid.resolution == 0.05);
  REQUIRE(grid.origin == Eigen::Vector2d(1.5, -2));
  REQUIRE(grid.data.size() == 6);
  // 205 gives occ 0.196078 >= free_thresh 0.196: unknown.
  CHECK(imageOrder(grid) == std::vector<int>{100, -1, 0, 0, -1, 100});
  // The image's bottom row is the grid's row 0.
  CHECK(grid.at(0, 0) == 0);
  CHECK(grid.at(2, 0) == 100);
  CHECK(grid.at(0, 1) == 100);
  CHECK(grid.data == std::vector<std::int8_t>{0, -1, 100, 100, -1, 0});
  CHECK_THROWS_AS(grid.at(3, 0), std::out_of_range);
  CHECK_THROWS_AS(grid.at(0, -1), std::out_of_range);
}

TEST_CASE("trinary compares strictly, on nav2's arithmetic", "[grid]") {
  // Black is occ = 1, not above occupied_thresh 1; white is occ = 0, not below free_thresh 0.
  CHECK(imageOrder(load(yaml({{"occupied_thresh", "1"}, {"free_thresh", "0"}}), "image.pgm",
                        pgm5(2, 1, 255, {0, 255}))) == std::vector<int>{-1, -1});
  // 51 gives exactly 0.8: not occupied at occupied_thresh 0.8 (ROS 1's header comment says >=).
  CHECK(load(yaml({{"occupied_thresh", "0.8"}, {"free_thresh", "0.25"}}), "image.pgm",
             pgm5(1, 1, 255, {51}))
            .at(0, 0) == -1);
  // 204 gives 1 - 0.8 = 0.19999999999999996 in doubles: below free_thresh 0.2.
  CHECK(load(yaml({{"free_thresh", "0.2"}}), "image.pgm", pgm5(1, 1, 255, {204})).at(0, 0) == 0);
}

TEST_CASE("negate: occ is v / 255", "[grid]") {
  for (const char* value : {"1", "true", "True"})
    CHECK(imageOrder(load(yaml({{"negate", value}}), "image.pgm", pgm5(3, 2, 255, kGray))) ==
          std::vector<int>{0, 100, 100, 100, -1, -1});
  CHECK(imageOrder(load(yaml({{"negate", "false"}}), "image.pgm", pgm5(3, 2, 255, kGray))) ==
        std::vector<int>{100, -1, 0, 0, -1, 100});
}

TEST_CASE("scale: rint(100 (occ - free) / (occupied - free)) between the thresholds", "[grid]") {
  const std::string y = yaml({{"mode", "scale"}, {"free_thresh", "0.25"}});
  // 100: 89.46, 128: 62.01, 160: 30.64, 170: 20.83; 205 is below free_thresh.
  CHECK(imageOrder(load(y, "image.pgm", pgm5(8, 1, 255, {0, 100, 128, 160, 170, 205, 254, 255}))) ==
        std::vector<int>{100, 89, 62, 31, 21, 0, 0, 0});
  // Negate applies: 128 gives occ = 0.50196 → 63.
  CHECK(load(yaml({{"mode", "Scale"}, {"free_thresh", "0.25"}, {"negate", "1"}}), "image.pgm",
             pgm5(1, 1, 255, {128}))
            .at(0, 0) == 63);
}

TEST_CASE("raw: round(255 shade) when at most 100, else unknown, and negate not applied",
          "[grid]") {
  const std::string p2 =
      "P2\n# an ASCII PGM\n5 1 # width height\n255\n0 50\n# in the raster too\n100 101\t255\n";
  for (const char* negate : {"0", "1"})
    CHECK(imageOrder(load(yaml({{"mode", "raw"}, {"negate", negate}, {"image", "raw.pgm"}}),
                          "raw.pgm", p2)) == std::vector<int>{0, 50, 100, -1, -1});
}

TEST_CASE("16-bit and low-maxval PGMs are scaled to 16 bits", "[grid]") {
  // 32768 / 65535: occ 0.49999, unknown; in scale mode 62.
  const std::string p5 = pgm5(3, 1, 65535, {0, 32768, 65535});
  CHECK(imageOrder(load(yaml(), "image.pgm", p5)) == std::vector<int>{100, -1, 0});
  CHECK(imageOrder(load(yaml({{"mode", "scale"}, {"free_thresh", "0.25"}}), "image.pgm", p5)) ==
        std::vector<int>{100, 62, 0});
  // maxval 1000: 500 is round(65535 / 2) = 32768, the same.
  CHECK(imageOrder(load(yaml({{"mode", "scale"}, {"free_thresh", "0.25"}}), "image.pgm",
                        "P2 3 1 1000 0 500 1000")) == std::vector<int>{100, 62, 0});
  CHECK(imageOrder(load(yaml(), "image.pgm", pgm5(2, 1, 1, {0, 1}))) == std::vector<int>{100, 0});
}

TEST_CASE("PNG: gray 8, 16 and 1 bit, as the PGM", "[grid]") {
  const std::string y = yaml({{"image", "image.png"}});
  CHECK(imageOrder(load(y, "image.png", png(3, 2, 8, 0, kGray))) ==
        std::vector<int>{100, -1, 0, 0, -1, 100});
  CHECK(imageOrder(load(y, "image.png", png(3, 1, 16, 0, {0, 32768, 65535}))) ==
        std::vector<int>{100, -1, 0});
  CHECK(imageOrder(load(y, "image.png", png(3, 1, 1, 0, {1, 0, 1}))) ==
        std::vector<int>{0, 100, 0});
}

TEST_CASE("PNG with alpha: trinary averages alpha in, scale makes any transparency unknown",
          "[grid]") {
  const std::string trinary = yaml({{"image", "a.png"}});
  const std::string scale = yaml({{"image", "a.png"}, {"mode", "scale"}, {"free_thresh", "0.25"}});
  // Gray + alpha (g, a): the shade is (3 g + a) / 4, so an opaque 205 is free (217.5) and a
  // transparent 254 unknown (190.5).
  CHECK(imageOrder(
            load(trinary, "a.png", png(5, 1, 8, 4, {0, 255, 205, 255, 254, 0, 255, 0, 0, 0}))) ==
        std::vector<int>{100, 0, -1, -1, 100});
  CHECK(imageOrder(load(scale, "a.png", png(4, 1, 8, 4, {128, 255, 128, 254, 0, 0, 254, 255}))) ==
        std::vector<int>{62, -1, -1, 0});
  // RGBA: the mean of four channels; transparent white is (765 + 0) / 4.
  const std::vector<int> rgba = {255, 255, 255, 0,   255, 255, 255, 255,
                                 0,   0,   0,   255, 128, 128, 128, 255};
  CHECK(imageOrder(load(trinary, "a.png", png(4, 1, 8, 6, rgba))) ==
        std::vector<int>{-1, 0, 100, -1});
  CHECK(imageOrder(load(scale, "a.png", png(4, 1, 8, 6, rgba))) ==
        std::vector<int>{-1, 0, 100, 62});
}

TEST_CASE("PNG colour: the mean of red, green and blue, palettes and tRNS", "[grid]") {
  const std::vector<int> rgb = {255, 0, 0, 0, 255, 255, 254, 254, 254, 10, 20, 31};
  // Means 85, 170, 254, 20.33.
  CHECK(imageOrder(load(yaml({{"image", "c.png"}}), "c.png", png(4, 1, 8, 2, rgb))) ==
        std::vector<int>{100, -1, 0, 100});
  CHECK(imageOrder(load(yaml({{"image", "c.png"}, {"mode", "raw"}}), "c.png",
                        png(4, 1, 8, 2, rgb))) == std::vector<int>{85, -1, -1, 20});
  // Palette red (opaque) and white (transparent, by tRNS).
  const std::string chunks = pngChunk("PLTE", std::string("\xFF\x00\x00\xFF\xFF\xFF", 6)) +
                             pngChunk("tRNS", std::string("\xFF\x00", 2));
  CHECK(imageOrder(load(yaml({{"image", "p.png"}, {"mode", "scale"}, {"free_thresh", "0.25"}}),
                        "p.png", png(2, 1, 8, 3, {0, 1}, chunks))) == std::vector<int>{100, -1});
}

TEST_CASE("the YAML subset: comments, quotes, document markers, unknown keys skipped", "[grid]") {
  const std::string text =
      "\xEF\xBB\xBF--- # map_saver's keys, and others\r\n"
      "image: \"sub/my map.pgm\"  # a comment\r\n"
      "resolution: '0.1'\r\n"
      "origin: [ -1.0e1 , +2.5,0.0 ]\r\n"
      "\r\n"
      "  # an indented comment\r\n"
      "negate: FALSE\r\n"
      "occupied_thresh: 0.65\r\n"
      "free_thresh: .25\r\n"
      "mode: TRINARY\r\n"
      "elevation_image: ele.pgm\r\n"
      "grid_map:\r\n"
      "  layers: [a, {b: 1}]\r\n"
      "  - nested: yes\r\n"
      "octomap: {file: x.ot, binary: false}\r\n"
      "description: |\r\n"
      "  a block scalar: skipped\r\n"
      "...\r\n"
      "# after the end\r\n";
  const OccupancyGrid grid = load(text, "sub/my map.pgm", pgm5(3, 2, 255, kGray));
  CHECK(grid.resolution == 0.1);
  CHECK(grid.origin == Eigen::Vector2d(-10, 2.5));
  CHECK(imageOrder(grid) == std::vector<int>{100, 0, 0, 0, -1, 100});
  // An absolute image path is taken as it is.
  Scratch scratch;
  const std::string image = scratch.write("elsewhere/abs.pgm", pgm5(1, 1, 255, {0}));
  CHECK(load(yaml({{"image", "'" + image + "'"}}), "unused.pgm", "").at(0, 0) == 100);
}

TEST_CASE("blockedCells: occupied always, unknown on request", "[grid]") {
  OccupancyGrid grid;
  grid.width = 6;
  grid.height = 1;
  grid.data = {0, 100, -1, 50, 99, 1};
  CHECK(blockedCells(grid, false) == std::vector<std::uint8_t>{0, 1, 0, 0, 0, 0});
  CHECK(blockedCells(grid, true) == std::vector<std::uint8_t>{0, 1, 1, 0, 0, 0});
}

TEST_CASE("a refused YAML file names its key", "[grid]") {
  const std::string image = pgm5(3, 2, 255, kGray);
  const std::vector<std::pair<std::map<std::string, std::string>, std::string>> cases = {
      {{{"image", kRemove}}, "grid.image: missing (a map_server YAML file needs image, "},
      {{{"resolution", kRemove}}, "grid.resolution: missing"},
      {{{"origin", kRemove}}, "grid.origin: missing"},
      {{{"negate", kRemove}}, "grid.negate: missing"},
      {{{"occupied_thresh", kRemove}}, "grid.occupied_thresh: missing"},
      {{{"free_thresh", kRemove}}, "grid.free_thresh: missing"},
      {{{"image", "''"}}, "grid.image: must not be empty"},
      {{{"image", "[a, b]"}}, "grid.image: must be a single value, not a sequence"},
      {{{"resolution", "0"}}, "grid.resolution: must be a positive number of metres per cell"},
      {{{"resolution", "-0.05"}}, "grid.resolution: must be a positive number"},
      {{{"resolution", ".inf"}}, "grid.resolution: must be a positive number"},
      {{{"resolution", ".nan"}}, "grid.resolution: must be a positive number"},
      {{{"resolution", "5cm"}}, "grid.resolution: must be a number, is '5cm'"},
      {{{"resolution", "1e999"}}, "grid.resolution: must be a finite number (out of range"},
      {{{"resolution", ""}}, "grid.resolution: has no value"},
      {{{"occupied_thresh", "1.5"}},
       "grid.occupied_thresh: must be in [0, 1] (an occupancy probability)"},
      {{{"free_thresh", "-0.1"}}, "grid.free_thresh: must be in [0, 1]"},
      {{{"free_thresh", "0.7"}}, "grid.free_thresh: must be below occupied_thresh (0.65), is 0.7"},
      {{{"free_thresh", "0.65"}}, "grid.free_thresh: must be below occupied_thresh"},
      {{{"mode", "ternary"}}, "grid.mode: unknown mode 'ternary' (trinary, scale, raw)"},
      {{{"negate", "2"}}, "grid.negate: must be 0 or 1 (or true, false), is '2'"},
      {{{"negate", "yes"}}, "grid.negate: must be 0 or 1"},
      {{{"origin", "[0, 0, 0.5]"}},
       "grid.origin: the yaw is 0.5 rad: rotated grids are not supported (the yaw must be 0)"},
      {{{"origin", "[0, 0]"}}, "grid.origin: must have 3 elements [x, y, yaw], has 2"},
      {{{"origin", "0"}}, "grid.origin: must be a flow sequence [x, y, yaw]"},
      {{{"origin", "[0, y, 0]"}}, "grid.origin[1]: must be a number, is 'y'"},
      {{{"origin", "[1e6, 0, 0]"}}, "grid.origin[0]: must be in [-100000, 100000] m"},
      {{{"origin", "[0, 0, 0"}}, "grid.origin: must be a flow sequence"},
      {{{"resolution", "100000"}}, "grid.resolution: 3 × 2 cells of 100000 m from the origin"},
  };
  for (const auto& [changes, message] : cases) {
    const InputError e = loadError(yaml(changes), "image.pgm", image);
    INFO(e.what());
    CHECK(std::string(e.what()).rfind(message, 0) == 0);
    CHECK(e.kind() == InputError::Kind::kFile);
  }
}

TEST_CASE("malformed YAML is refused with its line", "[grid]") {
  const std::string image = pgm5(1, 1, 255, {0});
  const std::string base = yaml({{"image", "i.pgm"}});
  const std::vector<std::pair<std::string, std::string>> cases = {
      {base + "resolution: 0.1\n", "grid.resolution: repeated key (lines 2 and 7; each key"},
      {base + "just words\n", "grid: malformed YAML in '"},
      {base + "  indented: 1\n", "at line 7: unexpected indentation"},
      {base + "mode: \"trinary\n", "at line 7: a quoted value must close on its line"},
      {base + "mode: \"tri\\qnary\"\n", "at line 7: unsupported escape '\\q'"},
      {base + "mode: a: b\n", "at line 7: a plain value cannot contain ': '"},
      {base + "- item\n", "at line 7: a sequence item outside any key"},
      {base + "--- \n", "at line 7: a second YAML document"},
      {base + "...\nmode: raw\n", "at line 8: text after the document's end"},
      {"%YAML 1.2\n" + base, "at line 1: YAML directives"},
      {base + std::string("mode: raw\0\n", 11), "grid: malformed YAML in '"},
      {base + "origin2: [1, 2] x\n", "at line 7: unexpected text after the sequence"},
  };
  for (const auto& [text, message] : cases) {
    const InputError e = loadError(text, "i.pgm", image);
    INFO(e.what());
    CHECK(std::string(e.what()).find(message) != std::string::npos);
  }
  Scratch scratch;
  const auto fail = [](const std::string& path) {
    try {
      loadOccupancyGrid(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK(fail(scratch.path("none.yaml")) ==
        "grid: cannot read file '" + scratch.path("none.yaml") + "'");
  CHECK(fail(scratch.path("")).find("is a folder, not a file") != std::string::npos);
}

TEST_CASE("a refused image names grid.image and the file", "[grid]") {
  const std::string y = yaml();
  const auto message = [&](const std::string& image, const GridLoadLimits& limits = {}) {
    const InputError e = loadError(y, "image.pgm", image, limits);
    CHECK(e.field() == "grid.image");
    return std::string(e.what());
  };
  const auto has = [](const std::string& text, const std::string& part) {
    INFO(text);
    CHECK(text.find(part) != std::string::npos);
  };
  const InputError missing =
      loadError(yaml({{"image", "gone.pgm"}}), "image.pgm", pgm5(1, 1, 255, {0}));
  has(missing.what(), "grid.image: cannot read file '");
  has(missing.what(), "gone.pgm'");
  has(message("P6\n1 1\n255\n\x01\x02\x03"),
      "is neither a PGM (P2, P5) nor a PNG image (it begins with 'P6");
  has(message(""), "is empty, not a PGM or PNG image");
  has(message("P5\n3 x\n255\n"), "bad PGM header in '");
  has(message("P5\n3 x\n255\n"), "expected the height, found 'x'");
  has(message("P5 3 2 70000 "), "the maxval 70000 is above 65535");
  has(message("P5 0 2 255 "), "the width must be at least 1");
  has(message("P5 3 2 255#\n"), "expected one white-space character after maxval");
  has(message(pgm5(3, 2, 255, kGray).substr(0, 30)), "truncated pixel data in '");
  has(message(pgm5(3, 2, 255, {0, 0, 0, 0, 0})),
      "expected 6 bytes (3 × 2 pixels × 1 byte), found 5");
  has(message(pgm5(3, 2, 65535, {0, 0, 0, 0, 0, 0}) + "x"), "pixel data size mismatch in '");
  has(message(pgm5(3, 2, 65535, {0, 0, 0, 0, 0, 0}) + "x"),
      "expected 12 bytes (3 × 2 pixels × 2 bytes), found 13");
  has(message(pgm5(2, 1, 100, {50, 101})), "sample 1 of '");
  has(message(pgm5(2, 1, 100, {50, 101})),
      "(column 1, row 0 from the top) is 101, above maxval 100");
  has(message("P2 2 2 255 1 2 3"), "expected 4 samples (2 × 2), found 3");
  has(message("P2 1 1 255 1 2"), "expected 1 samples (1 × 1), found more");
  has(message("P2 2 1 255 1 x"), "bad sample 1 in '");
  // The size is checked from the header, before the pixels are allocated.
  has(message("P5 100000 100000 255\n"),
      "is 100000 × 100000 = 10000000000 cells, above the limit of 50000000 cells "
      "(GridLoadLimits::max_cells)");
  has(message(pgm5(3, 2, 255, kGray), GridLoadLimits{5}),
      "is 3 × 2 = 6 cells, above the limit of 5");
  // PNG: truncated, a damaged chunk, a header larger than its data.
  const std::string good = png(3, 2, 8, 0, kGray);
  has(message(good.substr(0, good.size() - 20)), "cannot decode PNG '");
  std::string damaged = good;
  damaged[20] = static_cast<char>(damaged[20] ^ 1);  // inside IHDR: its CRC fails
  has(message(damaged), "cannot decode PNG '");
  const std::string huge =
      std::string("\x89PNG\r\n\x1a\n", 8) +
      pngChunk("IHDR", be32(7000) + be32(7000) + "\x08" + std::string(4, '\0'));
  has(message(huge + pngChunk("IDAT", "x") + pngChunk("IEND", "")),
      "its compressed pixel data (1 bytes) cannot hold 7000 × 7000 pixels");
  has(message(std::string("\x89PNG\r\n\x1a\n", 8) +
              pngChunk("IHDR", be32(70000) + be32(7000) + "\x08" + std::string(4, '\0')) +
              pngChunk("IDAT", "x") + pngChunk("IEND", "")),
      "is 70000 × 7000 = 490000000 cells, above the limit");
  // A folder where the image should be.
  const InputError folder = loadError(yaml({{"image", "sub"}}), "sub/x.pgm", "");
  has(folder.what(), "is a folder, not a file");
}

TEST_CASE("the shipped depot map loads as map_server loads it", "[grid]") {
  const OccupancyGrid grid = loadOccupancyGrid(OMNIPLAN_SOURCE_DIR "/maps/grid/depot.yaml");
  REQUIRE(grid.width == 604);
  REQUIRE(grid.height == 307);
  REQUIRE(grid.resolution == 0.05);
  REQUIRE(grid.origin == Eigen::Vector2d(0, 0));
  // Pixels 0 (5947), 205 (8894) and 254 (170587); free_thresh 0.25 makes 205 free.
  CHECK(count(grid, 100) == 5947);
  CHECK(count(grid, 0) == 8894 + 170587);
  CHECK(count(grid, -1) == 0);
  // Image pixel (x, y) is cell (x, 306 - y): (157, 0) is the first black pixel of the top row.
  CHECK(grid.at(157, 306) == 100);
  CHECK(grid.at(603, 17) == 100);
  CHECK(grid.at(133, 4) == 100);
  CHECK(grid.at(0, 0) == 0);      // pixel 205
  CHECK(grid.at(443, 1) == 0);    // pixel 205
  CHECK(grid.at(100, 100) == 0);  // pixel 254
}

TEST_CASE("the shipped tb3_sandbox and warehouse maps load", "[grid]") {
  // free_thresh 0.196: pixel 205 (occ 0.196078) is unknown.
  const OccupancyGrid tb3 = loadOccupancyGrid(OMNIPLAN_SOURCE_DIR "/maps/grid/tb3_sandbox.yaml");
  CHECK(tb3.width == 384);
  CHECK(tb3.height == 384);
  CHECK(tb3.origin == Eigen::Vector2d(-10, -10));
  CHECK(count(tb3, 100) == 870);
  CHECK(count(tb3, -1) == 138683);
  CHECK(count(tb3, 0) == 7903);
  const OccupancyGrid warehouse =
      loadOccupancyGrid(OMNIPLAN_SOURCE_DIR "/maps/grid/warehouse.yaml");
  CHECK(warehouse.width == 1006);
  CHECK(warehouse.height == 1674);
  CHECK(warehouse.resolution == 0.03);
  CHECK(warehouse.origin == Eigen::Vector2d(-15.1, -25));
  CHECK(count(warehouse, 100) == 30951);
  CHECK(count(warehouse, -1) == 230801);
  CHECK(count(warehouse, 0) == 1318485 + 103807);
  CHECK(blockedCells(warehouse, true).size() == warehouse.data.size());
}
