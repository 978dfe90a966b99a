// icp-odometry as a process: a 3D run on a short sextant-lidar3d-sim sequence (lockstep) against
// its ground truth, and a live run sextant-logplayer -> udpm -> icp-odometry -> lcm-logger in a
// private network namespace, whose motions must equal the lockstep run's.
#include <gtest/gtest.h>

#include <map>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose3d_t.hpp>

#include "../common/live_netns_script.hpp"
#include "icp_daemon_test_support.hpp"

using namespace icp_daemon_test;

namespace {
Eigen::Isometry3d iso3(const double* p, const double* q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return t;
}
}  // namespace

TEST(IcpDaemonProcess, ThreeDimensionalSimulatedSequenceFollowsGroundTruth) {
  const std::string world = kData + "/octomap/geb079.bt";
  if (!std::filesystem::exists(world)) GTEST_SKIP() << "missing " << world;
  if (!std::filesystem::exists(kDaemon) || !std::filesystem::exists(kSim3d))
    GTEST_SKIP() << "missing " << kSim3d;
  const std::string in = out_path("sim3d.lcm"), out = out_path("out.lcm");
  // 8 m of the building's main corridor in 17 sweeps (0.5 m apart), 16 rings x 360 beams.
  ASSERT_EQ(run(kSim3d + " --world " + world + " --lcm " + in +
                " --path '-4,-0.75,1;4,-0.75,1' --poses 17 --beams 360 > " + in + ".txt 2>&1"),
            0)
      << read_file(in + ".txt");
  ASSERT_EQ(run_daemon(in, out, "--mode 3d"), 0) << read_file(out + ".txt");
  const auto input = read_log(in), output = read_log(out);
  const auto truth = messages<sextant::pose3d_t>(input, "GROUND_TRUTH_3D");
  const auto poses = messages<sextant::pose3d_t>(output, "ICP_POSE_3D");
  const auto motions = messages<sextant::scan_registration_t>(output, "ICP_MOTION");
  ASSERT_EQ(truth.size(), 17u);
  ASSERT_EQ(poses.size(), truth.size());
  ASSERT_EQ(motions.size(), truth.size());
  const Eigen::Isometry3d t0inv = iso3(truth[0].position, truth[0].orientation).inverse();
  const Eigen::Isometry3d e0inv = iso3(poses[0].position, poses[0].orientation).inverse();
  double max_err = 0.0, max_angle = 0.0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    ASSERT_EQ(poses[k].utime, truth[k].utime);
    EXPECT_EQ(motions[k].dimension, 3);
    if (k > 0) {
      EXPECT_EQ(motions[k].source, sextant::scan_registration_t::SOURCE_ICP) << k;
    }
    const Eigen::Isometry3d err =
        (t0inv * iso3(truth[k].position, truth[k].orientation)).inverse() *
        (e0inv * iso3(poses[k].position, poses[k].orientation));
    max_err = std::max(max_err, err.translation().norm());
    max_angle = std::max(max_angle, Eigen::AngleAxisd(err.linear()).angle());
  }
  std::printf("3D: 8 m, 17 sweeps: max position error %.3f m, max rotation error %.3f deg\n",
              max_err, max_angle * 180 / M_PI);
  EXPECT_LT(max_err, 0.08);  // 1% of the path
  EXPECT_LT(max_angle, 1.0 * M_PI / 180);
  EXPECT_EQ(poses[0].frame, "odom");
  EXPECT_EQ(poses[0].child_frame, "lidar");
}

TEST(IcpDaemonProcess, LiveThroughTheLogPlayerInAPrivateNetworkNamespace) {
  if (std::system("unshare -n true >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "unshare -n not permitted here";
  if (std::system("command -v lcm-logger >/dev/null") != 0) GTEST_SKIP() << "missing lcm-logger";
  for (const auto& exe : {kDaemon, kSim, kPlayer})
    if (!std::filesystem::exists(exe)) GTEST_SKIP() << "missing " << exe;
  const std::string in = make_sim_log(15.0), lock = out_path("lockstep.lcm"),
                    rec = out_path("rec.lcm"), rc_file = out_path("rc"),
                    script = out_path("live.sh"), err = out_path("daemon.stderr");
  ASSERT_EQ(run_daemon(in, lock), 0) << read_file(lock + ".txt");
  for (const auto& f : {rec, rc_file}) std::filesystem::remove(f);
  sextant::testing::LiveNetnsRun run_spec;
  // Large receive buffers: the machine may be loaded (UDP has no flow control).
  run_spec.lcm_url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  run_spec.recording = rec;
  run_spec.daemon = "'" + kDaemon + "' --status_period=0.2 --queue_capacity=100000 2>'" + err + "'";
  run_spec.player = "'" + kPlayer + "' --speed 2 --quiet --no-keyboard '" + in + "'";
  run_spec.rc_file = rc_file;
  std::ofstream(script) << sextant::testing::live_netns_script(run_spec);
  ASSERT_EQ(run("unshare -n sh '" + script + "' > " + script + ".out 2>&1"), 0)
      << read_file(script + ".out") << read_file(err);
  EXPECT_EQ(read_file(rc_file), "0\n") << read_file(err);
  const auto recorded = read_log(rec);
  const auto live = messages<sextant::scan_registration_t>(recorded, "ICP_MOTION");
  const auto ref = messages<sextant::scan_registration_t>(read_log(lock), "ICP_MOTION");
  ASSERT_EQ(ref.size(), messages<sextant::laser_scan_t>(read_log(in), "LIDAR_FRONT").size());
  ASSERT_GT(ref.size(), 100u);
  sextant::daemon_status_t last = last_status(recorded);
  ASSERT_GE(last.nchannels, 2);
  const auto input = read_log(in);
  const long sent_scans = static_cast<long>(ref.size());
  const long sent_odom =
      static_cast<long>(messages<sextant::odometry2d_t>(input, "ODOMETRY").size());
  long got_scans = 0, got_odom = 0;
  for (const auto& c : last.channels) {
    if (c.channel == "LIDAR_FRONT") got_scans = c.messages;
    if (c.channel == "ODOMETRY") got_odom = c.messages;
  }
  std::printf(
      "live: daemon received %ld/%ld scans, %ld/%ld odometry; logger recorded %zu/%zu motions\n",
      got_scans, sent_scans, got_odom, sent_odom, live.size(), ref.size());
  ASSERT_GT(live.size(), ref.size() / 2) << read_file(err);
  std::map<std::int64_t, const sextant::scan_registration_t*> by_utime;
  for (const auto& m : ref) by_utime[m.utime] = &m;
  for (const auto& m : live) {
    ASSERT_TRUE(by_utime.count(m.utime)) << m.utime;
    ASSERT_TRUE(std::isfinite(m.translation[0]) && std::isfinite(m.translation[1]));
    // With every input received (UDP may drop on a loaded machine), the live run is the lockstep
    // run.
    if (got_scans == sent_scans && got_odom == sent_odom) {
      const auto& r = *by_utime[m.utime];
      EXPECT_EQ(m.source, r.source) << m.utime;
      EXPECT_NEAR(m.translation[0], r.translation[0], 1e-12) << m.utime;
      EXPECT_NEAR(m.translation[1], r.translation[1], 1e-12) << m.utime;
    }
  }
  EXPECT_EQ(last.state, sextant::daemon_status_t::STATE_STOPPING);
  EXPECT_GT(last.pid, 0);
  EXPECT_EQ(last.steady_state_allocations, 0) << last.detail;
  std::printf("live icp-odometry: handler latency p50 %.0f us, p99 %.0f us, max %.0f us\n",
              last.latency_p50, last.latency_p99, last.latency_max);
}
