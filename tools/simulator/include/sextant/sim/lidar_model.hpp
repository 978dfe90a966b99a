#pragma once
// Simulated planar lidar: exact ray casting in the ground-truth map (sextant::grid_raycast)
// from the sensor pose, then, per beam and in this order of precedence:
//   garbage (probability garbage_prob): one of NaN, +inf, -1, 1e9 or a uniform value in
//     [range_min, range_max) — for testing consumers' robustness;
//   dropout (probability dropout_prob): no return, reads range_max;
//   otherwise: nothing hit within range_max -> range_max; a hit at r -> max(0, r + N(0, sigma^2)),
//     and range_max if that reaches range_max.
// Every beam draws its three random numbers (garbage, dropout, noise) whether used or not, so
// changing sigma or dropout_prob does not reshuffle the other sources; a garbage beam draws
// one or two more (its kind and value). All beams are taken at the scan time (no motion skew).
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>

#include "sextant/grid_raycast/grid_raycaster.hpp"
#include "sextant/sim/normal_sampler.hpp"

namespace sextant::sim {

struct LidarConfig {
  int beams = 360;                 // beams per scan (1 deg over a full turn)
  double fov = 2.0 * M_PI;         // [rad] field of view; a full turn has no duplicated beam
  double range_min = 0.1;          // [m] typical small 2D lidar (RPLIDAR/Hokuyo class)
  double range_max = 12.0;         // [m]
  double sigma = 0.01;             // [m] range noise standard deviation (datasheet-class 1 cm)
  double dropout_prob = 0.0;       // per beam
  double garbage_prob = 0.0;       // per beam
  Eigen::Vector3d mount{0, 0, 0};  // sensor pose in base_link: x, y [m], yaw [rad]

  // Beam i points at angle_min() + i * angle_increment() in the sensor frame.
  // Full turn (fov >= 2 pi - 1e-9): [-pi, pi) in steps of fov / beams; else centred, fov / (beams -
  // 1).
  [[nodiscard]] double angle_min() const noexcept;
  [[nodiscard]] double angle_increment() const noexcept;
  [[nodiscard]] std::string validate() const;  // "" or the offending field
};

struct LidarCounters {
  std::uint64_t beams = 0, hits = 0, dropouts = 0, garbage = 0;
};

class LidarModel {
 public:
  LidarModel(const LidarConfig& config, const grid_raycast::RaycastConfig& raycast,
             std::uint64_t seed);

  // The sensor pose in the world for a base_link pose (x, y, theta).
  [[nodiscard]] Eigen::Vector3d sensor_pose(const Eigen::Vector3d& base) const noexcept;

  // Fills ranges (size == config.beams) for the robot at `base` in `map`. No allocation.
  void scan(const grid_raycast::GridView& map, const Eigen::Vector3d& base,
            std::span<float> ranges) noexcept;

  [[nodiscard]] const LidarCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const LidarConfig& config() const noexcept { return config_; }

 private:
  LidarConfig config_;
  grid_raycast::GridRaycaster caster_;
  RandomStream rng_;
  LidarCounters counters_;
};

}  // namespace sextant::sim
