#pragma once
// A PNG of a map with a reference (green) and an estimated (red) trajectory drawn over it,
// north (+y) up, cropped to the known cells and both trajectories plus 1 m, one pixel per map
// cell (scaled down to at most max_side pixels), with a legend and a scale bar in metres.
#include <string>

#include "sextant/io/grid_map.hpp"
#include "sextant/trajectory_eval/trajectory.hpp"

namespace sextant::trajectory_eval {

[[nodiscard]] std::string write_trajectory_png(const std::string& path, const map_io::GridMap& map,
                                               const Trajectory& reference,
                                               const Trajectory& estimate, int max_side = 2000);

}  // namespace sextant::trajectory_eval
