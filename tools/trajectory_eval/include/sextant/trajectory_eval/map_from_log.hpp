#pragma once
// An occupancy map built with the mapper's core (sextant::occupancy_grid) from the scans of a
// corrected log at their corrected laser poses, sized to the scans' extent.
#include <string>
#include <vector>

#include "sextant/datasets/carmen_records.hpp"
#include "sextant/io/grid_map.hpp"

namespace sextant::trajectory_eval {

struct MapBuildOptions {
  double resolution = 0.05;  // [m] the mapper's default (5 cm Intel/FR-079 maps)
  double max_range = 30.0;   // [m] beams used up to this range (the mapper's default)
  double margin = 1.0;       // [m] around the extent of the scan endpoints
  // [m] no-return readings (>= the scan's max range, 81.8 m in CARMEN logs) mark free space up
  // to this (occupancy_grid GridConfig::no_return_free_range); 0 ignores them. 0 by default, as
  // the main job's mapper runs (--no_return_free_range 0): the SICK of fr079 returns "no return"
  // on glass and dark surfaces too, and those beams, traced free for 30 m, erased the hall's
  // furniture and walls. Endpoints of fr079's corrected scans in its hall (246-268 s) within
  // 0.1 m of an obstacle: 14.9 % with 30 m, 93.9 % with 0 (tests/localizer_eval). Filter track
  // RMSE with 0 / 30 m: fr079 6.75 / 57.9 cm, Intel 5.15 / 5.16 cm.
  double no_return_free_range = 0.0;
  // Inverse sensor model miss probability (occupancy_grid GridConfig::prob_miss; the mapper's
  // own default is octomap_server's 0.4). Every beam lowers the cells it passes, so with 0.4 the
  // near side of a wall, grazed by beams ending just behind it (range noise, other viewpoints),
  // is erased and the wall moves away from where the robot saw it: only 67 % of FR-079's
  // reference endpoints lie in an obstacle cell, its reference scans fit the map 2.3 cm ahead of
  // their own poses and the filter tracks 3 cm ahead (5.8 cm RMSE). 0.46 from a sweep of 0.4-0.49
  // (track on 3 seeds, global on seed 1), then checked on both logs in global (3 seeds) and
  // kidnap (2 seeds) mode (core/particle_filter/README.md): FR-079 track 4.8 cm,
  // Intel 3.0 cm, global 49-50 / 50 on both. Cartographer's 2D
  // default miss probability (0.49) is close to 0.5 for the same reason.
  double prob_miss = 0.46;
};

// "" on success; `map` receives -1 unknown / 0..100 cells.
[[nodiscard]] std::string build_map_from_scans(const std::vector<datasets::LaserScanRecord>& scans,
                                               const MapBuildOptions& options,
                                               map_io::GridMap& map);

}  // namespace sextant::trajectory_eval
