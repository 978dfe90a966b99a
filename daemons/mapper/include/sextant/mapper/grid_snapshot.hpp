#pragma once
// Snapshots of the 2D grid: <dir>/map.yaml + map.pgm (ROS map_server, mode raw = the exact
// 0..100 / -1 cell values, lossless for restore), <dir>/map_view.yaml + .pgm (trinary, what
// map_saver writes) and <dir>/map.png. Every file is written atomically (write-then-rename).
#include <string>
#include <vector>

#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace sextant::mapper {

// Exports `grid` to `scratch` (resized on first use) and writes the snapshot. "" or error.
[[nodiscard]] std::string save_grid_snapshot(const std::string& dir, const occupancy_grid::OccupancyGrid& grid,
                                             std::vector<std::int8_t>& scratch);
// Loads <dir>/map.yaml into `grid` if present and of the same geometry. Returns "" when loaded,
// "absent" when there is no snapshot, else an error (the grid is then left untouched).
[[nodiscard]] std::string load_grid_snapshot(const std::string& dir, occupancy_grid::OccupancyGrid& grid);

}  // namespace sextant::mapper
