#pragma once
// Repair of odometry poses whose increments contradict the logged velocity sign.
//
// FR-079 (fr079.clf.bz2) logs every backing-up manoeuvre (ODOM tv < 0, 308 of 8,951 records)
// with pose increments pointing *forward*: the pose was integrated with |tv|. At t = 184 s the
// logged pose goes 0.7 m forward while the reference goes 0.6 m back, and the filter is lost.
// The rule applied here is generic, not tied to a log: an ODOM increment whose translation in the
// previous pose's frame points forward (x > 0) while the mean reported tv over it is negative is
// mirrored (translation negated, rotation kept), which is what integrating the signed tv gives
// (midpoint integration: d = tv dt (cos, sin)(theta + w dt / 2)). Logs whose increments already
// agree with tv (Intel has no tv < 0) are unchanged.
// The FLASER odom_* poses get the same treatment: each is re-expressed from the preceding ODOM
// record's repaired pose (its residual increment mirrored under the same rule).
#include <cstddef>

#include "sextant/datasets/carmen_reader.hpp"

namespace sextant::trajectory_eval {

struct OdometryRepairStats {
  std::size_t odom_mirrored = 0;   // ODOM increments mirrored
  std::size_t scans_mirrored = 0;  // FLASER residual increments mirrored
};

// Rewrites log.odometry[].pose and log.front_scans[].robot_pose in place (both must be sorted by
// utime, as read from a CARMEN log they nearly are: records out of order are left as they are).
OdometryRepairStats repair_reverse_odometry(datasets::CarmenLog& log);

}  // namespace sextant::trajectory_eval
