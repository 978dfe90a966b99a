#pragma once
// CARMEN records -> Sextant LCM messages (the player's and converter's conversion rules).
//
//   FLASER / ROBOTLASER1 -> sextant::laser_scan_t on `front_scan` (frame "laser_front")
//                           + sextant::pose2d_t of the laser (FLASER x y theta / ROBOTLASER
//                           laser_*)
//                             on `pose` (frame `pose_frame`, child "laser_front")
//   RLASER / ROBOTLASER2 -> laser_scan_t on `rear_scan` (frame "laser_rear"); no pose message
//   ODOM                 -> sextant::odometry2d_t on `odometry` (frame "odom", child "base_link",
//                           v = tv, omega = rv, covariance unknown = all zero)
//                           (odometry_source kOdomRecords or kBoth)
//   PARAM                -> nothing (kept by the reader)
//   odometry_source kScans / kBoth -> the front scan's robot pose as odometry2d_t on `odometry`,
//                           stamped with the scan time and emitted before the scan, so a consumer
//                           that handles messages in order has the odometry at the scan time
//                           when the scan arrives
// Scan fields: utime = CarmenStamp::utime (the ipc_timestamp, exact decimal -> us);
// angle_min / angle_increment from the record (FLASER: -pi/2 and pi/n, see carmen_records.hpp);
// range_min = 0 (CARMEN logs state none; a 0.00 reading is therefore a valid "0 m");
// range_max = the record's max_range: 81.8 m for FLASER/RLASER (MANIFEST "no return" convention:
// a range >= range_max is not a hit, matching laser_scan_t's max-range rule) or ROBOTLASER's
// max_range field, unless the log's own no-return code was detected or given (event_source.hpp);
// intensities = ROBOTLASER remissions when there is one per beam, else none.
#include <cstdint>
#include <sextant/laser_scan_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <string>
#include <vector>

#include "sextant/datasets/carmen_records.hpp"
#include "sextant/logplayer/event.hpp"

namespace sextant::logplayer {

struct ChannelNames {
  std::string front_scan = "LIDAR_FRONT";
  std::string rear_scan = "LIDAR_REAR";
  std::string odometry = "ODOMETRY";
  std::string pose = "POSE_RECORDED";
  std::string camera = "CAMERA";
};

enum class OdometrySource : std::uint8_t { kOdomRecords, kScans, kBoth };

struct CarmenConversion {
  ChannelNames channels;
  std::string pose_frame = "odom";  // raw logs: the odometry frame; use "map" for *-corrected logs
  bool publish_pose = true;         // the recorded pose on channels.pose
  // What goes out on channels.odometry:
  //   kOdomRecords: the ODOM records (default; the logs' own odometry stream);
  //   kScans: each front scan's robot pose (FLASER odom_*, ROBOTLASER robot_* with tv/rv) at the
  //     scan time, and no ODOM record. For logs whose odometry is only inside the scan lines
  //     (mit-csail, fr-clinic), and for intel.clf, whose ODOM stamps are bunched and disagree
  //     with the scans' embedded odometry by up to 0.89 m (tools/logplayer/README.md);
  //   kBoth: both streams interleaved (the former --scan-odometry).
  OdometrySource odometry_source = OdometrySource::kOdomRecords;
};

// The robot pose of a scan line as odometry (frame "odom", child "base_link").
void to_odometry(const datasets::LaserScanRecord& in, sextant::odometry2d_t& out);

void to_laser_scan(const datasets::LaserScanRecord& in, sextant::laser_scan_t& out);
void to_pose(const datasets::LaserScanRecord& in, const std::string& frame, sextant::pose2d_t& out);
void to_odometry(const datasets::OdometryRecord& in, sextant::odometry2d_t& out);

// Appends the encoded messages of `rec` to `out` (0, 1 or 2 events).
void convert_record(const datasets::CarmenRecord& rec, const CarmenConversion& conv,
                    std::vector<Event>& out);

// Encodes any lcm-gen message into an Event.
template <typename Msg>
void encode_event(const Msg& msg, std::int64_t utime, const std::string& channel, Event& ev) {
  ev.utime = utime;
  ev.channel = channel;
  ev.data.resize(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(ev.data.data(), 0, static_cast<int>(ev.data.size()));
}

}  // namespace sextant::logplayer
