// icp-odometry on a real-log slice: the first 100 s of intel.clf (Radish, CC-BY) converted by
// sextant-log-convert and replayed in lockstep, scored against the corrected log's poses of the
// same scans (matched by identical ranges, MANIFEST.md). Naive extrapolation of the odometry
// fails here: it multiplies bunched ODOM stamps (0.1 ms apart) into guesses 20 m away, and an ICP
// result accepted whatever its distance from the guess puts ICP_POSE 12 m away after 30 s.
// Relative errors between consecutive reference poses (about 1 m apart) must stay at the wheel
// odometry's level, with both odometry sources of the converter.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sextant/laser_scan_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/scan_registration_t.hpp>
#include <string>
#include <vector>

#include "icp_daemon_test_support.hpp"
#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/scan_matching.hpp"

namespace {

using namespace icp_daemon_test;
namespace ds = sextant::datasets;

const std::string kConvert = kBin + "/tools/logplayer/sextant-log-convert";
const std::string kRaw = kData + "/radish/intel.clf.bz2";
const std::string kCorrected = kData + "/radish/intel-corrected.log.gz";

struct Rpe {
  double rmse = 0.0, max = 0.0, max_heading = 0.0;
  std::size_t pairs = 0;
};

// Relative pose error between consecutive reference poses: |(Ri^-1 Rj)^-1 (Ei^-1 Ej)|.
Rpe rpe(const std::vector<Eigen::Isometry2d>& ref, const std::vector<Eigen::Isometry2d>& est) {
  Rpe r;
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < ref.size(); ++i) {
    const Eigen::Isometry2d e =
        (ref[i].inverse() * ref[i + 1]).inverse() * (est[i].inverse() * est[i + 1]);
    const double t = e.translation().norm();
    sum += t * t;
    r.max = std::max(r.max, t);
    r.max_heading = std::max(r.max_heading, std::abs(yaw_of(e)));
    ++r.pairs;
  }
  r.rmse = r.pairs > 0 ? std::sqrt(sum / static_cast<double>(r.pairs)) : 0.0;
  return r;
}

struct Scored {
  Rpe icp, wheel;
  std::size_t scans = 0, poses = 0;
  // ICP_MOTION after the first scan: how many, how many with a positive-definite (x, y, yaw)
  // covariance and nothing outside those rows/columns.
  // A constant-velocity fallback has no model of its error: its covariance is all zero (unknown).
  std::size_t motions = 0, motions_with_covariance = 0, unknown_constant_velocity = 0;
  sextant::daemon_status_t status;
};

// Converts the slice with the given converter options, runs the daemon, and scores ICP_POSE and
// the scans' recorded odometry poses (POSE_RECORDED) on the matched reference poses.
Scored run_slice(const std::string& convert_options, const std::string& daemon_options) {
  Scored s;
  const std::string in = out_path("intel.lcmlog");
  const std::string out = out_path("icp.lcmlog");
  EXPECT_EQ(run(kConvert + " --end 100 " + convert_options + " " + kRaw + " " + in + " > " + in +
                ".txt 2>&1"),
            0)
      << read_file(in + ".txt");
  // SEXTANT_ICP_DAEMON=<path> runs another build of the daemon (e.g. an older one) on the slice.
  const char* other = std::getenv("SEXTANT_ICP_DAEMON");
  const std::string daemon = other != nullptr ? other : kDaemon;
  EXPECT_EQ(run(daemon + " --replay_in " + in + " --replay_out " + out + " " + daemon_options +
                " > " + out + ".txt 2>&1"),
            0)
      << read_file(out + ".txt");
  const auto input = read_log(in);
  const auto output = read_log(out);

  // The slice's scans as dataset records, to match against the corrected log by ranges.
  std::vector<ds::LaserScanRecord> raw;
  std::map<std::int64_t, Eigen::Isometry2d> wheel_at, icp_at;
  for (const auto& m : messages<sextant::laser_scan_t>(input, "LIDAR_FRONT")) {
    ds::LaserScanRecord r;
    r.ranges = m.ranges;
    r.stamp.utime = m.utime;
    raw.push_back(std::move(r));
  }
  for (const auto& p : messages<sextant::pose2d_t>(input, "POSE_RECORDED"))
    wheel_at[p.utime] = iso2(p.x, p.y, p.theta);
  for (const auto& p : messages<sextant::pose2d_t>(output, "ICP_POSE"))
    icp_at[p.utime] = iso2(p.x, p.y, p.theta);
  bool first = true;
  for (const auto& m : messages<sextant::scan_registration_t>(output, "ICP_MOTION")) {
    if (first || m.source == sextant::scan_registration_t::SOURCE_NONE) {
      first = false;
      continue;
    }
    ++s.motions;
    if (m.source == sextant::scan_registration_t::SOURCE_CONSTANT_VELOCITY &&
        std::all_of(std::begin(m.cov), std::end(m.cov), [](double v) { return v == 0.0; })) {
      ++s.unknown_constant_velocity;
      continue;
    }
    constexpr int idx[3] = {0, 1, 5};
    Eigen::Matrix3d c;
    auto used = [&](int i) { return i == 0 || i == 1 || i == 5; };
    double outside = 0.0;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        if (!used(i) || !used(j)) outside += std::abs(m.cov[i * 6 + j]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) c(i, j) = m.cov[idx[i] * 6 + idx[j]];
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(c);
    if (outside == 0.0 && ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() > 0.0 &&
        (c - c.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * c.cwiseAbs().maxCoeff())
      ++s.motions_with_covariance;
  }
  s.scans = raw.size();
  s.poses = icp_at.size();
  s.status = last_status(output);

  ds::CarmenLog corrected;
  EXPECT_EQ(ds::read_carmen_log(kCorrected, corrected), "");
  std::vector<Eigen::Isometry2d> ref, icp, wheel;
  for (const auto& m : ds::match_scans_by_ranges(raw, corrected.front_scans)) {
    const std::int64_t u = raw[m.raw_index].stamp.utime;
    if (!icp_at.count(u) || !wheel_at.count(u)) continue;
    const auto& p = corrected.front_scans[m.corrected_index].laser_pose;
    ref.push_back(iso2(p.x, p.y, p.theta));
    icp.push_back(icp_at[u]);
    wheel.push_back(wheel_at[u]);
  }
  s.icp = rpe(ref, icp);
  s.wheel = rpe(ref, wheel);
  return s;
}

// With an odometry guess: no jump (the largest relative error over ~1 m stays at the wheel
// odometry's level; an extrapolating daemon: 5 m within the first 30 s), the RMSE no worse than the
// wheels', the heading within 0.1 rad. Without: see ConstantVelocity below.
void expect_tracks(const Scored& s, double max_factor = 2.0, double rmse_factor = 1.2,
                   double max_heading = 0.1) {
  ASSERT_GT(s.scans, 400u);  // about 5 scans per second
  EXPECT_EQ(s.poses, s.scans);
  ASSERT_GE(s.icp.pairs, 20u);  // intel-corrected keeps one scan in ~15
  EXPECT_LT(s.icp.max, std::max(max_factor * s.wheel.max, 0.15)) << "wheel max " << s.wheel.max;
  EXPECT_LT(s.icp.rmse, rmse_factor * s.wheel.rmse) << "wheel rmse " << s.wheel.rmse;
  EXPECT_LT(s.icp.max_heading, max_heading);  // rad
  EXPECT_EQ(s.status.steady_state_allocations, 0);
  // Every motion after the first carries a usable covariance (fused, the registration's, or the
  // wheel model's for a fallback): symmetric, positive definite, only in the (x, y, yaw) rows and
  // columns; only a constant-velocity fallback says "unknown".
  EXPECT_EQ(s.motions, s.scans - 1);
  EXPECT_EQ(s.motions_with_covariance + s.unknown_constant_velocity, s.motions);
  // The odometry plausibility gate (odometry_gate.hpp) passes every real sample.
  EXPECT_EQ(s.status.detail.find("odom_implausible=0 "), s.status.detail.find("odom_implausible="))
      << s.status.detail;
}

bool have_data() { return std::filesystem::exists(kRaw) && std::filesystem::exists(kCorrected); }

}  // namespace

// The scans' embedded odometry as ODOMETRY, stamped at the scan time: the guess the offline
// tool (sextant-lidar-odometry-eval) uses.
TEST(IcpDaemonIntel, LaserOdometrySourceTracksTheReference) {
  if (!have_data()) GTEST_SKIP() << "missing " << kRaw << " or " << kCorrected;
  const Scored s = run_slice("--odometry-source laser", "");
  RecordProperty("icp_rpe_rmse_mm", static_cast<int>(s.icp.rmse * 1e3));
  std::printf(
      "laser odometry: ICP RPE rmse %.4f max %.4f m (%zu pairs) | wheel rmse %.4f max %.4f m\n",
      s.icp.rmse, s.icp.max, s.icp.pairs, s.wheel.rmse, s.wheel.max);
  expect_tracks(s);
}

// The ODOM records (bunched stamps, gaps): interpolated / extrapolated to the scan times.
TEST(IcpDaemonIntel, OdomRecordsSourceTracksTheReference) {
  if (!have_data()) GTEST_SKIP() << "missing " << kRaw << " or " << kCorrected;
  const Scored s = run_slice("--odometry-source odom", "");
  std::printf(
      "ODOM records: ICP RPE rmse %.4f max %.4f m (%zu pairs) | wheel rmse %.4f max %.4f m\n",
      s.icp.rmse, s.icp.max, s.icp.pairs, s.wheel.rmse, s.wheel.max);
  expect_tracks(s);
}

// Without odometry: constant velocity. Before the converter repaired intel.clf's stamps
// (tools/logplayer/README.md, "Stamp repair") the scans arrived out of acquisition order and the
// prediction was sometimes the previous motion reversed (RPE rmse 0.10 m, max 0.38 m, heading max
// 0.50 rad). With the repair: rmse 0.039 m, max 0.109 m. The bounds stay those loose ones: this
// case guards against multi-metre jumps, the two cases above against accuracy loss.
TEST(IcpDaemonIntel, ConstantVelocityHasNoJumps) {
  if (!have_data()) GTEST_SKIP() << "missing " << kRaw << " or " << kCorrected;
  const Scored s = run_slice("", "--use_odometry false");
  std::printf(
      "constant velocity: ICP RPE rmse %.4f max %.4f m (%zu pairs) | wheel rmse %.4f max %.4f m\n",
      s.icp.rmse, s.icp.max, s.icp.pairs, s.wheel.rmse, s.wheel.max);
  expect_tracks(s, 5.0, 2.5, 0.6);
}
