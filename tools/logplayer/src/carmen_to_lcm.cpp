#include "sextant/logplayer/carmen_to_lcm.hpp"

#include <algorithm>

namespace sextant::logplayer {

namespace ds = sextant::datasets;

namespace {
bool is_rear(const ds::LaserScanRecord& s) {
  return s.source == ds::LaserSource::kRear || s.source == ds::LaserSource::kRobotLaserRear;
}
}  // namespace

void to_laser_scan(const ds::LaserScanRecord& in, sextant::laser_scan_t& out) {
  out.utime = in.stamp.utime;
  out.frame = is_rear(in) ? "laser_rear" : "laser_front";
  out.angle_min = static_cast<float>(in.angle_min);
  out.angle_increment = static_cast<float>(in.angle_increment);
  out.range_min = 0.0f;
  out.range_max = static_cast<float>(in.max_range);
  out.nranges = static_cast<int32_t>(in.ranges.size());
  out.ranges = in.ranges;
  if (!in.remissions.empty() && in.remissions.size() == in.ranges.size()) {
    out.nintensities = out.nranges;
    out.intensities = in.remissions;
  } else {
    out.nintensities = 0;
    out.intensities.clear();
  }
}

void to_pose(const ds::LaserScanRecord& in, const std::string& frame, sextant::pose2d_t& out) {
  out.utime = in.stamp.utime;
  out.frame = frame;
  out.child_frame = is_rear(in) ? "laser_rear" : "laser_front";
  out.x = in.laser_pose.x;
  out.y = in.laser_pose.y;
  out.theta = in.laser_pose.theta;
  std::fill(std::begin(out.cov), std::end(out.cov), 0.0);
}

void to_odometry(const ds::OdometryRecord& in, sextant::odometry2d_t& out) {
  out.utime = in.stamp.utime;
  out.frame = "odom";
  out.child_frame = "base_link";
  out.x = in.pose.x;
  out.y = in.pose.y;
  out.theta = in.pose.theta;
  out.v = in.tv;
  out.omega = in.rv;
  std::fill(std::begin(out.cov), std::end(out.cov), 0.0);
}

void to_odometry(const ds::LaserScanRecord& in, sextant::odometry2d_t& out) {
  out.utime = in.stamp.utime;
  out.frame = "odom";
  out.child_frame = "base_link";
  out.x = in.robot_pose.x;
  out.y = in.robot_pose.y;
  out.theta = in.robot_pose.theta;
  out.v = in.tv;  // 0 for FLASER (not recorded there)
  out.omega = in.rv;
  std::fill(std::begin(out.cov), std::end(out.cov), 0.0);
}

void convert_record(const ds::CarmenRecord& rec, const CarmenConversion& conv,
                    std::vector<Event>& out) {
  const bool scan_odometry = conv.odometry_source != OdometrySource::kOdomRecords;
  if (rec.type == ds::RecordType::kLaser) {
    sextant::laser_scan_t scan;
    to_laser_scan(rec.laser, scan);
    const bool rear = is_rear(rec.laser);
    if (scan_odometry && !rear) {
      // Before the scan: same utime, and the reorder buffer is a stable sort.
      sextant::odometry2d_t odo;
      to_odometry(rec.laser, odo);
      out.emplace_back();
      encode_event(odo, odo.utime, conv.channels.odometry, out.back());
    }
    out.emplace_back();
    encode_event(scan, scan.utime, rear ? conv.channels.rear_scan : conv.channels.front_scan,
                 out.back());
    if (conv.publish_pose && !rear) {
      sextant::pose2d_t pose;
      to_pose(rec.laser, conv.pose_frame, pose);
      out.emplace_back();
      encode_event(pose, pose.utime, conv.channels.pose, out.back());
    }
  } else if (rec.type == ds::RecordType::kOdometry &&
             conv.odometry_source != OdometrySource::kScans) {
    sextant::odometry2d_t odo;
    to_odometry(rec.odometry, odo);
    out.emplace_back();
    encode_event(odo, odo.utime, conv.channels.odometry, out.back());
  }
}

}  // namespace sextant::logplayer
