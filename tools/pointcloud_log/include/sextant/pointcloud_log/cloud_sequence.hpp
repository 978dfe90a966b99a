#pragma once
// A folder of point-cloud files as a timed sequence, for sextant-pointcloud-log.
//
// Files: every regular file of the folder whose extension is .pcd, .ply or .vtk (any case),
// sorted by file name (byte-wise, so zero-padded numbers sort in time order).
// Times [us]: start_utime + round(k * 1e6 / rate) for cloud k, or from a timestamps file:
// one line per cloud, "SECONDS" (in the sorted order) or "FILENAME SECONDS" (any order, every
// file named once); '#' starts a comment; times must increase along the sorted files.
// Ground truth (optional): a TUM trajectory file "t x y z qx qy qz qw" with one line per cloud in
// the sorted order (its t is not used: each pose takes its cloud's time).
// Every function returns "" on success, else "<file>:<line>: <what>" (line 0 = whole file).
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace sextant::pointcloud_log {

[[nodiscard]] std::string list_cloud_files(const std::string& folder,
                                           std::vector<std::string>& paths);

// Integer-exact decimal seconds -> microseconds (half away from zero on the 7th digit).
[[nodiscard]] bool seconds_to_utime(const std::string& text, std::int64_t& utime);

[[nodiscard]] std::string read_timestamps(const std::string& file,
                                          const std::vector<std::string>& paths,
                                          std::vector<std::int64_t>& utimes);

struct Pose3 {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // unit
};
[[nodiscard]] std::string read_tum_poses(const std::string& file, std::size_t expected,
                                         std::vector<Pose3>& poses);

}  // namespace sextant::pointcloud_log
