#pragma once
// The localizer daemon's configuration: channels, map source, initialisation, publication, and
// the particle filter's config (sextant::particle_filter::ParticleFilterConfig, whose defaults
// are the core's: see core/particle_filter/README.md for how each was measured on Intel).
// One parameter table (add_localizer_params) drives --help, the config file and the CLI.
#include <Eigen/Core>
#include <cstdint>
#include <numbers>
#include <string>

#include "sextant/io/params.hpp"
#include "sextant/localizer/odometry_gate.hpp"
#include "sextant/particle_filter/particle_filter.hpp"

namespace sextant::localizer {

struct LocalizerConfig {
  // Channels: the log player's / simulator's names (tools/logplayer, tools/simulator) and the
  // mapper's grid channel (daemons/mapper).
  std::string odom_in = "ODOMETRY";
  std::string scan_in = "LIDAR_FRONT";
  std::string initial_pose_in = "INITIAL_POSE";
  std::string map_in = "MAP_GRID";  // used when `map` is ""
  std::string pose_out = "POSE_ESTIMATE";
  std::string particles_out = "PARTICLES";
  // map -> odom correction published with each estimate (amcl's tf): pose of odom_frame in
  // map_frame, so that map_pose = correction (+) odometry_pose.
  std::string map_to_odom_out = "MAP_TO_ODOM";
  // Any pose2d_t here (its fields are ignored) re-initialises the filter globally, uniform over
  // the free cells (amcl's global_localization service).
  std::string global_localization_in = "GLOBAL_LOCALIZATION";
  std::string map_frame = "map";  // frame of published poses; INITIAL_POSE must be in it (or "")
  std::string base_frame = "base_link";  // child_frame of published poses
  std::string odom_frame = "odom";       // child_frame of map_to_odom_out

  std::string map;  // ROS map_server YAML; "" = assemble from map_in tiles
  std::int64_t map_max_cells = std::int64_t{1}
                               << 24;  // 4096^2 cells = 205 m square at 5 cm; buffers sized from it
  int map_max_tiles = 4096;  // >= 256 tiles of 256^2 (the mapper's tile size) for the cell limit

  // Initialisation at start (and on each new map while not localized): "pose" around
  // (init_x, init_y, init_theta) with the sigmas, or "global" (uniform over free cells).
  std::string init = "pose";
  double init_x = 0.0, init_y = 0.0, init_theta = 0.0;  // [m, m, rad] amcl's initial_pose default
  double init_sigma_xy = 0.5;                           // [m] amcl initial_cov_xx = 0.5^2
  double init_sigma_theta = std::numbers::pi / 12.0;    // [rad] amcl initial_cov_aa = (pi/12)^2

  // [us] scans before this time are skipped (not used, not dropped; odometry is still buffered):
  // start localizing part-way through a log, e.g. at the first reference pose. 0 = from the start.
  std::int64_t start_utime = 0;

  // A scan newer than the newest odometry waits for odometry at or after its time, so the filter
  // interpolates the odometry at the scan instead of holding the newest pose: for odometry made
  // per scan by another daemon (icp-odometry's ICP_ODOMETRY, stamped with the scan's time and
  // published after it). Scans wait in order; when scan_wait_max_scans are waiting, the oldest
  // is used with the odometry there is (the newest held, max_odometry_hold_us), so a producer
  // that lags by up to that many scans (icp-odometry under load, a fast replay) delays the
  // estimates without losing them. Off by default: odometry sent before the scans it brackets
  // (the log player's, the simulator's) needs no wait.
  // A scan that waited scan_wait_max_s [s, daemon time: wall clock live, log time in lockstep]
  // is used with the odometry there is, so a producer that stops (icp-odometry restarting, a
  // scan it could not register) withholds no estimate for longer than that.
  bool scan_wait_for_odometry = false;
  int scan_wait_max_scans = 64;  // scan buffers reserved at start (64 x 1100 beams: 0.28 MB)
  double scan_wait_max_s = 1.0;

  double particles_period =
      1.0;  // [s] particle-set publication (for display; amcl publishes per update)
  int particles_max_published = 500;  // subsampled to this many (a 5000-particle set is 80 kB)

  // Filter (int64 seed on the command line; the core takes uint64).
  std::int64_t seed = 1;
  std::string model = "lf";  // lf = likelihood field (the core's default), mc = map correlation
  particle_filter::ParticleFilterConfig filter;
  // Odometry plausibility limits (odometry_gate.hpp); implausible samples are dropped and counted.
  OdometryGateConfig gate;

  // "" or the offending field.
  [[nodiscard]] std::string validate() const;
  // The filter config with seed/model/laser applied.
  [[nodiscard]] particle_filter::ParticleFilterConfig filter_config() const;
  // Covariance of the "pose" initialisation.
  [[nodiscard]] Eigen::Matrix3d init_covariance() const;
};

// Binds every field of `cfg` (which must outlive `params`).
void add_localizer_params(io::ParamTable& params, LocalizerConfig& cfg);

}  // namespace sextant::localizer
