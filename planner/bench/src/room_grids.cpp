// The room-and-corridor family of the generated maps: a binary space partition of a floor into
// rooms, walls with one door each, some splits widened into corridors, some furniture; written
// as a map_server trinary YAML + PGM pair (docs/grids.md) like a SLAM map.
#include <fmt/core.h>
#include <algorithm>
#include <cmath>

#include "map_families.hpp"

namespace omniplan::bench {
namespace {

constexpr double kResolution = 0.05;        // m per cell
constexpr int kWidth = 320, kHeight = 240;  // cells: a 16 m × 12 m floor
constexpr int kWall = 3;                    // cells (15 cm)
constexpr int kMinRoom = 60;                // cells (3 m) of a room's shorter side
constexpr int kDoor = 20;                   // cells (1 m)

struct Rect {
  int x0, y0, x1, y1;  // free cells [x0, x1) × [y0, y1)
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

// A door: the cells [from, to) along a wall whose cells across it are [line, line + kWall).
struct Door {
  bool vertical_wall;
  int line, from, to;
};

class Floor {
 public:
  Floor() : blocked_(static_cast<std::size_t>(kWidth * kHeight), false) {
    fill({0, 0, kWidth, kWall});
    fill({0, kHeight - kWall, kWidth, kHeight});
    fill({0, 0, kWall, kHeight});
    fill({kWidth - kWall, 0, kWidth, kHeight});
  }
  void fill(const Rect& r, bool value = true) {
    for (int y = std::max(0, r.y0); y < std::min(kHeight, r.y1); ++y)
      for (int x = std::max(0, r.x0); x < std::min(kWidth, r.x1); ++x)
        blocked_[static_cast<std::size_t>(y * kWidth + x)] = value;
  }
  // PGM rows run from the top; the grid's row 0 is the bottom (nav2's convention).
  std::string pgm() const {
    std::string bytes = fmt::format("P5\n# omniplan generate rooms\n{} {}\n255\n", kWidth, kHeight);
    for (int y = kHeight - 1; y >= 0; --y)
      for (int x = 0; x < kWidth; ++x)
        bytes += static_cast<char>(blocked_[static_cast<std::size_t>(y * kWidth + x)] ? 0 : 254);
    return bytes;
  }

 private:
  std::vector<bool> blocked_;
};

struct Partition {
  Random& random;
  Floor floor;
  std::vector<Door> doors;
  std::vector<Rect> rooms;
  int corridors = 0;

  // A wall across `r` at `at` (cells [at, at + kWall) along x when vertical) must not end in a
  // door of the walls it meets.
  bool meetsDoor(const Rect& r, bool vertical, int at) const {
    for (const Door& d : doors) {
      if (d.vertical_wall == vertical) continue;
      const bool touches = vertical ? (d.line + kWall == r.y0 || d.line == r.y1)
                                    : (d.line + kWall == r.x0 || d.line == r.x1);
      if (touches && d.from < at + kWall + 4 && at - 4 < d.to) return true;
    }
    return false;
  }
  // The wall at `at` across `r`, with one door somewhere along it.
  void wall(const Rect& r, bool vertical, int at) {
    const int lo = vertical ? r.y0 : r.x0, hi = vertical ? r.y1 : r.x1;
    const int from = random.integer(lo + 4, hi - 4 - kDoor);
    if (vertical) {
      floor.fill({at, r.y0, at + kWall, r.y1});
      floor.fill({at, from, at + kWall, from + kDoor}, false);
    } else {
      floor.fill({r.x0, at, r.x1, at + kWall});
      floor.fill({from, at, from + kDoor, at + kWall}, false);
    }
    doors.push_back({vertical, at, from, from + kDoor});
  }
  void split(const Rect& r) {
    const bool can_x = r.width() >= 2 * kMinRoom + kWall,
               can_y = r.height() >= 2 * kMinRoom + kWall;
    if (!can_x && !can_y) return furnish(r);
    const bool vertical = can_x && (!can_y || r.width() > r.height() || random.chance(0.3));
    const int lo = vertical ? r.x0 : r.y0, hi = vertical ? r.x1 : r.y1;
    // A corridor: two walls 1.2-1.6 m apart, the strip between them not split again.
    const int corridor = random.integer(24, 32);
    if (hi - lo >= 2 * kMinRoom + 2 * kWall + corridor && random.chance(0.35)) {
      for (int tries = 0; tries < 10; ++tries) {
        const int a = random.integer(lo + kMinRoom, hi - kMinRoom - 2 * kWall - corridor);
        const int b = a + kWall + corridor;
        if (meetsDoor(r, vertical, a) || meetsDoor(r, vertical, b)) continue;
        wall(r, vertical, a);
        wall(r, vertical, b);
        ++corridors;
        if (vertical) {
          rooms.push_back({a + kWall, r.y0, b, r.y1});
          split({r.x0, r.y0, a, r.y1});
          split({b + kWall, r.y0, r.x1, r.y1});
        } else {
          rooms.push_back({r.x0, a + kWall, r.x1, b});
          split({r.x0, r.y0, r.x1, a});
          split({r.x0, b + kWall, r.x1, r.y1});
        }
        return;
      }
    }
    for (int tries = 0; tries < 10; ++tries) {
      const int at = random.integer(lo + kMinRoom, hi - kMinRoom - kWall);
      if (meetsDoor(r, vertical, at)) continue;
      wall(r, vertical, at);
      if (vertical) {
        split({r.x0, r.y0, at, r.y1});
        split({at + kWall, r.y0, r.x1, r.y1});
      } else {
        split({r.x0, r.y0, r.x1, at});
        split({r.x0, at + kWall, r.x1, r.y1});
      }
      return;
    }
    furnish(r);
  }
  // A leaf room, with a piece of furniture in one corner half the time: 0.8 m from the walls, so
  // that no door is closed off, and off the centre, where starts and goals are.
  void furnish(const Rect& r) {
    rooms.push_back(r);
    if (std::min(r.width(), r.height()) < 80 || !random.chance(0.5)) return;  // 4 m rooms only
    const int w = random.integer(8, 20), h = random.integer(8, 20), inset = 16;
    const bool right = random.chance(0.5), top = random.chance(0.5);
    const int x = right ? r.x1 - inset - w : r.x0 + inset,
              y = top ? r.y1 - inset - h : r.y0 + inset;
    floor.fill({x, y, x + w, y + h});
  }
};

}  // namespace

Candidate roomGrid(Random& random, const std::string& name) {
  Partition partition{random, Floor(), {}, {}};
  partition.split({kWall, kWall, kWidth - kWall, kHeight - kWall});
  const auto& rooms = partition.rooms;
  auto centre = [](const Rect& r) {
    return std::array<double, 2>{(r.x0 + r.x1) * 0.5 * kResolution,
                                 (r.y0 + r.y1) * 0.5 * kResolution};
  };
  // From a random room to the one whose centre is farthest from it.
  const auto start = centre(
      rooms[static_cast<std::size_t>(random.integer(0, static_cast<int>(rooms.size()) - 1))]);
  auto goal = start;
  for (const Rect& r : rooms) {
    const auto c = centre(r);
    if (std::hypot(c[0] - start[0], c[1] - start[1]) >
        std::hypot(goal[0] - start[0], goal[1] - start[1]))
      goal = c;
  }
  Candidate candidate;
  candidate.obstacles = rooms.size();
  const std::string yaml = fmt::format(
      "image: {}.pgm\nmode: trinary\nresolution: {}\norigin: [0.0, 0.0, 0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.25\n",
      name, kResolution);
  candidate.files = {{name + ".yaml", yaml}, {name + ".pgm", partition.floor.pgm()}};
  candidate.map = {
      {"name", name},
      {"description",
       fmt::format("Rooms and corridors: {} rooms ({} corridors) on a {} x {} m "
                   "floor, one door per wall (omniplan generate rooms).",
                   rooms.size(), partition.corridors, kWidth * kResolution, kHeight * kResolution)},
      {"occupancy_grid", name + ".yaml"},
      {"unknown", "obstacle"},
      {"obstacles", nlohmann::json::array()},
      {"start", startAt(start[0], start[1])},
      {"goal", goalAt(goal[0], goal[1])},
      {"limits", generatedLimits()}};
  return candidate;
}

}  // namespace omniplan::bench
