#pragma once
// Snapshots of the 2D grid: <dir>/map.yaml + map.pgm (ROS map_server, mode raw = the exact
// 0..100 / -1 cell values, lossless), <dir>/map_view.yaml + .pgm (trinary, what
// map_saver writes) and <dir>/map.png, for people and map_server. Every file is written
// atomically (write-then-rename). A restart restores verified_snapshot.hpp's copy, not these.
#include <sextant/io/grid_map.hpp>
#include <string>
#include <vector>

#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace sextant::mapper {

// Exports `grid` to `scratch` (resized on first use) and writes the snapshot. "" or error.
[[nodiscard]] std::string save_grid_snapshot(const std::string& dir,
                                             const occupancy_grid::OccupancyGrid& grid,
                                             std::vector<std::int8_t>& scratch);
// The geometry of `grid` as a GridMap without cells.
[[nodiscard]] map_io::GridMap grid_header(const occupancy_grid::OccupancyGrid& grid);
// Sets `grid` from the percent cells of `m` (a raw-mode map) if `m` has the grid's geometry;
// else returns an error starting with `name` and leaves the grid untouched.
[[nodiscard]] std::string restore_grid_cells(const map_io::GridMap& m, const std::string& name,
                                             occupancy_grid::OccupancyGrid& grid);

}  // namespace sextant::mapper
