#pragma once
// Timestamped planar trajectories and their TUM text form (what `evo` reads):
//   timestamp[s] tx ty tz qx qy qz qw      one pose per line, '#' comments
// Planar poses are written with z = 0 and the yaw-only quaternion (0, 0, sin(t/2), cos(t/2)).
#include <cstdint>
#include <string>
#include <vector>

namespace sextant::trajectory_eval {

struct StampedPose {
  std::int64_t utime = 0;  // [us]
  double x = 0.0;          // [m]
  double y = 0.0;          // [m]
  double theta = 0.0;      // [rad]
};

using Trajectory = std::vector<StampedPose>;

// Writes `t` to `path`; "" on success, else "path: what".
[[nodiscard]] std::string write_tum(const std::string& path, const Trajectory& t);
// Reads a TUM file (yaw from the quaternion; a non-planar rotation is projected on yaw).
// "" on success, else "path:line: what".
[[nodiscard]] std::string read_tum(const std::string& path, Trajectory& out);

}  // namespace sextant::trajectory_eval
