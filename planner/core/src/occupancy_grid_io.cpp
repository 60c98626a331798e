// map_server grids: the YAML keys (grid_yaml.cpp), the image (grid_image.cpp) and the pixel
// conversion of nav2's map_server (docs/grids.md §3).
#include "omniplan/core/occupancy_grid_io.hpp"

#include <fmt/core.h>
#include <cmath>
#include <vector>

#include "grid_image.hpp"
#include "grid_yaml.hpp"
#include "omniplan/constraints/input_ranges.hpp"

namespace omniplan {

namespace {

using grid_io::GridImage;
using grid_io::GridMode;
using grid_io::GridYaml;

constexpr double kMaxQuantum = 65535;   // GraphicsMagick Q16's MaxRGB
constexpr std::size_t kQuanta = 65536;  // the 16-bit quanta

// The cell value of one pixel, as nav2's loadMapFromFile (nav2_map_server/src/map_io.cpp, the
// per-pixel loop) computes it from GraphicsMagick's Q16 quanta: the shade is the mean of red,
// green and blue (a gray pixel gives all three), in trinary mode with the alpha of an image
// that has one averaged in too; occ = 1 - shade, or shade with negate. Then
//   trinary: 100 if occupied_thresh < occ, else 0 if occ < free_thresh, else -1;
//   scale:   -1 if the pixel is not opaque, else 100 / 0 as trinary, else
//            rint(100 (occ - free_thresh) / (occupied_thresh - free_thresh));
//   raw:     round(255 shade) when it is in [0, 100], else -1 (negate is not applied).
std::int8_t cellValue(const std::uint16_t* px, int channels, const GridYaml& g) {
  const bool has_alpha = channels == 2 || channels == 4;
  const double red = px[0];
  const double green = channels >= 3 ? px[1] : px[0];
  const double blue = channels >= 3 ? px[2] : px[0];
  double sum = 0;
  sum += red;
  sum += green;
  sum += blue;
  double n = 3;
  if (g.mode == GridMode::kTrinary && has_alpha) {
    sum += px[channels - 1];  // nav2: MaxRGB - opacity, the alpha (high = opaque)
    n = 4;
  }
  const double shade = sum / n / kMaxQuantum;
  const double occ = g.negate ? shade : 1.0 - shade;
  switch (g.mode) {
    case GridMode::kTrinary:
      if (g.occupied_thresh < occ) return OccupancyGrid::kOccupied;
      if (occ < g.free_thresh) return OccupancyGrid::kFree;
      return OccupancyGrid::kUnknown;
    case GridMode::kScale:
      if (has_alpha && px[channels - 1] != 65535) return OccupancyGrid::kUnknown;
      if (g.occupied_thresh < occ) return OccupancyGrid::kOccupied;
      if (occ < g.free_thresh) return OccupancyGrid::kFree;
      return static_cast<std::int8_t>(
          std::rint((occ - g.free_thresh) / (g.occupied_thresh - g.free_thresh) * 100.0));
    case GridMode::kRaw:
      break;
  }
  const double percent = std::round(shade * 255);
  return percent >= 0 && percent <= 100 ? static_cast<std::int8_t>(percent)
                                        : OccupancyGrid::kUnknown;
}

// The grid's far corner must stay within the coordinates every reader accepts (§9.1).
void checkExtent(const OccupancyGrid& grid) {
  const Eigen::Vector2d far =
      grid.origin + grid.resolution * Eigen::Vector2d(grid.width, grid.height);
  if (!(far.cwiseAbs().maxCoeff() <= input_ranges::kMaxCoordinate))
    throw InputError("grid.resolution",
                     fmt::format("{} × {} cells of {} m from the origin ({}, {}) reach ({}, {}) m, "
                                 "beyond the accepted coordinates (|x|, |y| <= {} m)",
                                 grid.width, grid.height, grid.resolution, grid.origin(0),
                                 grid.origin(1), far(0), far(1), input_ranges::kMaxCoordinate));
}

}  // namespace

OccupancyGrid loadOccupancyGrid(const std::string& yaml_path, const GridLoadLimits& limits) {
  const GridYaml g = grid_io::readGridYaml(yaml_path);
  const GridImage image = grid_io::readGridImage(g.image_path, "grid.image", limits.max_cells);
  OccupancyGrid grid;
  grid.width = image.width;
  grid.height = image.height;
  grid.resolution = g.resolution;
  grid.origin = g.origin;
  checkExtent(grid);
  const std::size_t w = static_cast<std::size_t>(image.width);
  const std::size_t h = static_cast<std::size_t>(image.height);
  const std::size_t c = static_cast<std::size_t>(image.channels);
  grid.data.resize(w * h);
  // A gray pixel's cell depends on its one sample only: a large gray image goes through a table
  // of cellValue over all 65536 quanta (the same values, faster).
  std::vector<std::int8_t> table;
  if (c == 1 && w * h > kQuanta) {
    table.resize(kQuanta);
    for (std::size_t q = 0; q < kQuanta; ++q) {
      const auto sample = static_cast<std::uint16_t>(q);
      table[q] = cellValue(&sample, 1, g);
    }
  }
  // Image row y (from the top) is grid row h - 1 - y (row 0 at the bottom), as nav2 stores it.
  for (std::size_t y = 0; y < h; ++y) {
    const std::uint16_t* row = image.samples.data() + y * w * c;
    std::int8_t* out = grid.data.data() + (h - 1 - y) * w;
    if (!table.empty()) {
      for (std::size_t x = 0; x < w; ++x) out[x] = table[row[x]];
    } else {
      for (std::size_t x = 0; x < w; ++x) out[x] = cellValue(row + x * c, image.channels, g);
    }
  }
  return grid;
}

}  // namespace omniplan
