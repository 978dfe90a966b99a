#pragma once
// TUM RGB-D trajectory files: one pose per line "t x y z qx qy qz qw" (seconds, metres, unit
// quaternion), '#' comments. Used to draw trajectories on maps.
#include <filesystem>
#include <sextant/io/map_crop.hpp>
#include <string>
#include <vector>

namespace sextant::map_tools {

struct TumPose {
  double t = 0.0;
  double x = 0.0, y = 0.0, z = 0.0;
  double qx = 0.0, qy = 0.0, qz = 0.0, qw = 1.0;
};

// "" on success, else "file:line: what".
[[nodiscard]] std::string read_tum(const std::filesystem::path& path, std::vector<TumPose>& out);
// Planar poses (yaw about z) to TUM text; "" on success.
[[nodiscard]] std::string write_tum(const std::filesystem::path& path,
                                    const std::vector<TumPose>& poses);
// The poses' (x, y), e.g. to keep a trajectory inside a map crop (map_io::known_cells_box).
[[nodiscard]] std::vector<map_io::MapPoint> planar_positions(const std::vector<TumPose>& poses);

}  // namespace sextant::map_tools
