// The occupancy grid beneath the report's map (docs/planning.md §6, docs/grids.md).
#include "grid_layer.hpp"

#include <png.h>
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace omniplan::report_grid {

std::string gridPng(const MapGrid& grid) {
  const OccupancyGrid& cells = *grid.cells;
  const std::vector<std::uint8_t>& blocked = *grid.blocked;
  enum : png_byte { kFree, kUnknown, kBlocked };  // palette entries
  // Palette indices, top image row first: the grid's rows from its last (top) one down.
  const auto width = static_cast<std::size_t>(cells.width);
  const auto height = static_cast<std::size_t>(cells.height);
  std::vector<png_byte> indices(width * height);
  for (std::size_t row = 0; row < height; ++row)
    for (std::size_t column = 0; column < width; ++column) {
      const std::size_t cell = row * width + column;
      indices[(height - 1 - row) * width + column] = cells.data[cell] == OccupancyGrid::kUnknown
                                                         ? kUnknown
                                                     : blocked[cell] ? kBlocked
                                                                     : kFree;
    }
  const png_byte palette[] = {kFreeGrey,    kFreeGrey,    kFreeGrey,    kUnknownGrey, kUnknownGrey,
                              kUnknownGrey, kBlockedGrey, kBlockedGrey, kBlockedGrey};
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_RGB_COLORMAP;  // three entries: libpng writes 2 bits per pixel
  image.colormap_entries = 3;
  // The first call only sizes the output, the second writes it.
  png_alloc_size_t size = 0;
  const auto row_stride = static_cast<png_int_32>(width);
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, indices.data(), row_stride, palette))
    throw std::runtime_error(std::string("cannot encode the grid as PNG: ") + image.message);
  std::string png(size, '\0');
  if (!png_image_write_to_memory(&image, &png[0], &size, 0, indices.data(), row_stride, palette))
    throw std::runtime_error(std::string("cannot encode the grid as PNG: ") + image.message);
  png.resize(size);
  return png;
}

std::string base64(const std::string& bytes) {
  static const char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string text;
  text.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t k = 0; k < bytes.size(); k += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - k);
    std::uint32_t group = 0;
    for (std::size_t j = 0; j < 3; ++j)
      group = group << 8 | (j < n ? static_cast<unsigned char>(bytes[k + j]) : 0u);
    for (std::size_t j = 0; j < 4; ++j)
      text += j <= n ? kDigits[(group >> (18 - 6 * j)) & 0x3f] : '=';
  }
  return text;
}

void drawGrid(svg::Plot& plot, const MapGrid& grid) {
  const OccupancyGrid& cells = *grid.cells;
  if (cells.width <= 0 || cells.height <= 0) return;
  const double x0 = cells.origin.x(), y0 = cells.origin.y();
  const double x1 = x0 + cells.width * cells.resolution, y1 = y0 + cells.height * cells.resolution;
  svg::Document& doc = plot.doc();
  doc.beginClip(plot.frame());
  // Pixel-exact cells: no smoothing between them, the image stretched onto the grid's rectangle.
  doc.raw("<image x=\"" + svg::num(plot.px(x0), 3) + "\" y=\"" + svg::num(plot.py(y1), 3) +
          "\" width=\"" + svg::num(plot.px(x1) - plot.px(x0), 3) + "\" height=\"" +
          svg::num(plot.py(y0) - plot.py(y1), 3) +
          "\" preserveAspectRatio=\"none\" image-rendering=\"pixelated\" "
          "style=\"image-rendering:pixelated\" href=\"data:image/png;base64," +
          base64(gridPng(grid)) + "\"/>");
  doc.endClip();
}

}  // namespace omniplan::report_grid
