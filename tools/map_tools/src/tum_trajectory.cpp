#include "sextant/map_tools/tum_trajectory.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace sextant::map_tools {

std::string read_tum(const std::filesystem::path& path, std::vector<TumPose>& out) {
  out.clear();
  std::ifstream in(path);
  if (!in) return path.string() + ": cannot open";
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream is(line);
    TumPose p;
    if (!(is >> p.t >> p.x >> p.y >> p.z >> p.qx >> p.qy >> p.qz >> p.qw))
      return path.string() + ":" + std::to_string(n) + ": expected 8 numbers 't x y z qx qy qz qw'";
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      return path.string() + ":" + std::to_string(n) + ": non-finite position";
    out.push_back(p);
  }
  return "";
}

std::string write_tum(const std::filesystem::path& path, const std::vector<TumPose>& poses) {
  std::ofstream out(path);
  if (!out) return path.string() + ": cannot write";
  out << "# t x y z qx qy qz qw\n";
  char buf[256];
  for (const TumPose& p : poses) {
    std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", p.t, p.x, p.y, p.z,
                  p.qx, p.qy, p.qz, p.qw);
    out << buf;
  }
  return out ? "" : path.string() + ": write failed";
}

std::vector<map_io::MapPoint> planar_positions(const std::vector<TumPose>& poses) {
  std::vector<map_io::MapPoint> out;
  out.reserve(poses.size());
  for (const TumPose& p : poses) out.push_back({p.x, p.y});
  return out;
}

}  // namespace sextant::map_tools
