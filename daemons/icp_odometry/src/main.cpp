// icp-odometry: lidar odometry by scan-to-local-map ICP (sextant::lidar_odometry), 2D from
// planar laser scans (laser_scan_t) or 3D from point clouds (point_cloud_t). Per scan it
// publishes the motion from the previous scan with its covariance (scan_registration_t) and the
// integrated pose (pose2d_t / pose3d_t in frame "odom"); in 2D also the integrated pose as
// odometry2d_t with the covariance accumulated from the per-scan motions, so any odometry
// consumer (the localizer) can run on it. In 2D, wheel odometry (odometry2d_t),
// interpolated to the scan time, gives the initial guess; otherwise the previous motion is
// repeated (constant velocity). A scan that does not register (too few points, low inlier
// ratio, degenerate) keeps the guess, says so in the message's source and makes the status
// DEGRADED until a scan registers again. The core is driven exactly as
// tools/icp_tools/sextant-lidar-odometry-eval drives it offline.
#include <cmath>
#include <cstdint>
#include <optional>
#include <sextant/laser_scan_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <sextant/runtime/daemon.hpp>
#include <sextant/scan_registration_t.hpp>
#include <string>
#include <vector>

#include "sextant/icp_odometry/odometry_buffer.hpp"
#include "sextant/icp_odometry/odometry_gate.hpp"
#include "sextant/icp_odometry/registration_message.hpp"
#include "sextant/icp_odometry/scan_points.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"

namespace rt = sextant::runtime;
namespace lo = sextant::lidar_odometry;
namespace io = sextant::icp_odometry;

namespace {

struct Config {
  std::string mode = "2d";              // "2d": laser_scan_t, "3d": point_cloud_t
  std::string scan_in = "LIDAR_FRONT";  // log player / simulator front laser channel
  std::string cloud_in = "POINTS";      // sextant-lidar3d-sim / sextant-pointcloud-log channel
  std::string odom_in = "ODOMETRY";     // log player / simulator wheel odometry channel
  bool use_odometry = true;             // 2D: wheel odometry as the initial guess when available
  std::string motion_out = "ICP_MOTION";
  std::string pose_out = "ICP_POSE";
  std::string pose3d_out = "ICP_POSE_3D";
  std::string odometry_out = "ICP_ODOMETRY";  // 2D: the integrated pose as odometry2d_t
  std::string odom_frame = "odom";            // frame of the integrated pose
  std::string child_frame =
      "base_link";        // 2D: frame whose pose ICP_POSE is (3D: the cloud's frame)
  double sensor_x = 0.0;  // 2D: laser pose in child_frame [m, m, rad]; simulator default 0
  double sensor_y = 0.0;
  double sensor_yaw = 0.0;
  double max_odom_extrapolation =
      0.1;  // [s] scan newer than the newest odometry: 5 samples at 50 Hz
  // [s] extrapolation velocity over at least this long: intel.clf's ODOM stamps come in bursts
  // 0.1 ms apart (README "Time association"); 0.05 s is half of a 10 Hz odometry period.
  double odom_min_baseline = 0.05;
  int odom_buffer = 256;             // odometry samples kept (2.5 s at 100 Hz)
  io::OdometryGateConfig odom_gate;  // plausibility of odometry samples (odometry_gate.hpp)
  // Core parameters; 0 = the mode's default: 2D the core's own defaults (tuned on intel.clf and
  // fr079.clf, core/lidar_odometry), 3D KISS-ICP-like values for a 16-ring indoor sweep (README).
  int max_points = 0;        // 2D core default, 3D 32768
  double voxel_size = 0.0;   // 2D core default, 3D 0.3 m
  int points_per_voxel = 0;  // 2D core default, 3D 10
  int max_voxels = 0;        // 2D core default, 3D 60000
  double max_range = 0.0;    // 2D core default (15 m, tuned on intel/fr079), 3D 30 m
  lo::LidarOdometryConfig core;
  // "auto" = the mode's default, which is the core's per-dimension default: point-to-line ("plane")
  // in 2D (all eight Radish segment ratios <= 1/3, tools/icp_tools/README.md), point-to-point in
  // 3D.
  std::string method = "auto";
  int max_iterations = 100;  // the core's default

  std::string validate() const {
    if (mode == "2d" && use_odometry && odom_in == scan_in)
      return "odom_in: must differ from scan_in";
    if (motion_out == pose_out || motion_out == pose3d_out)
      return "motion_out: must differ from pose_out/pose3d_out";
    if (odometry_out == motion_out || odometry_out == pose_out || odometry_out == pose3d_out)
      return "odometry_out: must differ from motion_out, pose_out and pose3d_out";
    if (mode == "2d" && (odometry_out == odom_in || odometry_out == scan_in))
      return "odometry_out: must differ from odom_in and scan_in (it would feed the daemon its own "
             "output)";
    if (!std::isfinite(sensor_x) || !std::isfinite(sensor_y) || !std::isfinite(sensor_yaw))
      return "sensor_x: not finite";
    return core_config().validate();
  }

  lo::LidarOdometryConfig core_config() const {
    lo::LidarOdometryConfig c = core;
    const bool d3 = mode == "3d";
    auto pick = [](auto given, auto mode3d, auto core2d, bool three) {
      return given > 0 ? static_cast<decltype(core2d)>(given)
                       : (three ? static_cast<decltype(core2d)>(mode3d) : core2d);
    };
    c.max_scan_points = pick(max_points, 32768, core.max_scan_points, d3);
    c.voxel_size = pick(voxel_size, 0.3, core.voxel_size, d3);
    c.max_points_per_voxel = pick(points_per_voxel, 10, core.max_points_per_voxel, d3);
    c.max_voxels = pick(max_voxels, 60000, core.max_voxels, d3);
    c.max_range = pick(max_range, 30.0, core.max_range, d3);
    if (d3) c.source_voxel_ratio = 1.5;  // KISS-ICP's value for sweeps (the 2D default is 0.5)
    if (method == "plane") c.method = sextant::icp::IcpMethod::kPointToPlane;
    if (method == "point") c.method = sextant::icp::IcpMethod::kPointToPoint;  // "auto": left unset
    c.max_iterations = max_iterations;
    return c;
  }
};

struct Counters {
  long scans = 0, registered = 0, fallbacks = 0, degenerate = 0, empty = 0, bad_scan = 0,
       time_backwards = 0;
  long rejected_jumps = 0;
  long invalid_points = 0, max_range = 0, downsampled = 0, odom = 0, bad_odom = 0, odom_guess = 0,
       no_odom_guess = 0;
  long odom_implausible = 0, odom_reanchors = 0;
  long last_points = 0;
  double last_inlier_ratio = 0.0;
  const char* last = "none";
};

Eigen::Isometry2d iso2(double x, double y, double theta) {
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.linear() = Eigen::Rotation2Dd(theta).toRotationMatrix();
  t.translation() = Eigen::Vector2d(x, y);
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  sextant::io::ParamTable p;
  p.add_choice("mode", "2d (laser_scan_t on scan_in) or 3d (point_cloud_t on cloud_in)", &cfg.mode,
               {{"2d", "2d"}, {"3d", "3d"}});
  p.add_channel("scan_in", "2D laser scans (sextant::laser_scan_t)", &cfg.scan_in);
  p.add_channel("cloud_in", "3D point clouds (sextant::point_cloud_t)", &cfg.cloud_in);
  p.add_channel("odom_in", "2D wheel odometry (sextant::odometry2d_t) for the initial guess",
                &cfg.odom_in);
  p.add("use_odometry", "2D: use wheel odometry as the initial guess (else constant velocity)",
        &cfg.use_odometry);
  p.add_channel("motion_out", "motion per scan (sextant::scan_registration_t)", &cfg.motion_out);
  p.add_channel("pose_out", "2D integrated pose (sextant::pose2d_t)", &cfg.pose_out);
  p.add_channel("pose3d_out", "3D integrated pose (sextant::pose3d_t)", &cfg.pose3d_out);
  p.add_channel("odometry_out",
                "2D integrated pose as odometry (sextant::odometry2d_t: pose as pose_out, cov "
                "accumulated from the motions, v/omega over the last scan interval)",
                &cfg.odometry_out);
  p.add("odom_frame", "frame of the integrated pose", &cfg.odom_frame);
  p.add("child_frame",
        "2D: frame whose pose is published (the sensor pose is composed with sensor_*)",
        &cfg.child_frame);
  p.add("sensor_x", "2D: laser position in child_frame, forward [m]", &cfg.sensor_x, -100.0, 100.0);
  p.add("sensor_y", "2D: laser position in child_frame, left [m]", &cfg.sensor_y, -100.0, 100.0);
  p.add("sensor_yaw", "2D: laser yaw in child_frame [rad]", &cfg.sensor_yaw, -10.0, 10.0);
  p.add("max_odom_extrapolation",
        "scans newer than the newest odometry by more get no odometry guess [s]",
        &cfg.max_odom_extrapolation, 0.0, 10.0);
  p.add("odom_min_baseline", "extrapolate odometry with a velocity over at least this long [s]",
        &cfg.odom_min_baseline, 0.0, 10.0);
  p.add("odom_buffer", "odometry samples kept for interpolation", &cfg.odom_buffer, 2, 1 << 20);
  p.add("odom-max-speed",
        "odometry samples moving faster from the last accepted one are dropped [m/s]",
        &cfg.odom_gate.max_speed, 1e-3, 1e6);
  p.add("odom-max-yaw-rate", "same for the yaw rate [rad/s]", &cfg.odom_gate.max_yaw_rate, 1e-3,
        1e6);
  p.add("odom-max-acceleration",
        "same for the change of speed between samples (0 = not tested) [m/s^2]",
        &cfg.odom_gate.max_acceleration, 0.0, 1e9);
  p.add("odom-gate-min-dt", "odometry rates are taken over at least this interval [s]",
        &cfg.odom_gate.min_dt, 0.0, 10.0);
  p.add("max_points",
        "points per scan kept after cropping (0 = the core default in 2D, 32768 in 3D)",
        &cfg.max_points, 0, 1 << 24);
  p.add("min_range", "beams/points nearer are dropped [m]", &cfg.core.min_range, 0.0, 1e4);
  p.add("max_range",
        "beams/points farther are dropped (0 = the core default in 2D, 30 m in 3D) [m]",
        &cfg.max_range, 0.0, 1e4);
  p.add("voxel_size", "map voxel edge (0 = the core default in 2D, 0.3 m in 3D) [m]",
        &cfg.voxel_size, 0.0, 100.0);
  p.add("points_per_voxel", "points stored per map voxel (0 = the core default in 2D, 10 in 3D)",
        &cfg.points_per_voxel, 0, 1000);
  p.add("max_voxels", "map capacity in voxels (0 = the core default in 2D, 60000 in 3D)",
        &cfg.max_voxels, 0, 1 << 24);
  p.add("local_map_radius", "map voxels farther from the sensor are dropped [m]",
        &cfg.core.local_map_radius, 0.01, 1e5);
  p.add("initial_threshold", "correspondence gate before it adapts [m]",
        &cfg.core.initial_threshold, 1e-4, 1e3);
  p.add("min_threshold", "floor of the adaptive gate [m]", &cfg.core.min_threshold, 1e-4, 1e3);
  p.add("min_motion", "motion below which the gate does not adapt [m]", &cfg.core.min_motion, 0.0,
        100.0);
  p.add_choice(
      "method",
      "ICP residual: point (point-to-point), plane (point-to-line/plane) or auto (2d plane, 3d "
      "point)",
      &cfg.method, {{"auto", "auto"}, {"point", "point"}, {"plane", "plane"}});
  p.add("max_iterations", "ICP iteration cap", &cfg.max_iterations, 1, 10000);
  p.add("convergence_epsilon", "ICP stops when a step moves less [m, rad]",
        &cfg.core.convergence_epsilon, 0.0, 1.0);
  p.add("min_inlier_ratio", "registrations with fewer matched points fall back [0, 1]",
        &cfg.core.min_inlier_ratio, 0.0, 1.0);
  p.add("fallback_on_degenerate",
        "without fusion, degenerate registrations (corridor, single wall) fall back",
        &cfg.core.fallback_on_degenerate);
  p.add("fuse_odometry",
        "2D with odometry: combine scan and odometry by information (weak directions follow the "
        "odometry)",
        &cfg.core.fuse_odometry);
  p.add("odometry_translation_noise", "wheel model: translation sigma per metre travelled [m/m]",
        &cfg.core.odometry_translation_noise, 0.0, 10.0);
  p.add("odometry_rotation_noise", "wheel model: heading sigma per radian turned [rad/rad]",
        &cfg.core.odometry_rotation_noise, 0.0, 10.0);
  p.add("odometry_rotation_per_metre", "wheel model: heading sigma per metre travelled [rad/m]",
        &cfg.core.odometry_rotation_per_metre, 0.0, 10.0);
  p.add("odometry_translation_floor", "wheel model: translation sigma floor per scan [m]",
        &cfg.core.odometry_translation_floor, 1e-6, 10.0);
  p.add("odometry_rotation_floor", "wheel model: heading sigma floor per scan [rad]",
        &cfg.core.odometry_rotation_floor, 1e-6, 10.0);
  p.add("scan_covariance_scale",
        "relative weight: the registration covariance is multiplied by this before fusion",
        &cfg.core.scan_covariance_scale, 1e-6, 1e6);
  p.add("covariance_scale",
        "calibration: published covariance (scan and wheel model alike) multiplied by this",
        &cfg.core.covariance_scale, 1e-6, 1e6);
  p.add("max_correction",
        "registrations moving the pose farther from the guess fall back (0 = off) [m]",
        &cfg.core.max_correction, 0.0, 1e4);
  p.add("max_correction_angle", "same for the rotation (0 = off) [rad]",
        &cfg.core.max_correction_angle, 0.0, 10.0);

  rt::Daemon daemon("icp_odometry", p);
  daemon.set_description(
      "Lidar odometry by scan-to-local-map ICP: 2D laser scans (+ optional wheel odometry guess) "
      "or 3D point "
      "clouds in; motion per scan with covariance, integrated pose and status out.");
  if (auto rc = daemon.configure(argc, argv, [&] { return cfg.validate(); })) return *rc;
  const lo::LidarOdometryConfig core_cfg = cfg.core_config();
  const bool d3 = cfg.mode == "3d";

  Counters n;
  std::optional<lo::LidarOdometry<2>> lo2;
  std::optional<lo::LidarOdometry<3>> lo3;
  std::vector<Eigen::Vector2d> pts2;
  std::vector<Eigen::Vector3d> pts3;
  if (d3) {
    lo3.emplace(core_cfg);
    pts3.resize(core_cfg.max_scan_points);
  } else {
    lo2.emplace(core_cfg);
    pts2.resize(core_cfg.max_scan_points);
  }
  io::OdometryBuffer odom(static_cast<std::size_t>(cfg.odom_buffer),
                          static_cast<std::int64_t>(std::llround(cfg.odom_min_baseline * 1e6)));
  io::OdometryGate odom_gate(cfg.odom_gate);
  const std::int64_t max_extrap = static_cast<std::int64_t>(cfg.max_odom_extrapolation * 1e6);
  const Eigen::Isometry2d base_T_sensor = iso2(cfg.sensor_x, cfg.sensor_y, cfg.sensor_yaw);
  const Eigen::Isometry2d sensor_T_base = base_T_sensor.inverse();

  // State between scans.
  std::int64_t last_utime = 0;  // newest scan processed
  bool any_scan = false;
  bool core_started = false;  // the core has seen a non-empty scan (its world frame is fixed)
  std::optional<Eigen::Isometry2d> prev_odom;  // odom_T_base at the previous scan, when known
  Eigen::Isometry2d origin2 =
      Eigen::Isometry2d::Identity();  // odom_T_sensor of the core's world frame

  sextant::scan_registration_t motion{};
  motion.frame.reserve(64);
  sextant::pose2d_t pose2{};
  pose2.frame = cfg.odom_frame;
  pose2.child_frame = cfg.child_frame;
  sextant::odometry2d_t odom_out{};
  odom_out.frame = cfg.odom_frame;
  odom_out.child_frame = cfg.child_frame;
  io::PoseCovariance2 pose_cov;  // of the integrated 2D pose (sensor frame)
  Eigen::Isometry2d prev_pose2 = Eigen::Isometry2d::Identity();  // odom_T_base at the last scan
  sextant::pose3d_t pose3{};
  pose3.frame = cfg.odom_frame;
  pose3.child_frame.reserve(64);
  auto motion_pub = daemon.publisher<sextant::scan_registration_t>(cfg.motion_out);
  auto pose2_pub =
      d3 ? rt::Publisher<sextant::pose2d_t>() : daemon.publisher<sextant::pose2d_t>(cfg.pose_out);
  auto pose3_pub =
      d3 ? daemon.publisher<sextant::pose3d_t>(cfg.pose3d_out) : rt::Publisher<sextant::pose3d_t>();
  auto odom_out_pub = d3 ? rt::Publisher<sextant::odometry2d_t>()
                         : daemon.publisher<sextant::odometry2d_t>(cfg.odometry_out);

  // Common bookkeeping after one core step.
  auto account = [&](const auto& r, bool first, bool guess, std::int64_t utime,
                     std::int64_t ref_utime) {
    const std::int8_t source = io::motion_source(r.status, first, guess);
    io::fill_registration(r, source, utime, ref_utime, motion);
    (void)motion_pub.publish(motion);
    n.last_points = static_cast<long>(r.scan_points);
    n.last_inlier_ratio = r.inlier_ratio;
    if (r.degenerate) ++n.degenerate;
    if (r.jump_rejected && r.status == lo::OdometryStatus::kFallback) ++n.rejected_jumps;
    if (r.status == lo::OdometryStatus::kEmptyScan) ++n.empty;
    if (source == sextant::scan_registration_t::SOURCE_ICP) {
      ++n.registered;
      n.last = "registered";
      daemon.set_state(sextant::daemon_status_t::STATE_RUNNING);
    } else if (source != sextant::scan_registration_t::SOURCE_NONE) {
      ++n.fallbacks;
      n.last = source == sextant::scan_registration_t::SOURCE_WHEEL_ODOMETRY
                   ? "fallback_wheel_odometry"
                   : "fallback_constant_velocity";
      daemon.set_state(sextant::daemon_status_t::STATE_DEGRADED);
    } else {
      n.last = "first_scan";
      daemon.set_state(sextant::daemon_status_t::STATE_RUNNING);
    }
  };
  // A time jump the runtime confirmed on the scan or cloud input: the next scan is compared
  // with the new time base, not with the last stamp of the old one.
  daemon.on_time_jump([&](const rt::TimeJump& j) {
    if (j.channel == cfg.scan_in || j.channel == cfg.cloud_in) any_scan = false;
  });
  auto time_ok = [&](std::int64_t utime) {
    if (any_scan && utime <= last_utime) {
      ++n.time_backwards;
      return false;
    }
    return true;
  };
  auto count_conversion = [&](const io::ConversionCounts& c) {
    n.invalid_points += static_cast<long>(c.invalid);
    n.max_range += static_cast<long>(c.max_range);
    n.downsampled += static_cast<long>(c.decimated);
  };

  if (d3) {
    daemon.subscribe<sextant::point_cloud_t>(
        cfg.cloud_in, [&](const sextant::point_cloud_t& m) -> rt::Outcome {
          ++n.scans;
          if (!time_ok(m.utime)) return rt::Outcome::kDropped;
          const io::ConversionCounts c = io::point_cloud_to_points(m, pts3);
          count_conversion(c);
          const bool first = !core_started;
          const auto r = lo3->step(std::span<const Eigen::Vector3d>(pts3.data(), c.points));
          if (r.status != lo::OdometryStatus::kEmptyScan) core_started = true;
          motion.frame = m.frame;
          account(r, first, false, m.utime, any_scan ? last_utime : m.utime);
          if (core_started) {
            pose3.child_frame = m.frame;
            io::fill_pose3d(r.pose, m.utime, pose3);
            (void)pose3_pub.publish(pose3);
          }
          any_scan = true;
          last_utime = m.utime;
          return rt::Outcome::kProcessed;
        });
  } else {
    if (cfg.use_odometry) {
      daemon.subscribe<sextant::odometry2d_t>(
          cfg.odom_in, [&](const sextant::odometry2d_t& m) -> rt::Outcome {
            const io::StampedPose2 sample{m.utime, m.x, m.y, m.theta};
            if (!std::isfinite(m.x) || !std::isfinite(m.y) || !std::isfinite(m.theta) ||
                (!odom.empty() && m.utime <= odom.newest_utime())) {
              ++n.bad_odom;  // non-finite, or time not increasing
              return rt::Outcome::kDropped;
            }
            switch (odom_gate.check(sample)) {
              case io::GateVerdict::kRejected:
                ++n.odom_implausible;  // too fast, turning too fast or accelerating too hard
                return rt::Outcome::kDropped;
              case io::GateVerdict::kReanchored:
                // The odometry jumped for good: no guess may span the jump.
                ++n.odom_reanchors;
                odom.clear();
                prev_odom.reset();
                break;
              case io::GateVerdict::kAccepted:
                break;
            }
            if (!odom.push(sample)) {
              ++n.bad_odom;
              return rt::Outcome::kDropped;
            }
            ++n.odom;
            return rt::Outcome::kProcessed;
          });
    }
    // A time jump the runtime confirmed (runtime/time_guard.hpp): odometry of the old time base
    // cannot bracket scans of the new one.
    daemon.on_time_jump([&](const rt::TimeJump& j) {
      if (j.channel != cfg.odom_in) return;
      odom.clear();
      odom_gate.reset();
      prev_odom.reset();
    });
    daemon.subscribe<sextant::laser_scan_t>(
        cfg.scan_in, [&](const sextant::laser_scan_t& m) -> rt::Outcome {
          ++n.scans;
          if (!io::laser_scan_header_ok(m)) {
            ++n.bad_scan;
            return rt::Outcome::kDropped;
          }
          if (!time_ok(m.utime)) return rt::Outcome::kDropped;
          const io::ConversionCounts c = io::laser_scan_to_points(m, pts2);
          count_conversion(c);
          // Wheel-odometry guess: previous_T_current of the sensor from the odometry at both scan
          // times.
          std::optional<Eigen::Isometry2d> odom_now;
          io::StampedPose2 at;
          if (cfg.use_odometry && odom.at(m.utime, max_extrap, at) == io::OdometryLookup::kOk)
            odom_now = iso2(at.x, at.y, at.theta);
          Eigen::Isometry2d guess = Eigen::Isometry2d::Identity();
          const bool have_guess = odom_now.has_value() && prev_odom.has_value();
          if (have_guess) guess = sensor_T_base * prev_odom->inverse() * *odom_now * base_T_sensor;
          if (cfg.use_odometry && any_scan) ++(have_guess ? n.odom_guess : n.no_odom_guess);
          const bool first = !core_started;
          const auto r = lo2->step(std::span<const Eigen::Vector2d>(pts2.data(), c.points),
                                   have_guess ? &guess : nullptr);
          if (first && r.status != lo::OdometryStatus::kEmptyScan) {
            core_started = true;
            // The core's world frame is the sensor frame of this scan: anchor it in odom.
            origin2 = (odom_now ? *odom_now : Eigen::Isometry2d::Identity()) * base_T_sensor;
          }
          motion.frame = m.frame;
          account(r, first, have_guess, m.utime, any_scan ? last_utime : m.utime);
          if (core_started) {
            const Eigen::Isometry2d odom_T_base = origin2 * r.pose * sensor_T_base;
            io::fill_pose2d(odom_T_base, m.utime, pose2);
            (void)pose2_pub.publish(pose2);
            // The same pose as odometry: the first scan's is exact, each later motion adds its
            // covariance (PoseCovariance2).
            double dt = 0.0;
            if (first) {
              pose_cov.reset();
            } else {
              pose_cov.add(r.delta, r.covariance);
              // No rate across a confirmed time jump (any_scan false): the previous pose and
              // stamp belong to the old time base.
              if (any_scan) dt = 1e-6 * static_cast<double>(m.utime - last_utime);
            }
            io::fill_odometry2d(odom_T_base, first || !any_scan ? odom_T_base : prev_pose2, dt,
                                pose_cov.in_frame(odom_T_base, sensor_T_base), m.utime, odom_out);
            (void)odom_out_pub.publish(odom_out);
            prev_pose2 = odom_T_base;
          }
          prev_odom = odom_now;
          any_scan = true;
          last_utime = m.utime;
          return rt::Outcome::kProcessed;
        });
  }

  daemon.set_detail([&](std::string& d) {
    auto kv = [&](const char* k, long v) {
      d += k;
      d += '=';
      d += std::to_string(v);
      d += ' ';
    };
    d += "mode=";
    d += cfg.mode;
    d += " last=";
    d += n.last;
    d += ' ';
    kv("scans", n.scans);
    kv("registered", n.registered);
    kv("fallbacks", n.fallbacks);
    kv("degenerate", n.degenerate);
    kv("rejected_jumps", n.rejected_jumps);
    kv("empty", n.empty);
    kv("bad_scan", n.bad_scan);
    kv("time_backwards", n.time_backwards);
    kv("invalid_points", n.invalid_points);
    kv("max_range_beams", n.max_range);
    kv("downsampled", n.downsampled);
    kv("points", n.last_points);
    d += "inlier_ratio=";
    d += std::to_string(n.last_inlier_ratio).substr(0, 5);
    if (!d3) {
      d += ' ';
      kv("odom", n.odom);
      kv("bad_odom", n.bad_odom);
      kv("odom_implausible", n.odom_implausible);
      kv("odom_reanchors", n.odom_reanchors);
      kv("odom_guess", n.odom_guess);
      kv("no_odom_guess", n.no_odom_guess);
      d.pop_back();
    }
  });
  return daemon.run();
}
