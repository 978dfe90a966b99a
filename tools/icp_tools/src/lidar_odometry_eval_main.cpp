// sextant-lidar-odometry-eval: runs 2D lidar odometry over the raw scans of a CARMEN log and
// scores it, and the raw wheel odometry, against the corrected log's poses (matched by
// identical ranges) with relative errors over fixed-length segments.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "motion_nees.hpp"
#include "peer_exchange.hpp"
#include "segment_errors.hpp"
#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/scan_matching.hpp"
#include "sextant/io/params.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"

namespace {

constexpr const char* kProgram = "sextant-lidar-odometry-eval";

constexpr const char* kAbout =
    R"(Runs 2D scan-to-map lidar odometry on every front laser scan of the raw CARMEN log
<raw_log> (.clf, .clf.bz2, .clf.gz; laser frame), matches raw scans to the scans of the corrected
log <corrected_log> (.log, .log.gz) by identical ranges, and prints the mean relative translation
/ heading error over fixed-length segments of the corrected trajectory (--segments), for the
lidar odometry and for the raw odometry (the raw log's laser poses), the NEES of the published
covariance over the reference steps and the CPU time per scan.
Exit status: 0 ok, 1 bad input (a log, trajectory or output file), 2 a command-line error.)";

namespace lo = sextant::lidar_odometry;

struct Options {
  std::string raw_log;
  std::string corrected_log;
  lo::LidarOdometryConfig odometry;
  bool use_odometry = true;  // initial guess: the raw odometry's delta, else constant velocity
  bool time_order = false;   // process scans sorted by ipc_timestamp, else in file order
  std::string segments = "1,10";
  double laser_offset = 0.0;
  std::size_t limit = 0;  // 0: all scans
  std::string trajectory;
  std::string scans_out;
  std::string peer_trajectory;
};

Eigen::Isometry2d to_iso(const sextant::datasets::Pose2& p) {
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.linear() = Eigen::Rotation2Dd(p.theta).toRotationMatrix();
  t.translation() = Eigen::Vector2d(p.x, p.y);
  return t;
}

int bad(const std::string& what) {
  std::fprintf(stderr, "%s: %s (see --help)\n", kProgram, what.c_str());
  return 1;
}

int usage_error(const std::string& what) {
  std::fprintf(stderr, "%s: command line: %s (see --help)\n", kProgram, what.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  namespace ds = sextant::datasets;
  using sextant::icp::IcpMethod;
  Options o;
  lo::LidarOdometryConfig& core = o.odometry;
  sextant::io::ParamTable table;
  table.add_positional("raw_log", "raw CARMEN log: front laser scans with their odometry poses",
                       &o.raw_log);
  table.add_positional("corrected_log", "the same log with SLAM-corrected poses (the reference)",
                       &o.corrected_log);
  table.add_choice("prediction", "initial guess per scan: raw odometry delta or constant velocity",
                   &o.use_odometry, {{"odom", true}, {"constvel", false}});
  table.add("voxel", "map voxel size [m]", &core.voxel_size, 1e-3, 100.0);
  table.add("max_range", "beams beyond this are dropped [m]", &core.max_range, 1e-3, 1e4);
  table.add("points_per_voxel", "points stored per map voxel", &core.max_points_per_voxel,
            std::size_t{1}, std::size_t{1000});
  table.add("source_voxel_ratio", "registration source voxel = this * voxel",
            &core.source_voxel_ratio, 1e-3, 1e3);
  table.add("map_voxel_ratio", "map points voxelised at this * voxel", &core.map_voxel_ratio, 1e-3,
            1e3);
  table.add("min_threshold", "floor of the adaptive correspondence gate [m]", &core.min_threshold,
            1e-4, 1e3);
  table.add("min_motion", "adaptive threshold sampled only above this motion [m]", &core.min_motion,
            0.0, 100.0);
  table.add("map_radius", "local map radius [m]", &core.local_map_radius, 0.01, 1e5);
  table.add("max_voxels", "local map capacity in voxels", &core.max_voxels, std::size_t{1},
            std::size_t{1} << 26);
  table.add("initial_threshold", "correspondence gate before adaptation [m]",
            &core.initial_threshold, 1e-4, 1e3);
  table.add_choice(
      "method",
      "ICP residual: point (point-to-point), plane (point-to-line) or auto (the core's "
      "default for 2D)",
      &core.method,
      {{"auto", std::nullopt},
       {"point", IcpMethod::kPointToPoint},
       {"plane", IcpMethod::kPointToPlane}});
  table.add(
      "max_correction",
      "reject registrations moving the pose more than this from the prediction (<= 0: off) [m]",
      &core.max_correction, -1e4, 1e4);
  table.add("max_correction_angle", "same for the rotation (<= 0: off) [rad]",
            &core.max_correction_angle, -10.0, 10.0);
  table.add("fusion",
            "fuse each registration with the odometry prediction by information (weak directions "
            "follow the odometry)",
            &core.fuse_odometry);
  table.add("odom_trans_noise", "wheel model: translation sigma per metre travelled [m/m]",
            &core.odometry_translation_noise, 0.0, 10.0);
  table.add("odom_rot_noise", "wheel model: heading sigma per radian turned [rad/rad]",
            &core.odometry_rotation_noise, 0.0, 10.0);
  table.add("odom_rot_per_metre", "wheel model: heading sigma per metre travelled [rad/m]",
            &core.odometry_rotation_per_metre, 0.0, 10.0);
  table.add("odom_trans_floor", "wheel model: translation sigma floor per step [m]",
            &core.odometry_translation_floor, 1e-6, 10.0);
  table.add("odom_rot_floor", "wheel model: heading sigma floor per step [rad]",
            &core.odometry_rotation_floor, 1e-6, 10.0);
  table.add("scan_cov_scale", "registration covariance multiplied by this before fusion",
            &core.scan_covariance_scale, 1e-6, 1e6);
  table.add("cov_scale", "published covariance calibration (scan and wheel model alike)",
            &core.covariance_scale, 1e-6, 1e6);
  table.add_choice(
      "scan_order",
      "process scans in file order or sorted by their ipc_timestamp, as a time-ordered "
      "LCM log delivers them (the corrected log's poses are matched by ranges either way)",
      &o.time_order, {{"file", false}, {"time", true}});
  table.add("segments", "segment lengths L1,L2,... [m]", &o.segments);
  table.add("laser_offset",
            "score lidar and wheel poses composed with this forward offset, i.e. as the pose of a "
            "frame this far ahead of the laser (lever-arm check) [m]",
            &o.laser_offset, -100.0, 100.0);
  table.add("limit", "only the first this many scans (0: all)", &o.limit, std::size_t{0},
            std::size_t{1000000000});
  table.add("trajectory", "write \"raw_index x y theta\" of every estimated pose to this file",
            &o.trajectory);
  table.add(
      "scans_out",
      "write the points given to the odometry, per scan, with the raw index, stamp and raw "
      "laser pose (binary, peer_exchange.hpp), for a peer odometry to run on exactly the same "
      "input",
      &o.scans_out);
  table.add("peer_trajectory",
            "also score this file (\"raw_index x y theta\" for every raw scan, as --trajectory "
            "writes) with the same reference poses and segments: one \"peer segment\" line per "
            "length, ratios to the wheel and lidar",
            &o.peer_trajectory);
  sextant::io::parse_command_line_or_exit(table, argc, argv, kProgram, kAbout);
  std::vector<double> lengths;
  if (auto e = sextant::icp_tools::parse_segment_lengths(o.segments, lengths); !e.empty())
    return usage_error("--segments: " + e);
  const lo::LidarOdometryConfig& cfg = o.odometry;
  if (auto e = cfg.validate(); !e.empty()) return usage_error(e);

  ds::CarmenLog raw, corr;
  std::fprintf(stderr, "reading %s ...\n", o.raw_log.c_str());
  if (auto e = ds::read_carmen_log(o.raw_log, raw); !e.empty()) return bad(e);
  std::fprintf(stderr, "reading %s ...\n", o.corrected_log.c_str());
  if (auto e = ds::read_carmen_log(o.corrected_log, corr); !e.empty()) return bad(e);
  const std::size_t n_scans =
      o.limit > 0 ? std::min(o.limit, raw.front_scans.size()) : raw.front_scans.size();
  if (n_scans < 2) return bad(o.raw_log + ": fewer than 2 front laser scans");
  // Processing order: file order, or by timestamp (stable), which is what a converter that sorts
  // by utime hands a daemon (intel.clf's FLASER stamps go back by up to 0.9 s in file order).
  std::vector<std::size_t> order(n_scans);
  for (std::size_t k = 0; k < n_scans; ++k) order[k] = k;
  if (o.time_order) {
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return raw.front_scans[a].stamp.utime < raw.front_scans[b].stamp.utime;
    });
  }
  std::size_t out_of_order = 0;
  for (std::size_t k = 1; k < n_scans; ++k) out_of_order += order[k] != order[k - 1] + 1 ? 1 : 0;
  // The peer's poses are read before the run so a bad file fails in seconds, not after it.
  std::vector<Eigen::Isometry2d> peer;
  if (!o.peer_trajectory.empty()) {
    if (auto e = sextant::icp_tools::read_pose_table(o.peer_trajectory, n_scans, peer); !e.empty())
      return bad(e);
  }
  std::ofstream scans_out;
  if (!o.scans_out.empty()) {
    scans_out.open(o.scans_out, std::ios::binary);
    if (!scans_out) return bad(o.scans_out + ": cannot write");
    sextant::icp_tools::write_scan_file_header(scans_out);
  }

  lo::LidarOdometry<2> odom(cfg);
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(4096);
  std::vector<Eigen::Isometry2d> estimate(n_scans, Eigen::Isometry2d::Identity());
  // Per processed scan (processing order): the published delta and its covariance.
  std::vector<Eigen::Isometry2d> step_delta(n_scans, Eigen::Isometry2d::Identity());
  std::vector<Eigen::Matrix3d> step_cov(n_scans, Eigen::Matrix3d::Zero());
  std::vector<std::size_t> position(n_scans, 0);
  // Laser poses in the odometry frame; the lidar estimate starts at the first one so the
  // trajectories share a frame (segment errors are frame-invariant anyway).
  const Eigen::Isometry2d origin = to_iso(raw.front_scans[order[0]].laser_pose);
  double cpu_s = 0.0;
  lo::OdometryResult<2> last;
  double max_accepted_correction = 0.0, max_accepted_angle = 0.0;
  for (std::size_t j = 0; j < n_scans; ++j) {
    const std::size_t k = order[j];
    const auto& s = raw.front_scans[k];
    pts.clear();
    for (std::size_t b = 0; b < s.ranges.size(); ++b) {
      const double r = s.ranges[b];
      if (!(r < s.max_range)) continue;  // CARMEN no-return (>= 81.8 m)
      const double a = s.angle_min + static_cast<double>(b) * s.angle_increment;
      pts.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    Eigen::Isometry2d delta = Eigen::Isometry2d::Identity();
    if (j > 0)
      delta = to_iso(raw.front_scans[order[j - 1]].laser_pose).inverse() * to_iso(s.laser_pose);
    const std::clock_t c0 = std::clock();
    last = odom.step(pts, o.use_odometry && j > 0 ? &delta : nullptr);
    cpu_s += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    if (scans_out.is_open())
      sextant::icp_tools::write_scan_record(scans_out, k, s.stamp.ipc_timestamp,
                                            to_iso(s.laser_pose), pts);
    if (last.status == lo::OdometryStatus::kRegistered) {
      max_accepted_correction = std::max(max_accepted_correction, last.correction);
      max_accepted_angle = std::max(max_accepted_angle, last.correction_angle);
    }
    estimate[k] = origin * last.pose;
    step_delta[j] = last.delta;
    step_cov[j] = last.covariance;
    position[k] = j;
    if ((j + 1) % 2000 == 0) std::fprintf(stderr, "  %zu / %zu scans\n", j + 1, n_scans);
  }
  if (scans_out.is_open()) {
    scans_out.close();
    if (!scans_out) return bad(o.scans_out + ": write failed");
  }
  const auto& c = odom.counters();
  std::printf(
      "scans %zu (order %s, %zu out of file order) registered %zu fallbacks %zu (rejected jumps "
      "%zu) empty %zu "
      "degenerate %zu map_refused %zu final_gate %.3f m fusion %s\n",
      c.scans, o.time_order ? "time" : "file", out_of_order, c.registered, c.fallbacks,
      c.rejected_jumps, c.empty_scans, c.degenerate, c.map_points_refused, last.threshold,
      cfg.fuse_odometry ? "on" : "off");
  std::printf("largest accepted correction from the prediction: %.3f m, %.2f deg\n",
              max_accepted_correction, max_accepted_angle * 180.0 / M_PI);
  const double t_first = raw.front_scans.front().stamp.ipc_timestamp;
  const double t_last = raw.front_scans[n_scans - 1].stamp.ipc_timestamp;
  const double period = (t_last - t_first) / static_cast<double>(n_scans - 1);
  const double per_scan = cpu_s / static_cast<double>(n_scans);
  std::printf("cpu per scan %.3f ms, mean scan period %.1f ms -> %.2f%% of the period\n",
              per_scan * 1e3, period * 1e3, 100.0 * per_scan / period);

  std::size_t unmatched = 0;
  const auto matches = ds::match_scans_by_ranges(raw.front_scans, corr.front_scans, &unmatched);
  std::vector<Eigen::Isometry2d> ref, est, wheel, peer_est;
  std::size_t prev_raw = 0;
  bool monotonic = true;
  for (const auto& m : matches) {
    if (m.raw_index >= n_scans) continue;
    if (!ref.empty() && m.raw_index < prev_raw) monotonic = false;
    prev_raw = m.raw_index;
    ref.push_back(to_iso(corr.front_scans[m.corrected_index].laser_pose));
    Eigen::Isometry2d off = Eigen::Isometry2d::Identity();
    off.translation().x() = o.laser_offset;
    est.push_back(estimate[m.raw_index] * off);
    wheel.push_back(to_iso(raw.front_scans[m.raw_index].laser_pose) * off);
    if (!peer.empty()) peer_est.push_back(peer[m.raw_index] * off);
  }
  std::printf("reference poses %zu (unmatched corrected scans %zu, raw order %s)\n", ref.size(),
              unmatched, monotonic ? "monotonic" : "NOT monotonic");
  for (double L : lengths) {
    const auto e = sextant::icp_tools::segment_errors(ref, est, L);
    const auto w = sextant::icp_tools::segment_errors(ref, wheel, L);
    std::printf(
        "segment %5.1f m (%zu segments): lidar %.4f m %.3f deg | wheel %.4f m %.3f deg | ratio t "
        "%.3f h %.3f\n",
        L, e.segments, e.mean_translation, e.mean_heading * 180.0 / M_PI, w.mean_translation,
        w.mean_heading * 180.0 / M_PI,
        w.mean_translation > 0 ? e.mean_translation / w.mean_translation : 0.0,
        w.mean_heading > 0 ? e.mean_heading / w.mean_heading : 0.0);
    if (peer_est.empty()) continue;
    const auto p = sextant::icp_tools::segment_errors(ref, peer_est, L);
    std::printf(
        "peer segment %5.1f m (%zu segments): peer %.4f m %.3f deg | ratio to wheel t %.3f h "
        "%.3f | ratio to lidar t %.3f h %.3f\n",
        L, p.segments, p.mean_translation, p.mean_heading * 180.0 / M_PI,
        w.mean_translation > 0 ? p.mean_translation / w.mean_translation : 0.0,
        w.mean_heading > 0 ? p.mean_heading / w.mean_heading : 0.0,
        e.mean_translation > 0 ? p.mean_translation / e.mean_translation : 0.0,
        e.mean_heading > 0 ? p.mean_heading / e.mean_heading : 0.0);
  }
  // NEES of the relative motion between consecutive reference scans (motion_nees.hpp).
  std::vector<std::pair<std::size_t, std::size_t>>
      ref_steps;  // (processing position, corrected index)
  for (const auto& m : matches)
    if (m.raw_index < n_scans) ref_steps.emplace_back(position[m.raw_index], m.corrected_index);
  std::sort(ref_steps.begin(), ref_steps.end());
  std::vector<std::size_t> ref_index;
  std::vector<Eigen::Isometry2d> ref_pose;
  for (const auto& [p, ci] : ref_steps) {
    ref_index.push_back(p);
    ref_pose.push_back(to_iso(corr.front_scans[ci].laser_pose));
  }
  const auto nees =
      sextant::icp_tools::relative_motion_nees(step_delta, step_cov, ref_index, ref_pose);
  if (nees.steps > 0) {
    std::printf(
        "NEES (3 dof) over %zu reference steps: mean %.3f (95%% interval [%.3f, %.3f]: %s) median "
        "%.3f "
        "(chi2(3) median 2.366), %.1f%% below chi2_0.95(3)\n",
        nees.steps, nees.mean, nees.interval_low, nees.interval_high,
        nees.consistent() ? "inside" : "outside", nees.median, 100.0 * nees.below_95);
  }
  if (!o.trajectory.empty()) {
    std::ofstream out(o.trajectory);
    if (!out) return bad(o.trajectory + ": cannot write");
    out << std::setprecision(12);  // 1e-9 m at 1 km: a re-read table scores as the run does
    for (std::size_t k = 0; k < n_scans; ++k) {
      const auto& t = estimate[k];
      out << k << ' ' << t.translation().x() << ' ' << t.translation().y() << ' '
          << std::atan2(t.linear()(1, 0), t.linear()(0, 0)) << '\n';
    }
  }
  return 0;
}
