#pragma once
// Shared by the mapper tests and benchmarks: the scans of a Radish corrected CARMEN log with
// their laser poses, and the same beams as OctoMap point clouds in the plane z = 0.
// Data: ../shared/data/radish (Radish repository, CC-BY; see MANIFEST.md).
#include <octomap/octomap.h>

#include <cmath>
#include <sextant/datasets/carmen_reader.hpp>
#include <string>
#include <vector>

#include "sextant/occupancy_grid/occupancy_grid.hpp"

namespace sextant::mapper_test {

struct RadishScans {
  std::vector<datasets::LaserScanRecord> scans;  // front scans in file order
  std::string error;                             // "" on success
};

inline RadishScans load_radish(const std::string& path) {
  RadishScans out;
  datasets::CarmenLog log;
  // Lenient: intel-corrected.log.gz has a malformed ODOM timestamp (line 15093); the reader skips
  // and counts such lines. All 910 FLASER lines are well formed (checked by the callers).
  out.error = datasets::read_carmen_log(path, log, datasets::ReadPolicy::kLenient);
  out.scans = std::move(log.front_scans);
  return out;
}

inline occupancy_grid::ScanView scan_view(const datasets::LaserScanRecord& s) {
  occupancy_grid::ScanView v;
  v.ranges = s.ranges;
  v.angle_min = static_cast<float>(s.angle_min);
  v.angle_increment = static_cast<float>(s.angle_increment);
  v.range_min = 0.0f;
  v.range_max = static_cast<float>(s.max_range);
  return v;
}

inline occupancy_grid::Pose2 laser_pose(const datasets::LaserScanRecord& s) {
  return {s.laser_pose.x, s.laser_pose.y, s.laser_pose.theta};
}

// The beam endpoints of one scan at z = 0 (world frame) and the sensor origin, for OctoMap.
// Angles computed in double exactly as OccupancyGrid does.
inline void to_octomap_cloud(const datasets::LaserScanRecord& s, octomap::Pointcloud& cloud,
                             octomap::point3d& origin) {
  cloud.clear();
  cloud.reserve(s.ranges.size());
  const float fmin = static_cast<float>(s.angle_min);
  const float finc = static_cast<float>(s.angle_increment);
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const double a = s.laser_pose.theta + fmin + static_cast<double>(i) * finc;
    const double r = s.ranges[i];
    cloud.push_back(static_cast<float>(s.laser_pose.x + r * std::cos(a)),
                    static_cast<float>(s.laser_pose.y + r * std::sin(a)), 0.0f);
  }
  origin = octomap::point3d(static_cast<float>(s.laser_pose.x), static_cast<float>(s.laser_pose.y),
                            0.0f);
}

// octomap_server's sensor model (hit 0.7, miss 0.4, clamping 0.12 / 0.97).
inline void set_octomap_server_model(octomap::OcTree& tree) {
  tree.setProbHit(0.7);
  tree.setProbMiss(0.4);
  tree.setClampingThresMin(0.12);
  tree.setClampingThresMax(0.97);
}

}  // namespace sextant::mapper_test
