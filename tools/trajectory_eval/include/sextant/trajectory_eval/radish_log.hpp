#pragma once
// A Radish raw log prepared for offline localization, with its reference poses.
//
// Reference: each scan of the *-corrected log is matched to the raw scan with identical ranges
// (MANIFEST.md); its corrected laser pose, composed with the inverse front-laser offset, is the
// reference pose of the robot base at that raw scan. A dense reference for every raw scan is
// also built: the nearest matched scan's reference composed with the raw odometry increment
// from it (FLASER odom_* fields), used only to judge convergence between sparse references.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/stamp_repair.hpp"
#include "sextant/particle_filter/pose2.hpp"
#include "sextant/trajectory_eval/odometry_repair.hpp"

namespace sextant::trajectory_eval {

using particle_filter::Pose2;

struct LogEvent {
  std::int64_t utime = 0;  // [us] ipc timestamp
  bool is_scan = false;
  std::size_t index = 0;  // into RadishRun::raw.front_scans or raw.odometry
};

// [m], [rad] see RadishRun::dense_reference_checked: well inside the 0.3 m / 10 deg bounds the
// global and kidnap scores use.
inline constexpr double kDenseReferenceAgreementXy = 0.1;
inline constexpr double kDenseReferenceAgreementTheta = 0.05;

struct RadishRun {
  datasets::CarmenLog raw;
  datasets::CarmenLog corrected;
  double laser_offset_x = 0.0;   // [m] PARAM robot_frontlaser_offset (laser ahead of base)
  std::vector<LogEvent> events;  // ODOM + FLASER of the raw log sorted by utime (stable)
  std::vector<std::optional<Pose2>> reference;  // per raw scan: matched reference base pose
  std::vector<Pose2> dense_reference;           // per raw scan
  // Per raw scan: the dense reference can be trusted there -- the scan has a reference pose, or
  // it lies between two and the previous reference pose carried forward by the raw odometry and
  // the next one carried backward agree there to kDenseReferenceAgreement (MIT CSAIL's scan
  // odometry misses or invents turns of 10-15 deg between reference poses).
  std::vector<bool> dense_reference_checked;
  std::size_t matched = 0;
  OdometryRepairStats repair;  // what repair_reverse_odometry() changed in `raw` (if asked)
  datasets::StampRepairStats
      stamps;  // what repair_dropped_leading_zeros() found / changed in `raw` (if asked)
};

// Loads both logs, matches them, builds the events and references. With `repair_odometry` the
// raw log's odometry goes through repair_reverse_odometry() first (odometry_repair.hpp), so the
// filter input and the dense reference use it. With `repair_stamps` the raw log's ODOM and
// FLASER timestamps (ipc and logger) go through repair_dropped_leading_zeros() in file order
// first (stamp_repair.hpp; changes intel.clf, not fr079.clf). "" on success, else the error
// naming the file.
[[nodiscard]] std::string load_radish_run(const std::string& raw_path,
                                          const std::string& corrected_path, RadishRun& out,
                                          bool repair_odometry = true, bool repair_stamps = true);

}  // namespace sextant::trajectory_eval
