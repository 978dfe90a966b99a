#include "sextant/odometry_calibration/calibration_inputs.hpp"

#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <numbers>
#include <sextant/pose2d_t.hpp>
#include <sextant/wheel_ticks_t.hpp>

#include "sextant/lidar_odometry/lidar_odometry.hpp"
#include "sextant/runtime/wire_guard.hpp"
#include "sextant/wheel_odometry/wheel_odometry.hpp"

namespace sextant::odometry_calibration {

namespace {

template <class Msg>
bool decode(const lcm::LogEvent& e, Msg& m) {
  if (!runtime::wire_ok(runtime::WireLayout<Msg>::value, e.data, e.datalen)) return false;
  try {
    return m.decode(e.data, 0, e.datalen) == e.datalen;
  } catch (...) {
    return false;
  }
}

struct Tick {
  std::int64_t utime;
  double left, right;  // unwrapped
};

}  // namespace

std::string samples_from_lcm_log(const std::string& path, const std::string& ticks_channel,
                                 const std::string& reference_channel,
                                 std::vector<CalibrationSample>& out) {
  out.clear();
  lcm::LogFile log(path, "r");
  if (!log.good()) return path + ": cannot open as an LCM event log";
  std::vector<Tick> ticks;
  std::vector<sextant::pose2d_t> refs;
  std::int64_t last_l = 0, last_r = 0;
  double l = 0.0, r = 0.0;
  sextant::wheel_ticks_t t;
  sextant::pose2d_t p;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == ticks_channel) {
      if (!decode(*e, t) || t.counter_bits < 8 || t.counter_bits > 64) continue;  // garbled
      if (!ticks.empty()) {
        if (t.utime <= ticks.back().utime) continue;
        l += static_cast<double>(wheel_odometry::wrapped_delta(t.left, last_l, t.counter_bits));
        r += static_cast<double>(wheel_odometry::wrapped_delta(t.right, last_r, t.counter_bits));
      }
      last_l = t.left;
      last_r = t.right;
      ticks.push_back({t.utime, l, r});
    } else if (e->channel == reference_channel) {
      if (!decode(*e, p) || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta))
        continue;
      if (!refs.empty() && p.utime <= refs.back().utime) continue;
      refs.push_back(p);
    }
  }
  if (ticks.size() < 2) return path + ": fewer than 2 messages on " + ticks_channel;
  if (refs.empty()) return path + ": no pose2d_t on " + reference_channel;
  std::size_t k = 0;
  for (const auto& ref : refs) {
    if (ref.utime < ticks.front().utime || ref.utime > ticks.back().utime) continue;
    while (k + 1 < ticks.size() && ticks[k + 1].utime < ref.utime) ++k;
    const Tick& a = ticks[k];
    const Tick& b = ticks[std::min(k + 1, ticks.size() - 1)];
    const double f = b.utime > a.utime ? static_cast<double>(ref.utime - a.utime) /
                                             static_cast<double>(b.utime - a.utime)
                                       : 0.0;
    CalibrationSample s;
    s.utime = ref.utime;
    s.left = a.left + f * (b.left - a.left);
    s.right = a.right + f * (b.right - a.right);
    s.reference = {ref.x, ref.y, ref.theta};
    out.push_back(s);
  }
  if (out.size() < 2) return path + ": the reference poses do not overlap the ticks in time";
  return "";
}

std::string samples_from_breezyslam(const std::vector<BreezySlamRecord>& records,
                                    const IcpReferenceOptions& opt,
                                    std::vector<CalibrationSample>& out, int& registered) {
  out.clear();
  registered = 0;
  namespace lo = sextant::lidar_odometry;
  using Iso = Eigen::Isometry2d;
  // The registration alone: a reference fused with the wheel odometry would lean towards the
  // very model being calibrated.
  lo::LidarOdometryConfig icp_config;
  icp_config.fuse_odometry = false;
  lo::LidarOdometry<2> icp{icp_config};
  Iso base_T_laser = Iso::Identity();
  base_T_laser.translation() = Eigen::Vector2d(opt.laser_x, 0.0);
  const Iso laser_T_base = base_T_laser.inverse();
  const double metres_per_count =
      2.0 * std::numbers::pi * opt.wheel_radius / opt.ticks_per_revolution;
  const double deg = std::numbers::pi / 180.0;
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t k = 0; k < records.size(); ++k) {
    const BreezySlamRecord& rec = records[k];
    pts.clear();
    for (int i = 0; i < kBreezySlamBeams; ++i) {
      const double range = rec.ranges[static_cast<std::size_t>(i)];
      if (!(range > 0.02)) continue;  // 0 = no return; the URG-04LX reads >= 20 mm
      const double a =
          (-0.5 * kBreezySlamFovDeg + kBreezySlamFovDeg * i / (kBreezySlamBeams - 1)) * deg;
      pts.emplace_back(range * std::cos(a), range * std::sin(a));
    }
    Iso guess = Iso::Identity();
    if (k > 0) {
      // Nominal wheel odometry of the base, moved into the laser frame.
      const double dl = metres_per_count * static_cast<double>(rec.left - records[k - 1].left);
      const double dr = metres_per_count * static_cast<double>(rec.right - records[k - 1].right);
      const double ds = 0.5 * (dl + dr), dth = (dr - dl) / opt.track_width;
      Iso d = Iso::Identity();
      d.rotate(dth);
      d.translation() = Eigen::Vector2d(ds * std::cos(0.5 * dth), ds * std::sin(0.5 * dth));
      guess = laser_T_base * d * base_T_laser;
    }
    const auto res = icp.step(pts, k > 0 ? &guess : nullptr);
    if (res.status == lo::OdometryStatus::kRegistered) ++registered;
    const Iso world_T_base = res.pose * laser_T_base;
    CalibrationSample s;
    s.utime = rec.utime;
    s.left = static_cast<double>(rec.left);
    s.right = static_cast<double>(rec.right);
    const Eigen::Matrix2d rot = world_T_base.linear();
    s.reference = {world_T_base.translation().x(), world_T_base.translation().y(),
                   std::atan2(rot(1, 0), rot(0, 0))};
    out.push_back(s);
  }
  if (out.size() < 2) return "fewer than 2 records";
  return "";
}

}  // namespace sextant::odometry_calibration
