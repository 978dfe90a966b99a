#pragma once
// Runs the particle filter over a Radish raw log offline (events in time order, one filter
// update per scan when the robot moved enough), optionally with a kidnapping cut.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "sextant/particle_filter/particle_filter.hpp"
#include "sextant/trajectory_eval/radish_log.hpp"

namespace sextant::trajectory_eval {

struct OfflineOptions {
  particle_filter::ParticleFilterConfig filter;
  bool flaser_odometry = false;  // odometry from FLASER odom_* at scan time instead of ODOM records
  std::size_t start_scan = 0;    // first raw scan used
  bool global_init = false;      // uniform over free cells instead of init_pose/init_cov
  Pose2 init_pose;
  Eigen::Matrix3d init_cov = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.035 * 0.035).asDiagonal();
  std::size_t max_updates = 0;               // stop after this many filter updates (0 = to the end)
  std::optional<std::size_t> cut_at_update;  // kidnap: after this many updates, skip cut_seconds
  double cut_seconds = 60.0;
  // [us] the scans were taken this long before their stamps (transfer and driver delay): the
  // filter gets each scan at stamp - scan_latency_us (odometry interpolated there), and the
  // step's pose is the estimate at that time, the time the reference pose (the corrected pose
  // of that scan) refers to. 0 = the stamp as logged.
  std::int64_t scan_latency_us = 0;
};

struct OfflineStep {
  std::size_t scan = 0;    // raw scan index
  std::int64_t utime = 0;  // [us]
  Pose2 pose;              // estimate at the scan time (carried by odometry between updates)
  bool updated = false;    // a filter update ran on this scan
  bool localized = false;
  int modes = 0;  // the estimate's mode count
  double second_mode_weight = 0.0;
  double inlier_fraction = 0.0;       // the estimate's scan fit (Estimate::inlier_fraction)
  double w_fast = 0.0, w_slow = 0.0;  // the recovery averages after this scan
  std::uint64_t sensor_resets = 0;    // global candidate searches so far
  int particles = 0;
  std::size_t updates = 0;  // updates so far
  bool after_cut = false;
  double cpu_seconds = 0.0;  // thread CPU time of this scan's update() call
};

// The steps, one per raw scan fed to the filter. `stats` receives the filter's counters.
[[nodiscard]] std::vector<OfflineStep> run_offline(const RadishRun& run,
                                                   const particle_filter::GridView& map,
                                                   const OfflineOptions& options,
                                                   particle_filter::Stats* stats = nullptr);

}  // namespace sextant::trajectory_eval
