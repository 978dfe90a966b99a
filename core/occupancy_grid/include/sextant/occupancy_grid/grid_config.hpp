#pragma once
// Configuration of the fixed-capacity 2D log-odds occupancy grid.
#include <cstdint>
#include <string>

namespace sextant::occupancy_grid {

// How beams are traced through the cells.
enum class RayTraversal : std::uint8_t {
  // Integer Bresenham between the sensor cell and the end cell (8-connected, max(|dx|,|dy|)
  // cells): the classic grid-mapping trace, fastest.
  kBresenham = 0,
  // Exact segment traversal from the sensor's true position (4-connected, |dx|+|dy| cells,
  // Amanatides & Woo): the 2D analogue of OctoMap's computeRayKeys, for OctoMap-consistent maps.
  kExactDda = 1,
  // Integer Bresenham, 4-connected, from the sensor's true position at 1/65536-cell precision
  // (bresenham.hpp): integer stepping like kBresenham, the cells of kExactDda (up to the
  // fixed-point rounding), so it agrees with OctoMap's z = 0 slice where kBresenham's 8-connected
  // rays leave far-field gaps.
  kBresenham4 = 2,
};

// Geometry, sensor model and sensor mounting of one OccupancyGrid.
// Frames: the map frame is planar (x, y) [m]; the robot pose is given in it; the sensor pose
// is robot pose (+) sensor offset (offset expressed in the robot frame, REP-103 axes).
// Memory is width * height * 3 bytes (2-byte cell + 1-byte scan stamp; 2 bytes without
// update_once_per_scan), allocated once at construction.
struct GridConfig {
  // [m] cell side. 5 cm: the resolution of the Intel / fr079 maps and of tests/bench/mapper.
  double resolution = 0.05;
  // [m] world position of the lower-left corner of cell (0, 0), as in ROS map_server's origin.
  // Keep it a multiple of `resolution` to make cell borders coincide with OctoMap's voxel borders
  // (OctoMap puts a border at every integer multiple of its resolution).
  double origin_x = -50.0;
  double origin_y = -50.0;
  // [cells] map extent; the default 2000 x 2000 at 5 cm covers 100 m x 100 m (16 MB), enough for
  // the Radish buildings (intel ~ 40 m, fr079 ~ 45 m). Limits: each <= 2^20, width * height < 2^31.
  int width = 2000;
  int height = 2000;

  // Inverse sensor model, probabilities in (0, 1): octomap_server defaults
  // (sensor_model/hit 0.7, sensor_model/miss 0.4, sensor_model/min 0.12, sensor_model/max 0.97).
  double prob_hit = 0.7;
  double prob_miss = 0.4;  // its log-odds increment logit(prob_miss) - logit(prior) must be >= -8
  double clamp_min = 0.12;
  double clamp_max = 0.97;
  // Prior occupancy of an unobserved cell; 0.5 (log-odds 0) as OctoMap creates new nodes.
  // Must lie in (prob_miss, prob_hit) so hits raise and misses lower the log-odds.
  double prior = 0.5;
  // A cell whose probability is >= this is occupied, below it free: OctoMap's default
  // occupancy threshold (OcTree::setOccupancyThres default 0.5).
  double occupied_threshold = 0.5;

  // [m] beams longer than this (or max-range readings) mark free space up to this distance and
  // no endpoint, as octomap_server's max_range. 30 m: the setting of tests/bench/mapper.
  double max_range = 30.0;
  // [m] a no-return reading (>= the scan's range_max) marks free space up to
  // min(this, max_range, range_max); <= 0 ignores no-return beams (counted, no cells). Default
  // = max_range, as OctoMap treats such a far point. Lower it for sensors whose "no return"
  // also happens on dark or glass surfaces (CARMEN SICK logs: 81.91 m readings through walls).
  double no_return_free_range = 30.0;
  // [m] readings below this are invalid in addition to the scan's own range_min.
  double min_range = 0.0;

  // Sensor offset in the robot frame: [m] x forward, y left, [rad] yaw. 0 = sensor at robot.
  // (The Radish corrected logs already give the laser pose, so 0 there.)
  double sensor_x = 0.0;
  double sensor_y = 0.0;
  double sensor_yaw = 0.0;

  // 4-connected integer Bresenham by default: on the Intel corrected log it agrees with
  // OctoMap's z = 0 slice on 0.99999 of the 874,206 cells either map knows where 8-connected
  // Bresenham reaches 0.846 (its rays leave unvisited cells between neighbouring beams in the
  // far field; tests/mapper_octomap), and 4-connected rays cannot slip through a diagonal wall
  // between two of its cells. It visits |dx| + |dy| cells per ray instead of max(|dx|, |dy|)
  // (+34% on Intel), the price measured in tests/bench/mapper. kBresenham stays for classic
  // 8-connected maps; kExactDda reproduces OctoMap's ray cells in floating point.
  RayTraversal traversal = RayTraversal::kBresenham4;

  // true: each cell at most one update per scan, hits win (OctoMap insertPointCloud semantics).
  // false: every ray visit updates (classic; ~1.5x faster here, see tests/bench/mapper).
  bool update_once_per_scan = true;

  // Threads that insert one scan (the calling thread included): 1..4. Used by the default
  // traversal when the sensor is inside the map; the other traversals run on one thread. Each
  // thread owns a range of rows (cut inside a row where needed), so no two threads write the
  // same cell, and computes the scan's end points itself; the map is the same whatever the
  // thread count (tests/mapper_grid). Default 1: on a robot computer the daemons share the
  // cores, and a helper thread that waits for a core another process holds makes the scan wait
  // too, while one thread needs well under 1 % of a core for a 5 Hz lidar (the whole Intel log,
  // 910 scans, is tens of ms; tests/bench/mapper). More threads pay only on an idle machine.
  // A helper thread waits by spinning up to 200 us after each scan, then sleeps.
  int threads = 1;

  // Largest beam count accepted per scan; larger scans are rejected and counted (SICK LMS: 361,
  // Hokuyo UTM-30LX: 1081). Sizes the per-beam end point buffers (25 bytes per beam).
  int max_beams = 1081;
  // [m] robot poses with |x| or |y| beyond this are treated as bad data (guards the float->int
  // cell conversion).
  double max_abs_coordinate = 1.0e6;

  // "" when valid, else a message naming the first bad field.
  [[nodiscard]] std::string validate() const;
};

}  // namespace sextant::occupancy_grid
