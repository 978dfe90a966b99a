#include "sextant/trajectory_eval/trajectory.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace sextant::trajectory_eval {

std::string write_tum(const std::string& path, const Trajectory& t) {
  std::ofstream f(path);
  if (!f) return path + ": cannot open for writing";
  f << "# timestamp tx ty tz qx qy qz qw\n";
  char line[256];
  for (const StampedPose& p : t) {
    const double s =
        static_cast<double>(p.utime / 1000000) + static_cast<double>(p.utime % 1000000) * 1e-6;
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f 0 0 0 %.9f %.9f\n", s, p.x, p.y,
                  std::sin(0.5 * p.theta), std::cos(0.5 * p.theta));
    f << line;
  }
  f.close();
  if (!f) return path + ": write failed";
  return "";
}

std::string read_tum(const std::string& path, Trajectory& out) {
  std::ifstream f(path);
  if (!f) return path + ": cannot open";
  out.clear();
  std::string line;
  std::size_t n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(in >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) {
      return path + ":" + std::to_string(n) +
             ": expected 8 numbers 'timestamp tx ty tz qx qy qz qw'";
    }
    if (!std::isfinite(t) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(qz) ||
        !std::isfinite(qw)) {
      return path + ":" + std::to_string(n) + ": non-finite value";
    }
    const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
    if (!(norm > 1e-9)) return path + ":" + std::to_string(n) + ": zero quaternion";
    // Yaw of the rotation (ZYX convention).
    const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    out.push_back({static_cast<std::int64_t>(std::llround(t * 1e6)), x, y, yaw});
  }
  return "";
}

}  // namespace sextant::trajectory_eval
