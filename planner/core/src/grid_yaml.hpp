#pragma once
// The map_server YAML subset (docs/grids.md §1): flat `key: value` lines, `#` comments,
// plain, single- or double-quoted scalars and one-line flow sequences. Unknown keys are skipped
// (map_server ignores them), with whatever nested block follows them; a repeated key is refused.
#include <Eigen/Core>
#include <string>

namespace omniplan::grid_io {

enum class GridMode { kTrinary, kScale, kRaw };

// The keys map_server reads, checked.
struct GridYaml {
  std::string image;       // as written
  std::string image_path;  // resolved against the YAML file's folder (unless absolute)
  double resolution = 0;   // m per cell, positive and finite
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // [m]; the yaw must be 0
  bool negate = false;
  double occupied_thresh = 0, free_thresh = 0;  // in [0, 1], free_thresh < occupied_thresh
  GridMode mode = GridMode::kTrinary;
};

// Parses and checks `text`, the contents of the YAML file `source` (named in syntax errors);
// a relative image path starts at `folder`. Errors: InputError under "grid" ("grid.origin").
GridYaml parseGridYaml(const std::string& text, const std::string& source,
                       const std::string& folder);

// Reads the file and parses it (InputError "grid: cannot read file ..." when unreadable).
GridYaml readGridYaml(const std::string& path);

}  // namespace omniplan::grid_io
