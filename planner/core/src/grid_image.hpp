#pragma once
// The images of map_server grids (docs/grids.md §2): binary and ASCII PGM (P5, P2, 8 or 16
// bits per sample) and PNG (libpng: gray, gray + alpha, RGB, RGBA, palettes, 1…16 bits).
#include <cstdint>
#include <string>
#include <vector>

#include "omniplan/dynamics/error.hpp"

namespace omniplan::grid_io {

struct GridImage {
  int width = 0, height = 0;
  int channels = 1;  // 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA (alpha last, 0 transparent)
  // Row-major from the TOP row, `channels` samples per pixel, each on the 16-bit scale of
  // GraphicsMagick's Q16 quanta, which nav2 reads: an 8-bit v is 257 v, a PGM sample of maxval m
  // is round(65535 v / m).
  std::vector<std::uint16_t> samples;

  bool hasAlpha() const { return channels == 2 || channels == 4; }
};

// Decodes the PGM or PNG image in `bytes` (told apart by their magic numbers), the file `name`
// (quoted in messages). A grid of more than `max_cells` pixels is refused from the header, before
// the pixels are allocated. Errors: InputError(field, ...).
GridImage decodeGridImage(const std::string& bytes, const std::string& name,
                          const InputField& field, std::uint64_t max_cells);

// Reads the file and decodes it; a file that cannot be read, or that is neither a PGM nor a PNG
// by its first bytes, is refused before the rest is read.
GridImage readGridImage(const std::string& path, const InputField& field, std::uint64_t max_cells);

}  // namespace omniplan::grid_io
