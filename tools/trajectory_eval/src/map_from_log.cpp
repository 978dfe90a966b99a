#include "sextant/trajectory_eval/map_from_log.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace sextant::trajectory_eval {

std::string build_map_from_scans(const std::vector<datasets::LaserScanRecord>& scans,
                                 const MapBuildOptions& o, map_io::GridMap& map) {
  if (scans.empty()) return "no scans to build a map from";
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& s : scans) {
    const auto& p = s.laser_pose;
    for (std::size_t i = 0; i < s.ranges.size(); ++i) {
      const double r = s.ranges[i];
      if (!(r > 0.0) || r >= s.max_range || r > o.max_range) continue;
      const double a = p.theta + s.angle_min + static_cast<double>(i) * s.angle_increment;
      const double x = p.x + r * std::cos(a), y = p.y + r * std::sin(a);
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  occupancy_grid::GridConfig cfg;
  cfg.resolution = o.resolution;
  cfg.origin_x = std::floor((x0 - o.margin) / o.resolution) * o.resolution;
  cfg.origin_y = std::floor((y0 - o.margin) / o.resolution) * o.resolution;
  cfg.width = static_cast<int>(std::ceil((x1 + o.margin - cfg.origin_x) / o.resolution));
  cfg.height = static_cast<int>(std::ceil((y1 + o.margin - cfg.origin_y) / o.resolution));
  cfg.max_range = o.max_range;
  cfg.no_return_free_range = o.no_return_free_range;
  cfg.prob_miss = o.prob_miss;  // validated by cfg.validate() below
  if (std::string e = cfg.validate(); !e.empty()) return "map config: " + e;
  occupancy_grid::OccupancyGrid grid(cfg);
  for (const auto& s : scans) {
    occupancy_grid::ScanView v;
    v.ranges = s.ranges;
    v.angle_min = static_cast<float>(s.angle_min);
    v.angle_increment = static_cast<float>(s.angle_increment);
    v.range_min = 0.0f;
    v.range_max = static_cast<float>(s.max_range);
    (void)grid.insert_scan({s.laser_pose.x, s.laser_pose.y, s.laser_pose.theta}, v);
  }
  map = map_io::GridMap{};
  map.resolution = cfg.resolution;
  map.origin_x = cfg.origin_x;
  map.origin_y = cfg.origin_y;
  map.resize(cfg.width, cfg.height);
  if (!grid.export_occupancy(map.cells)) return "map export failed";
  return "";
}

}  // namespace sextant::trajectory_eval
