#pragma once
// A non-owning view of a 2D occupancy grid, the only map type the particle filter sees.
//
// Layout follows ROS nav_msgs/OccupancyGrid and sextant::occupancy_grid_t: cell (col, row) is
// cells[row * width + col] and covers world [origin_x + col*res, origin_x + (col+1)*res) x
// [origin_y + row*res, origin_y + (row+1)*res) in the map frame; rows go +y. The map yaw is
// assumed 0 (rotate the poses instead). Values: -1 unknown, 0..100 occupancy in percent.
// Ownership: the caller keeps `cells` alive only for the duration of the call that takes the
// view (the filter copies what it needs at construction).
#include <cstdint>

namespace sextant::particle_filter {

struct GridView {
  int width = 0;                       // [cells] columns
  int height = 0;                      // [cells] rows
  double resolution = 0.05;            // [m] cell side
  double origin_x = 0.0;               // [m] world x of the lower-left corner of cell (0, 0)
  double origin_y = 0.0;               // [m]
  const std::int8_t* cells = nullptr;  // width*height values, row-major

  [[nodiscard]] bool valid() const noexcept {
    return width > 0 && height > 0 && resolution > 0.0 && cells != nullptr;
  }
};

}  // namespace sextant::particle_filter
