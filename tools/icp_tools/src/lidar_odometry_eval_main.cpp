// sextant-lidar-odometry-eval: runs 2D lidar odometry over the raw scans of a CARMEN log and
// scores it, and the raw wheel odometry, against the corrected log's poses (matched by
// identical ranges) with relative errors over fixed-length segments.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <string>
#include <utility>
#include <vector>

#include "motion_nees.hpp"
#include "peer_exchange.hpp"
#include "segment_errors.hpp"
#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/scan_matching.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"

namespace {

constexpr const char* kHelp =
    R"(usage: sextant-lidar-odometry-eval [options] <raw.clf[.bz2|.gz]> <corrected.log[.gz]>

Runs 2D scan-to-map lidar odometry on every front laser scan of the raw log (laser frame),
matches raw scans to the corrected log's scans by identical ranges, and prints the mean
relative translation / heading error over 1 m and 10 m segments of the corrected trajectory,
for the lidar odometry and for the raw odometry (the raw log's laser poses).

options (defaults in brackets):
  --prediction odom|constvel   initial guess per scan: raw odometry delta or constant velocity [odom]
  --voxel V                    map voxel size [m] [0.1]
  --max-range R                beams beyond R are dropped [m] [15]
  --points-per-voxel N         [5]
  --source-voxel-ratio R       registration source voxel = R * voxel [0.5]
  --map-voxel-ratio R          map points voxelised at R * voxel [0.5]
  --min-threshold T            floor of the adaptive correspondence gate [m] [0.2]
  --min-motion M               adaptive threshold sampled only above this motion [m] [0.02]
  --map-radius R               local map radius [m] [15]
  --max-voxels N               local map capacity in voxels [100000]
  --initial-threshold T        correspondence gate before adaptation [m] [2]
  --method point|plane         ICP residual; plane = point-to-line, the core's 2D default [plane]
  --max-correction M           reject registrations moving the pose more than M [m] from the
                               prediction (<= 0: off) [1]
  --max-correction-angle A     same for the rotation [rad] [0.5]
  --fusion on|off              fuse each registration with the odometry prediction by information
                               (weak directions follow the odometry) [on]
  --odom-trans-noise A         wheel model: translation sigma per metre travelled [m/m] [0.1]
  --odom-rot-noise A           wheel model: heading sigma per radian turned [rad/rad] [0.1]
  --odom-rot-per-metre A       wheel model: heading sigma per metre travelled [rad/m] [0.05]
  --odom-trans-floor S         wheel model: translation sigma floor per step [m] [0.005]
  --odom-rot-floor S           wheel model: heading sigma floor per step [rad] [0.005]
  --scan-cov-scale K           registration covariance multiplied by K before fusion [1]
  --cov-scale K                published covariance calibration (scan and wheel model alike) [64]
  --scan-order file|time       process scans in file order or sorted by their ipc_timestamp, as a
                               time-ordered LCM log delivers them (the corrected log's poses are
                               matched by ranges either way) [file]
  --segments L1,L2,...         segment lengths [m] [1,10]
  --laser-offset X             score lidar and wheel poses composed with a forward offset X [m],
                               i.e. as the pose of a frame X ahead of the laser (lever-arm check) [0]
  --limit N                    only the first N scans [all]
  --trajectory FILE            write "raw_index x y theta" of every estimated pose
  --scans-out FILE             write the points given to the odometry, per scan, with the raw
                               index, stamp and raw laser pose (binary, peer_exchange.hpp), for a
                               peer odometry to run on exactly the same input
  --peer-trajectory FILE       also score FILE ("raw_index x y theta" for every raw scan, as
                               --trajectory writes) with the same reference poses and segments:
                               one "peer segment" line per length, ratios to the wheel and lidar
  --help
Exit status: 0 ok, 1 bad input.
)";

Eigen::Isometry2d to_iso(const sextant::datasets::Pose2& p) {
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.linear() = Eigen::Rotation2Dd(p.theta).toRotationMatrix();
  t.translation() = Eigen::Vector2d(p.x, p.y);
  return t;
}

int bad(const std::string& what) {
  std::fprintf(stderr, "sextant-lidar-odometry-eval: %s (see --help)\n", what.c_str());
  return 1;
}

bool number(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
  namespace lo = sextant::lidar_odometry;
  namespace ds = sextant::datasets;
  lo::LidarOdometryConfig cfg;
  bool use_odom = true;
  std::vector<double> lengths = {1.0, 10.0};
  std::size_t limit = 0;
  double laser_offset = 0.0;
  std::string trajectory_file, scans_file, peer_file;
  bool time_order = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    double v = 0.0;
    auto val = [&]() { return i + 1 < argc && number(argv[++i], v); };
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    } else if (a == "--prediction" && i + 1 < argc) {
      const std::string p = argv[++i];
      if (p != "odom" && p != "constvel") return bad("--prediction must be odom or constvel");
      use_odom = p == "odom";
    } else if (a == "--method" && i + 1 < argc) {
      const std::string m = argv[++i];
      if (m != "point" && m != "plane") return bad("--method must be point or plane");
      cfg.method = m == "point" ? sextant::icp::IcpMethod::kPointToPoint
                                : sextant::icp::IcpMethod::kPointToPlane;
    } else if (a == "--voxel") {
      if (!val()) return bad("--voxel needs a number");
      cfg.voxel_size = v;
    } else if (a == "--max-range") {
      if (!val()) return bad("--max-range needs a number");
      cfg.max_range = v;
    } else if (a == "--points-per-voxel") {
      if (!val() || v < 1) return bad("--points-per-voxel needs a number >= 1");
      cfg.max_points_per_voxel = static_cast<std::size_t>(v);
    } else if (a == "--source-voxel-ratio") {
      if (!val()) return bad("--source-voxel-ratio needs a number");
      cfg.source_voxel_ratio = v;
    } else if (a == "--map-voxel-ratio") {
      if (!val()) return bad("--map-voxel-ratio needs a number");
      cfg.map_voxel_ratio = v;
    } else if (a == "--min-threshold") {
      if (!val()) return bad("--min-threshold needs a number");
      cfg.min_threshold = v;
    } else if (a == "--min-motion") {
      if (!val()) return bad("--min-motion needs a number");
      cfg.min_motion = v;
    } else if (a == "--map-radius") {
      if (!val()) return bad("--map-radius needs a number");
      cfg.local_map_radius = v;
    } else if (a == "--max-voxels") {
      if (!val() || v < 1) return bad("--max-voxels needs a number >= 1");
      cfg.max_voxels = static_cast<std::size_t>(v);
    } else if (a == "--initial-threshold") {
      if (!val()) return bad("--initial-threshold needs a number");
      cfg.initial_threshold = v;
    } else if (a == "--max-correction") {
      if (!val()) return bad("--max-correction needs a number");
      cfg.max_correction = v;
    } else if (a == "--max-correction-angle") {
      if (!val()) return bad("--max-correction-angle needs a number");
      cfg.max_correction_angle = v;
    } else if (a == "--fusion" && i + 1 < argc) {
      const std::string f = argv[++i];
      if (f != "on" && f != "off") return bad("--fusion must be on or off");
      cfg.fuse_odometry = f == "on";
    } else if (a == "--odom-trans-noise") {
      if (!val()) return bad("--odom-trans-noise needs a number");
      cfg.odometry_translation_noise = v;
    } else if (a == "--odom-rot-noise") {
      if (!val()) return bad("--odom-rot-noise needs a number");
      cfg.odometry_rotation_noise = v;
    } else if (a == "--odom-rot-per-metre") {
      if (!val()) return bad("--odom-rot-per-metre needs a number");
      cfg.odometry_rotation_per_metre = v;
    } else if (a == "--odom-trans-floor") {
      if (!val()) return bad("--odom-trans-floor needs a number");
      cfg.odometry_translation_floor = v;
    } else if (a == "--odom-rot-floor") {
      if (!val()) return bad("--odom-rot-floor needs a number");
      cfg.odometry_rotation_floor = v;
    } else if (a == "--scan-cov-scale") {
      if (!val()) return bad("--scan-cov-scale needs a number");
      cfg.scan_covariance_scale = v;
    } else if (a == "--cov-scale") {
      if (!val()) return bad("--cov-scale needs a number");
      cfg.covariance_scale = v;
    } else if (a == "--scan-order" && i + 1 < argc) {
      const std::string o = argv[++i];
      if (o != "file" && o != "time") return bad("--scan-order must be file or time");
      time_order = o == "time";
    } else if (a == "--laser-offset") {
      if (!val()) return bad("--laser-offset needs a number");
      laser_offset = v;
    } else if (a == "--limit") {
      if (!val() || v < 1) return bad("--limit needs a number >= 1");
      limit = static_cast<std::size_t>(v);
    } else if (a == "--segments" && i + 1 < argc) {
      lengths.clear();
      std::string s = argv[++i];
      std::size_t pos = 0;
      while (pos <= s.size()) {
        const std::size_t c = s.find(',', pos);
        const std::string tok = s.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
        if (!number(tok.c_str(), v) || v <= 0)
          return bad("--segments: '" + tok + "' is not a positive number");
        lengths.push_back(v);
        if (c == std::string::npos) break;
        pos = c + 1;
      }
    } else if (a == "--trajectory" && i + 1 < argc) {
      trajectory_file = argv[++i];
    } else if (a == "--scans-out" && i + 1 < argc) {
      scans_file = argv[++i];
    } else if (a == "--peer-trajectory" && i + 1 < argc) {
      peer_file = argv[++i];
    } else if (!a.empty() && a[0] == '-') {
      return bad("unknown option or missing value: " + a);
    } else {
      files.push_back(a);
    }
  }
  if (files.size() != 2) return bad("need <raw log> <corrected log>");
  if (auto e = cfg.validate(); !e.empty()) return bad("config: " + e);

  ds::CarmenLog raw, corr;
  std::fprintf(stderr, "reading %s ...\n", files[0].c_str());
  if (auto e = ds::read_carmen_log(files[0], raw); !e.empty()) return bad(e);
  std::fprintf(stderr, "reading %s ...\n", files[1].c_str());
  if (auto e = ds::read_carmen_log(files[1], corr); !e.empty()) return bad(e);
  const std::size_t n_scans =
      limit > 0 ? std::min(limit, raw.front_scans.size()) : raw.front_scans.size();
  if (n_scans < 2) return bad(files[0] + ": fewer than 2 front laser scans");
  // Processing order: file order, or by timestamp (stable), which is what a converter that sorts
  // by utime hands a daemon (intel.clf's FLASER stamps go back by up to 0.9 s in file order).
  std::vector<std::size_t> order(n_scans);
  for (std::size_t k = 0; k < n_scans; ++k) order[k] = k;
  if (time_order) {
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return raw.front_scans[a].stamp.utime < raw.front_scans[b].stamp.utime;
    });
  }
  std::size_t out_of_order = 0;
  for (std::size_t k = 1; k < n_scans; ++k) out_of_order += order[k] != order[k - 1] + 1 ? 1 : 0;
  // The peer's poses are read before the run so a bad file fails in seconds, not after it.
  std::vector<Eigen::Isometry2d> peer;
  if (!peer_file.empty()) {
    if (auto e = sextant::icp_tools::read_pose_table(peer_file, n_scans, peer); !e.empty())
      return bad(e);
  }
  std::ofstream scans_out;
  if (!scans_file.empty()) {
    scans_out.open(scans_file, std::ios::binary);
    if (!scans_out) return bad(scans_file + ": cannot write");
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
    last = odom.step(pts, use_odom && j > 0 ? &delta : nullptr);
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
    if (!scans_out) return bad(scans_file + ": write failed");
  }
  const auto& c = odom.counters();
  std::printf(
      "scans %zu (order %s, %zu out of file order) registered %zu fallbacks %zu (rejected jumps "
      "%zu) empty %zu "
      "degenerate %zu map_refused %zu final_gate %.3f m fusion %s\n",
      c.scans, time_order ? "time" : "file", out_of_order, c.registered, c.fallbacks,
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
    off.translation().x() = laser_offset;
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
  if (!trajectory_file.empty()) {
    std::ofstream out(trajectory_file);
    if (!out) return bad(trajectory_file + ": cannot write");
    out << std::setprecision(12);  // 1e-9 m at 1 km: a re-read table scores as the run does
    for (std::size_t k = 0; k < n_scans; ++k) {
      const auto& t = estimate[k];
      out << k << ' ' << t.translation().x() << ' ' << t.translation().y() << ' '
          << std::atan2(t.linear()(1, 0), t.linear()(0, 0)) << '\n';
    }
  }
  return 0;
}
