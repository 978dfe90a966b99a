#pragma once
// LCM scans -> points for sextant::lidar_odometry, into caller-owned buffers sized at start.
//
// laser_scan_t (sensor frame, x forward, y left): beam i at angle angle_min + i * angle_increment
// [rad] with range r [m] becomes (r cos a, r sin a). A beam is used when r is finite,
// r >= range_min, r > 0 and r < range_max (r >= range_max is a max-range "no return" reading,
// not an error). NaN / Inf / negative ranges are counted as invalid.
// point_cloud_t: every finite point is used, non-finite ones are counted as invalid.
// More usable points than the buffer holds: a uniform stride keeps at most out.size() of them
// (the rest are counted as decimated), so the buffer never grows.
#include <Eigen/Core>
#include <cstddef>
#include <sextant/laser_scan_t.hpp>
#include <sextant/point_cloud_t.hpp>
#include <span>

namespace sextant::icp_odometry {

struct ConversionCounts {
  std::size_t points = 0;     // written to the output buffer
  std::size_t invalid = 0;    // NaN, Inf, negative (or below range_min) readings
  std::size_t max_range = 0;  // no-return readings (2D only)
  std::size_t decimated = 0;  // usable but dropped because the buffer was full
};

// True when the scan's geometry can be used: finite angle_min, finite non-zero angle_increment,
// finite range_min >= 0 and range_max > range_min (may be +Inf), 0 <= nranges <= ranges.size()
// (only the first nranges are read: LCM 1.3 leaves a reused vector unresized for a zero count).
[[nodiscard]] bool laser_scan_header_ok(const sextant::laser_scan_t& scan);

// Requires laser_scan_header_ok(scan).
[[nodiscard]] ConversionCounts laser_scan_to_points(const sextant::laser_scan_t& scan,
                                                    std::span<Eigen::Vector2d> out);
[[nodiscard]] ConversionCounts point_cloud_to_points(const sextant::point_cloud_t& cloud,
                                                     std::span<Eigen::Vector3d> out);

}  // namespace sextant::icp_odometry
