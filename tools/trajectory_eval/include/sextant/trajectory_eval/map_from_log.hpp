#pragma once
// An occupancy map built with the mapper's core (sextant::occupancy_grid) from the scans of a
// corrected log at their corrected laser poses, sized to the scans' extent.
#include <string>
#include <vector>

#include "sextant/datasets/carmen_records.hpp"
#include "sextant/map_io/grid_map.hpp"

namespace sextant::trajectory_eval {

struct MapBuildOptions {
  double resolution = 0.05;   // [m] the mapper's default (issue 4 asks for 5 cm Intel/FR-079 maps)
  double max_range = 30.0;    // [m] beams used up to this range (the mapper's default)
  double margin = 1.0;        // [m] around the extent of the scan endpoints
};

// "" on success; `map` receives -1 unknown / 0..100 cells.
[[nodiscard]] std::string build_map_from_scans(const std::vector<datasets::LaserScanRecord>& scans,
                                               const MapBuildOptions& options, map_io::GridMap& map);

}  // namespace sextant::trajectory_eval
