#pragma once
// A 2D occupancy grid in memory, laid out like ROS nav_msgs/OccupancyGrid and
// sextant::occupancy_grid_t, shared by the simulator, the mapper and the localizer.
//
// Frame: the map frame ("map"), x/y in metres, yaw counter-clockwise in radians.
// Cell (col, row) covers [col*res, (col+1)*res) x [row*res, (row+1)*res) in the grid frame,
// whose pose in the map frame is (origin_x, origin_y, origin_yaw): the ROS map_server
// convention, origin = world pose of the lower-left corner of cell (0, 0).
// Storage: row-major, row 0 at the BOTTOM (lowest y), index = row * width + col.
// Values: -1 unknown, 0..100 occupancy probability in percent.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sextant::map_io {

inline constexpr std::int8_t kUnknown = -1;
inline constexpr std::int8_t kFree = 0;
inline constexpr std::int8_t kOccupied = 100;

// Largest map the readers accept (2^28 cells = 256 MiB): a guard against corrupt headers
// asking for absurd allocations, far above any building map at 5 cm (1.6 km x 1.6 km).
inline constexpr std::int64_t kMaxCells = std::int64_t{1} << 28;

struct GridMap {
  double resolution = 0.05;        // [m] cell side; 0.05 is map_server's usual value
  double origin_x = 0.0;           // [m] lower-left corner of cell (0,0) in the map frame
  double origin_y = 0.0;           // [m]
  double origin_yaw = 0.0;         // [rad] grid rotation in the map frame (map_server: usually 0)
  int width = 0;                   // [cells] columns
  int height = 0;                  // [cells] rows
  std::vector<std::int8_t> cells;  // width*height, row-major, row 0 = lowest y

  // Allocates width*height cells set to `fill`.
  void resize(int new_width, int new_height, std::int8_t fill = kUnknown);

  [[nodiscard]] std::size_t index(int col, int row) const noexcept {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(col);
  }
  [[nodiscard]] bool contains(int col, int row) const noexcept {
    return col >= 0 && row >= 0 && col < width && row < height;
  }
  [[nodiscard]] std::int8_t at(int col, int row) const noexcept { return cells[index(col, row)]; }
  std::int8_t& at(int col, int row) noexcept { return cells[index(col, row)]; }

  // "" when consistent, else the offending field: resolution > 0 and finite, finite origin,
  // 0 < width, height, width*height <= kMaxCells, cells.size() == width*height,
  // every value in {-1} U [0, 100].
  [[nodiscard]] std::string validate() const;
};

}  // namespace sextant::map_io
