#pragma once
// Simulated spinning 3D lidar inside an OctoMap world (e.g. ../shared/data/octomap/geb079.bt):
// `rings` beams evenly in elevation over [vfov_min, vfov_max], `beams_per_ring` evenly in
// azimuth over 360 deg, each ray-cast with OcTree::castRay and returned as the entry point into
// the first occupied voxel (getRayIntersection), plus optional Gaussian range noise.
// Frames: sensor x forward, y left, z up; points are returned in the sensor frame; poses map
// sensor to world (p_world = R p_sensor + t). Deterministic for a seed.
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace sextant::lidar3d_simulator {

struct LidarConfig {
  int rings = 16;               // Velodyne VLP-16: 16 rings
  int beams_per_ring = 900;     // VLP-16 at 10 Hz: 0.4 deg azimuth steps
  double vfov_min_deg = -15.0;  // VLP-16 vertical field of view -15..+15 deg
  double vfov_max_deg = 15.0;
  double max_range = 30.0;         // [m] rays hitting nothing within this give no point
  double range_noise_sigma = 0.0;  // [m] std dev of additive range noise (0 = exact surfaces)
  std::uint64_t seed = 1;          // noise generator seed
  [[nodiscard]] std::string validate() const;
};

struct SimPose {
  std::int64_t utime = 0;  // [us]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

class Lidar3dSimulator {
 public:
  Lidar3dSimulator(const octomap::OcTree& world, const LidarConfig& config);
  // Ray-casts one sweep from `pose`; fills `points_sensor` (cleared first). Returns hits.
  std::size_t scan(const SimPose& pose, std::vector<Eigen::Vector3f>& points_sensor);
  [[nodiscard]] const LidarConfig& config() const noexcept { return config_; }

 private:
  const octomap::OcTree& world_;
  LidarConfig config_;
  std::vector<Eigen::Vector3d> directions_;  // sensor-frame unit rays
  std::mt19937_64 rng_;
};

// `count` poses along the polyline through `waypoints` (evenly spaced by arc length), yaw along
// the direction of travel, times utime0 + k * dt_us.
[[nodiscard]] std::vector<SimPose> poses_along_path(const std::vector<Eigen::Vector3d>& waypoints,
                                                    int count, std::int64_t utime0,
                                                    std::int64_t dt_us);

// Writes OctoMap's binary scan graph (ScanGraph::writeBinary; what graph2tree reads): one node
// per scan with its sensor-frame points and pose, no edges. Returns "" or an error.
[[nodiscard]] std::string write_scan_graph(const std::string& path,
                                           const std::vector<SimPose>& poses,
                                           const std::vector<std::vector<Eigen::Vector3f>>& scans);

}  // namespace sextant::lidar3d_simulator
