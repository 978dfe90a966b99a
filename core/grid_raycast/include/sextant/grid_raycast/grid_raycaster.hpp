#pragma once
// Exact ray casting in a 2D occupancy grid: from a world pose, visit every cell the ray
// crosses, in order, until the first occupied cell or the maximum range (Amanatides & Woo,
// "A Fast Voxel Traversal Algorithm for Ray Tracing", Eurographics 1987). The range returned
// is the exact distance at which the ray enters that cell, independent of any step size.
//
// Units: metres and radians; angles counter-clockwise from +x of the world frame.
// No allocation, no exceptions, no I/O: cast() and cast_scan() are safe in a real-time loop.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "sextant/grid_raycast/grid_view.hpp"

namespace sextant::grid_raycast {

struct RaycastConfig {
  // A cell with value >= occupied_threshold stops the ray. 65 = ROS map_saver's
  // threshold_occupied, so a map_server trinary map (values 0, 100, -1) behaves as drawn.
  int occupied_threshold = 65;
  // Unknown (-1) cells stop the ray too. Default false: unknown space is not an obstacle,
  // as in a partially explored map (the simulator's ground-truth maps have no unknown inside).
  bool unknown_blocks = false;
  // Leaving the grid stops the ray at the border (a hit at the exit distance, no cell).
  // Default false: outside the map nothing is hit, the ray reads max range.
  bool outside_blocks = false;

  // "" when valid, else the offending field (occupied_threshold must be in 1..100).
  [[nodiscard]] std::string validate() const;
};

struct RayHit {
  double range = 0.0;  // [m] distance to the entry point of the hit cell; max_range when !hit
  bool hit = false;    // an occupied cell (or the border, with outside_blocks) within max_range
  bool valid = false;  // false for bad input (non-finite pose or range, empty grid): range = NaN
  int col = -1;        // hit cell, -1 when none (or when the border stopped the ray)
  int row = -1;
};

class GridRaycaster {
 public:
  // The config must validate(); an invalid one is replaced by the defaults and
  // config_error() says why (a core never throws).
  explicit GridRaycaster(const RaycastConfig& config = {});

  [[nodiscard]] const RaycastConfig& config() const noexcept { return config_; }
  [[nodiscard]] const std::string& config_error() const noexcept { return config_error_; }

  // One ray from (x, y) [m] at world angle `angle` [rad], up to max_range [m] (> 0).
  // A ray that starts inside an occupied cell hits at range 0. A ray that starts outside the
  // grid is clipped to it first. Never throws; bad input returns valid == false and counts.
  [[nodiscard]] RayHit cast(const GridView& grid, double x, double y, double angle,
                            double max_range) noexcept;

  // A planar scan from sensor pose (x, y, theta) [m, m, rad] in the world frame: beam i points
  // at theta + angle_min + i * angle_increment. Writes ranges.size() ranges [m]; a beam that
  // hits nothing reads max_range; an invalid beam reads NaN. Returns the number of hits.
  int cast_scan(const GridView& grid, const Eigen::Vector3d& sensor_pose, double angle_min,
                double angle_increment, double max_range, std::span<float> ranges) noexcept;

  // Casts rejected as invalid since construction.
  [[nodiscard]] std::uint64_t invalid_casts() const noexcept { return invalid_casts_; }

 private:
  RaycastConfig config_;
  std::array<bool, 256> blocking_{};  // indexed by the cell's byte: does it stop the ray
  std::string config_error_;
  std::uint64_t invalid_casts_ = 0;
};

}  // namespace sextant::grid_raycast
