// The occupancy-grid loader (docs/grids.md): the input is a YAML text, a NUL byte, then
// the image's bytes. Both are written to a scratch folder, the YAML as map.yaml and the image as
// "i" (the seeds say `image: i`), and loaded by loadOccupancyGrid. A PNG image gets its chunk
// CRCs recomputed first, so that mutations reach past libpng's CRC checks into the decoder.
// Only InputError, on one line, may escape.
#include <unistd.h>
#include <zlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "fuzz_json_loader.hpp"
#include "omniplan/core/occupancy_grid_io.hpp"

namespace {

namespace fs = std::filesystem;

fs::path makeScratch() {
  std::string dir = (fs::temp_directory_path() / "omniplan_fuzz_grid_XXXXXX").string();
  if (!::mkdtemp(dir.data())) std::abort();
  return dir;
}

void removeScratch();

const fs::path& scratch() {
  static const fs::path dir = makeScratch();
  static const bool cleaned_at_exit = std::atexit(removeScratch) == 0;
  (void)cleaned_at_exit;
  return dir;
}

void removeScratch() {
  std::error_code ec;
  fs::remove_all(scratch(), ec);
}

void write(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) std::abort();
}

std::uint32_t be32(const std::string& b, std::size_t at) {
  const auto* p = reinterpret_cast<const unsigned char*>(b.data() + at);
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
         p[3];
}

// Every complete chunk of a PNG gets the CRC of its type and data.
void fixPngCrcs(std::string& b) {
  if (b.size() < 8 || b.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0) return;
  for (std::size_t at = 8; at + 12 <= b.size();) {
    const std::uint32_t length = be32(b, at);
    if (length > b.size() - at - 12) break;
    const uLong crc = crc32(0, reinterpret_cast<const Bytef*>(b.data() + at + 4), length + 4);
    for (int k = 0; k < 4; ++k)
      b[at + 8 + length + std::size_t(k)] = static_cast<char>((crc >> (24 - 8 * k)) & 0xFF);
    at += 12 + std::size_t(length);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  std::string image = nul == std::string::npos ? "" : input.substr(nul + 1);
  fixPngCrcs(image);
  write(scratch() / "map.yaml", input.substr(0, nul));
  write(scratch() / "i", image);
  // A million cells: the limit's path is reached, and a large header costs little memory.
  omniplan::GridLoadLimits limits;
  limits.max_cells = 1'000'000;
  try {
    omniplan::loadOccupancyGrid((scratch() / "map.yaml").string(), limits);
  } catch (const omniplan::InputError& e) {
    omniplan::fuzz::requireOneLine(e.what());
  }
  return 0;
}
