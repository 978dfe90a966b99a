#pragma once
// A non-owning view of a 2D occupancy grid, in the layout of sextant::occupancy_grid_t and
// ROS nav_msgs/OccupancyGrid (and sextant::map_io::GridMap, which the daemons hold).
//
// Cell (col, row) covers [col*res, (col+1)*res) x [row*res, (row+1)*res) in the grid frame,
// whose pose in the world ("map") frame is (origin_x [m], origin_y [m], origin_yaw [rad]).
// cells: width*height int8, row-major, row 0 = lowest y; -1 unknown, 0..100 occupancy [%].
// The caller owns the cells and keeps them alive and unchanged while the view is used.
#include <cstdint>

namespace sextant::grid_raycast {

struct GridView {
  const std::int8_t* cells = nullptr;
  int width = 0;            // [cells]
  int height = 0;           // [cells]
  double resolution = 0.0;  // [m] cell side
  double origin_x = 0.0;    // [m]
  double origin_y = 0.0;    // [m]
  double origin_yaw = 0.0;  // [rad]
};

}  // namespace sextant::grid_raycast
