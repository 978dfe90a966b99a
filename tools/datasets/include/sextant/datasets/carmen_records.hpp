#pragma once
// Plain records of a CARMEN log (.clf / .log), one per decoded line. No LCM here.
//
// Formats (../shared/data/MANIFEST.md, CARMEN logger "# message formats" header):
//   FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_timestamp hostname logger_timestamp
//   RLASER  (same as FLASER, the rear laser)
//   ODOM x y theta tv rv accel ipc_timestamp hostname logger_timestamp
//   ROBOTLASER1 type start_angle fov angular_res max_range accuracy remission_mode
//       n r1..rn n_rem [rem1..rem_nrem] laser_x laser_y laser_theta robot_x robot_y robot_theta
//       tv rv forward_safety side_safety turn_axis ipc_timestamp hostname logger_timestamp
//   ROBOTLASER2 (same as ROBOTLASER1, the rear laser)
//   PARAM name value [ipc_timestamp hostname logger_timestamp]
// Units: metres, radians, seconds. Poses are in the log's world frame: raw logs: the
// odometry frame (drifts); *-corrected logs: the SLAM-corrected map frame.
#include <cstdint>
#include <string>
#include <vector>

namespace sextant::datasets {

// A planar pose: x, y [m], theta [rad] counter-clockwise, as written in the log.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

// The three trailing fields every CARMEN message line carries.
struct CarmenStamp {
  double ipc_timestamp = 0.0;  // [s] sender clock, Unix epoch (intel, fr079) or log-relative
  // ipc_timestamp in integer microseconds, converted from the decimal TEXT (not the double):
  // integer seconds * 1e6 + the first 6 fraction digits, rounded half away from zero on the
  // 7th digit. So "976052857.337284" -> 976052857337284 exactly. Exponent notation (seen in
  // intel-corrected: "1.08499e-42") goes through the double: llround(ipc_timestamp * 1e6).
  std::int64_t utime = 0;
  std::string hostname;           // e.g. "nohost"
  double logger_timestamp = 0.0;  // [s] receive time at the logger, relative to log start
};

// FLASER / RLASER: fixed geometry implied by n (beams evenly over 180 deg starting at -90 deg;
// see beam geometry below). ROBOTLASER1: geometry read from the line.
enum class LaserSource {
  kFront,           // FLASER
  kRear,            // RLASER
  kRobotLaser,      // ROBOTLASER1: the front laser with its geometry and robot state
  kRobotLaserRear,  // ROBOTLASER2: the rear laser, same layout
};

// CARMEN's SICK "no return" convention for FLASER/RLASER: a range >= this is not a hit
// (MANIFEST.md: "a range >= 81.8 m means no return"; SICK LMS reports 81.91 m then).
inline constexpr double kCarmenNoReturnRange = 81.8;  // [m]

struct LaserScanRecord {
  LaserSource source = LaserSource::kFront;
  int laser_type = 0;  // ROBOTLASER `type` (CARMEN laser model, 0 = SICK LMS); 0 for FLASER/RLASER
  // Beam i points at angle_min + i * angle_increment [rad] in the laser frame (x forward,
  // y left). FLASER/RLASER: angle_min = -pi/2, angle_increment = pi/n for even n (180 -> 1 deg,
  // -90..+89 deg; 360 -> 0.5 deg) and pi/(n-1) for odd n (181, 361: both ends included).
  double angle_min = 0.0;        // [rad]
  double angle_increment = 0.0;  // [rad]
  double fov = 0.0;              // [rad] ROBOTLASER1 field; FLASER/RLASER: pi
  // [m] ROBOTLASER1 field; FLASER: kCarmenNoReturnRange; either replaced by the log's own
  // no-return code when one is detected or given (carmen_reader.hpp, NoReturnDetector).
  double max_range = kCarmenNoReturnRange;
  double accuracy = 0.0;          // [m] ROBOTLASER1 field; 0 for FLASER/RLASER
  int remission_mode = 0;         // ROBOTLASER1 field; 0 for FLASER/RLASER
  std::vector<float> ranges;      // [m] as written (float of the decimal text)
  std::vector<float> remissions;  // ROBOTLASER1 only; empty otherwise
  Pose2 laser_pose;  // FLASER "x y theta" / ROBOTLASER1 "laser_*": pose of the laser in the world
                     // frame (robot pose composed with PARAM robot_frontlaser_offset)
  Pose2 robot_pose;  // FLASER "odom_*" / ROBOTLASER1 "robot_*": pose of the robot base
  double tv = 0.0;   // [m/s] ROBOTLASER1 only
  double rv = 0.0;   // [rad/s] ROBOTLASER1 only
  double forward_safety = 0.0, side_safety = 0.0, turn_axis = 0.0;  // ROBOTLASER1 only
  CarmenStamp stamp;
};

struct OdometryRecord {
  Pose2 pose;          // robot base in the odometry frame
  double tv = 0.0;     // [m/s] translational velocity
  double rv = 0.0;     // [rad/s] rotational velocity
  double accel = 0.0;  // [m/s^2]
  CarmenStamp stamp;
};

struct ParamRecord {
  std::string name;        // e.g. "robot_frontlaser_offset"
  std::string value;       // the raw value token, e.g. "-0.04", "on"
  bool has_stamp = false;  // intel's PARAM lines carry only "nohost 0" (no ipc_timestamp)
  CarmenStamp stamp;
};

enum class RecordType { kLaser, kOdometry, kParam };

// What CarmenReader::next() fills. Only the member named by `type` is meaningful; the others
// keep their previous content (their vectors keep capacity so a reused record stops
// allocating once warmed up).
struct CarmenRecord {
  RecordType type = RecordType::kLaser;
  std::size_t line = 0;  // 1-based line number in the (decompressed) file
  LaserScanRecord laser;
  OdometryRecord odometry;
  ParamRecord param;
};

}  // namespace sextant::datasets
