// localizer daemon on a simulator log in lockstep: two runs byte-identical, the estimate follows
// GROUND_TRUTH, zero steady-state allocations; and its output equals the particle-filter core
// driven directly on the same messages (an independent re-implementation of the wiring).
#include <gtest/gtest.h>

#include <sextant/laser_scan_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/particle_set_t.hpp>

#include "localizer_test_support.hpp"
#include "sextant/io/ros_map.hpp"
#include "sextant/particle_filter/particle_filter.hpp"

using namespace loctest;
namespace pf = sextant::particle_filter;

namespace {
constexpr double kSimSeconds = 60.0;
}

TEST(LocalizerLockstep, TwoRunsAreByteIdenticalAndTrackGroundTruth) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim)) GTEST_SKIP() << "missing " << kLocalizer << " or " << kSim;
  const std::string sim = path("sim.lcm"), map = path("map.yaml"), out1 = path("out1.lcm"), out2 = path("out2.lcm");
  ASSERT_TRUE(make_sim(sim, map, kSimSeconds)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  const std::string args = " --map '" + map + "' --replay_in '" + sim + "'" + kFilterArgs + init_args(in) +
                           " --particles_period 2";
  ASSERT_EQ(run(kLocalizer + args + " --replay_out '" + out1 + "'", out1 + ".txt"), 0) << read_file(out1 + ".txt");
  ASSERT_EQ(run(kLocalizer + args + " --replay_out '" + out2 + "'", out2 + ".txt"), 0) << read_file(out2 + ".txt");
  const std::string b1 = read_file(out1);
  ASSERT_GT(b1.size(), 10000u);
  EXPECT_TRUE(b1 == read_file(out2)) << "lockstep outputs differ";

  const auto out = read_log(out1);
  std::size_t scans = 0, particle_sets = 0;
  int localized_sets = 0;
  for (const Event& e : in) scans += e.channel == "LIDAR_FRONT";
  sextant::pose2d_t last_pose{};
  bool have_pose = false;
  for (const Event& e : out) {
    if (e.channel == "POSE_ESTIMATE") have_pose = decode(e, last_pose);
    sextant::particle_set_t ps;
    if (e.channel != "PARTICLES") continue;
    ASSERT_TRUE(decode(e, ps));
    ++particle_sets;
    EXPECT_LE(ps.nparticles, 500);  // particles_max_published default
    EXPECT_GE(ps.total_particles, ps.nparticles);
    double w = 0.0, mx = 0.0, my = 0.0;
    for (int i = 0; i < ps.nparticles; ++i) {
      w += ps.weight[static_cast<std::size_t>(i)];
      mx += ps.weight[static_cast<std::size_t>(i)] * ps.x[static_cast<std::size_t>(i)];
      my += ps.weight[static_cast<std::size_t>(i)] * ps.y[static_cast<std::size_t>(i)];
    }
    EXPECT_NEAR(w, 1.0, 1e-4);
    // The particles sit where the estimate is: their weighted mean is within the motion since the
    // last update (< update_min_d + one scan of travel) plus subsampling noise of the last pose.
    if (have_pose) {
      EXPECT_LT(std::hypot(mx / w - last_pose.x, my / w - last_pose.y), 0.15) << ps.utime;
    }
    // The modes of the full set: tracking from a known start holds one dominant mode, at the
    // estimate, and the set says localized as the status does.
    EXPECT_GE(ps.modes, 1);
    EXPECT_GE(ps.mode_weight[0], 0.6) << ps.utime;
    EXPECT_LE(ps.mode_weight[1], 0.1 * ps.mode_weight[0]) << ps.utime;
    if (have_pose) {
      EXPECT_LT(std::hypot(ps.mode_x[0] - last_pose.x, ps.mode_y[0] - last_pose.y), 0.15)
          << ps.utime;
      localized_sets += ps.localized;
    }
  }
  EXPECT_NEAR(static_cast<double>(particle_sets), kSimSeconds / 2.0, 2.0);  // every particles_period = 2 s
  const TrackError err = track_error(in, out);
  EXPECT_EQ(err.poses, scans);  // one estimate per scan (none dropped in a clean log)
  EXPECT_EQ(err.matched, scans);
  // Measured: RMSE 0.0?? m, max 0.?? m (printed below); bound stated in the README.
  std::printf("sim %g s, %zu scans: translation RMSE %.4f m, max %.4f m, heading RMSE %.3f deg\n", kSimSeconds,
              err.matched, err.rmse, err.max, err.heading_rmse * 180.0 / M_PI);
  EXPECT_LT(err.rmse, 0.10);
  EXPECT_LT(err.max, 0.30);
  EXPECT_LT(err.heading_rmse, 2.0 * M_PI / 180.0);

  sextant::daemon_status_t st;
  ASSERT_TRUE(last_status(out, st));
  EXPECT_EQ(st.steady_state_allocations, 0) << st.detail;
  EXPECT_EQ(detail_value(st.detail, "localized"), 1) << st.detail;
  EXPECT_EQ(detail_value(st.detail, "modes"), 1) << st.detail;
  EXPECT_GT(localized_sets, 0);
  EXPECT_EQ(detail_value(st.detail, "drops"), 0) << st.detail;
  EXPECT_GT(detail_value(st.detail, "updates"), 100) << st.detail;
  // The status before the final one carries the daemon's state (the final one says STOPPING).
  int running = 0;
  for (const Event& e : out) {
    sextant::daemon_status_t s;
    if (e.channel == "SEXTANT_STATUS" && decode(e, s) && s.state == sextant::daemon_status_t::STATE_RUNNING) ++running;
  }
  EXPECT_GT(running, 0);
}

TEST(LocalizerLockstep, OutputEqualsTheCoreDrivenDirectly) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim)) GTEST_SKIP() << "missing " << kLocalizer << " or " << kSim;
  const std::string sim = path("sim.lcm"), map_yaml = path("map.yaml"), out_file = path("out.lcm");
  ASSERT_TRUE(make_sim(sim, map_yaml, 20.0)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  ASSERT_EQ(run(kLocalizer + " --map '" + map_yaml + "' --replay_in '" + sim + "' --replay_out '" + out_file + "'" +
                    kFilterArgs + init_args(in, 0.2, 0.1),
                out_file + ".txt"),
            0)
      << read_file(out_file + ".txt");

  // The same filter, fed by this test from the decoded messages.
  sextant::map_io::GridMap map;
  ASSERT_EQ(sextant::map_io::read_ros_map(map_yaml, map), "");
  pf::ParticleFilterConfig cfg;  // the daemon's defaults are the core's, plus kFilterArgs
  cfg.max_particles = 2000;
  cfg.min_particles = 500;
  cfg.seed = 7;
  pf::ParticleFilter f(cfg, {map.width, map.height, map.resolution, map.origin_x, map.origin_y, map.cells.data()});
  sextant::pose2d_t truth0;
  bool have_truth = false;
  for (const Event& e : in)
    if (!have_truth && e.channel == "GROUND_TRUTH") have_truth = decode(e, truth0);
  ASSERT_TRUE(have_truth);
  f.init_gaussian({truth0.x, truth0.y, truth0.theta}, Eigen::Vector3d(0.2 * 0.2, 0.2 * 0.2, 0.1 * 0.1).asDiagonal());
  std::vector<sextant::pose2d_t> expected;
  for (const Event& e : in) {
    if (e.channel == "ODOMETRY") {
      sextant::odometry2d_t o;
      ASSERT_TRUE(decode(e, o));
      f.add_odometry(o.utime, {o.x, o.y, o.theta});
    } else if (e.channel == "LIDAR_FRONT") {
      sextant::laser_scan_t s;
      ASSERT_TRUE(decode(e, s));
      const pf::ScanView v{s.utime, s.angle_min, s.angle_increment, s.range_min, s.range_max, s.ranges};
      if (f.update(v) == pf::UpdateResult::kRejected) continue;
      sextant::pose2d_t p{};
      const pf::Pose2 q = f.pose_at(s.utime);
      p.utime = s.utime;
      p.x = q.x;
      p.y = q.y;
      p.theta = q.theta;
      for (int k = 0; k < 9; ++k) p.cov[k] = f.estimate().covariance(k / 3, k % 3);
      expected.push_back(p);
    }
  }
  std::vector<sextant::pose2d_t> got;
  for (const Event& e : read_log(out_file)) {
    sextant::pose2d_t p;
    if (e.channel == "POSE_ESTIMATE" && decode(e, p)) got.push_back(p);
  }
  ASSERT_EQ(got.size(), expected.size());
  ASSERT_GT(got.size(), 150u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].utime, expected[i].utime) << i;
    ASSERT_EQ(got[i].x, expected[i].x) << i;  // bit-exact: same calls in the same order
    ASSERT_EQ(got[i].y, expected[i].y) << i;
    ASSERT_EQ(got[i].theta, expected[i].theta) << i;
    for (int k = 0; k < 9; ++k) ASSERT_EQ(got[i].cov[k], expected[i].cov[k]) << i << " cov " << k;
    EXPECT_EQ(got[i].frame, "map");
    EXPECT_EQ(got[i].child_frame, "base_link");
  }
}
