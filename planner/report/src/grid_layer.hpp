#pragma once
// A map's occupancy grid (docs/grids.md) in the report, beneath everything else: one embedded
// PNG, a pixel per cell, blocked cells dark, unknown ones light grey, the others white.
#include <string>

#include "omniplan/core/map.hpp"
#include "omniplan/report/svg.hpp"

namespace omniplan::report_grid {

// The shades of the cells, as grey levels (0 black … 255 white).
constexpr unsigned char kBlockedGrey = 0x58;
constexpr unsigned char kUnknownGrey = 0xd9;
constexpr unsigned char kFreeGrey = 0xff;

// The grid as a PNG with a 3-entry palette of the grey levels above: image row 0 is the grid's
// TOP row (the grid's row 0 is its bottom one), so the image reads as the map does.
std::string gridPng(const MapGrid& grid);

// RFC 4648 base64 with padding.
std::string base64(const std::string& bytes);

// The grid's rectangle into the plot as an <image> (pixelated, clipped to the plot's frame).
void drawGrid(svg::Plot& plot, const MapGrid& grid);

}  // namespace omniplan::report_grid
