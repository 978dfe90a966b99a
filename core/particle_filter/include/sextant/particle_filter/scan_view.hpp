#pragma once
// One planar laser scan as the filter reads it (mirrors sextant::laser_scan_t, no LCM here).
// Beam i points at angle_min + i * angle_increment [rad] in the laser frame (x forward, y left);
// a range that is not finite, below range_min or at/above range_max is not a hit.
#include <cstdint>
#include <span>

namespace sextant::particle_filter {

struct ScanView {
  std::int64_t utime = 0;         // [us] scan time (odometry is interpolated to it)
  float angle_min = 0.0f;         // [rad]
  float angle_increment = 0.0f;   // [rad] signed
  float range_min = 0.0f;         // [m]
  float range_max = 0.0f;         // [m]
  std::span<const float> ranges;  // [m], not owned; read during the call only
};

}  // namespace sextant::particle_filter
