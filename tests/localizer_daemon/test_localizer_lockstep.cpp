// localizer daemon on a simulator log in lockstep: two runs byte-identical, the estimate follows
// GROUND_TRUTH, zero steady-state allocations; and its output equals the particle-filter core
// driven directly on the same messages (an independent re-implementation of the wiring).
#include <gtest/gtest.h>

#include <deque>
#include <limits>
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

// What the daemon publishes on POSE_ESTIMATE after an update at `utime`: the filter's pose
// there and the estimate's covariance.
sextant::pose2d_t published_pose(const pf::ParticleFilter& f, std::int64_t utime) {
  sextant::pose2d_t p{};
  const pf::Pose2 q = f.pose_at(utime);
  p.utime = utime;
  p.x = q.x;
  p.y = q.y;
  p.theta = q.theta;
  for (int k = 0; k < 9; ++k) p.cov[k] = f.estimate().covariance(k / 3, k % 3);
  return p;
}
}  // namespace

TEST(LocalizerLockstep, TwoRunsAreByteIdenticalAndTrackGroundTruth) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kLocalizer << " or " << kSim;
  const std::string sim = path("sim.lcm"), map = path("map.yaml"), out1 = path("out1.lcm"),
                    out2 = path("out2.lcm");
  ASSERT_TRUE(make_sim(sim, map, kSimSeconds)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  const std::string args = " --map '" + map + "' --replay_in '" + sim + "'" + kFilterArgs +
                           init_args(in) + " --particles_period 2";
  ASSERT_EQ(run(kLocalizer + args + " --replay_out '" + out1 + "'", out1 + ".txt"), 0)
      << read_file(out1 + ".txt");
  ASSERT_EQ(run(kLocalizer + args + " --replay_out '" + out2 + "'", out2 + ".txt"), 0)
      << read_file(out2 + ".txt");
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
  EXPECT_NEAR(static_cast<double>(particle_sets), kSimSeconds / 2.0,
              2.0);  // every particles_period = 2 s
  const TrackError err = track_error(in, out);
  EXPECT_EQ(err.poses, scans);  // one estimate per scan (none dropped in a clean log)
  EXPECT_EQ(err.matched, scans);
  // Measured: RMSE 0.0?? m, max 0.?? m (printed below); bound stated in the README.
  std::printf("sim %g s, %zu scans: translation RMSE %.4f m, max %.4f m, heading RMSE %.3f deg\n",
              kSimSeconds, err.matched, err.rmse, err.max, err.heading_rmse * 180.0 / M_PI);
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
    if (e.channel == "SEXTANT_STATUS" && decode(e, s) &&
        s.state == sextant::daemon_status_t::STATE_RUNNING)
      ++running;
  }
  EXPECT_GT(running, 0);
}

// A localizer that starts half-way through a log (start_utime, as the main job's Intel run does)
// publishes its first estimates long after the allocation warm-up: those first publishes must
// not allocate either (the runtime sizes each output's encode buffer at start).
TEST(LocalizerLockstep, StartingHalfWayAllocatesNothing) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kLocalizer << " or " << kSim;
  const std::string sim = path("sim_late.lcm"), map = path("map_late.yaml"),
                    out = path("out_late_start.lcm");
  ASSERT_TRUE(make_sim(sim, map, kSimSeconds)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  std::vector<sextant::pose2d_t> truth;
  for (const Event& e : in) {
    sextant::pose2d_t p;
    if (e.channel == "GROUND_TRUTH" && decode(e, p)) truth.push_back(p);
  }
  ASSERT_GT(truth.size(), 100u);
  const sextant::pose2d_t& t0 = truth[truth.size() / 2];
  char init[320];
  std::snprintf(init, sizeof init,
                " --start_utime %lld --init pose --init_x %.17g --init_y %.17g --init_theta %.17g "
                "--init_sigma_xy 0.1"
                " --init_sigma_theta 0.05",
                static_cast<long long>(t0.utime), t0.x, t0.y, t0.theta);
  ASSERT_EQ(run(kLocalizer + " --map '" + map + "' --replay_in '" + sim + "' --replay_out '" + out +
                    "'" + kFilterArgs + init,
                out + ".txt"),
            0)
      << read_file(out + ".txt");
  const auto events = read_log(out);
  std::size_t estimates_out = 0;
  for (const Event& e : events) estimates_out += e.channel == "POSE_ESTIMATE";
  EXPECT_GT(estimates_out, 20u);
  sextant::daemon_status_t st;
  ASSERT_TRUE(last_status(events, st));
  EXPECT_GT(detail_value(st.detail, "scans_before_start"), 20) << st.detail;  // past the warm-up
  EXPECT_EQ(st.steady_state_allocations, 0) << st.detail;
}

TEST(LocalizerLockstep, OutputEqualsTheCoreDrivenDirectly) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kLocalizer << " or " << kSim;
  const std::string sim = path("sim.lcm"), map_yaml = path("map.yaml"), out_file = path("out.lcm");
  ASSERT_TRUE(make_sim(sim, map_yaml, 20.0)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  ASSERT_EQ(run(kLocalizer + " --map '" + map_yaml + "' --replay_in '" + sim + "' --replay_out '" +
                    out_file + "'" + kFilterArgs + init_args(in, 0.2, 0.1),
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
  pf::ParticleFilter f(
      cfg, {map.width, map.height, map.resolution, map.origin_x, map.origin_y, map.cells.data()});
  sextant::pose2d_t truth0;
  bool have_truth = false;
  for (const Event& e : in)
    if (!have_truth && e.channel == "GROUND_TRUTH") have_truth = decode(e, truth0);
  ASSERT_TRUE(have_truth);
  f.init_gaussian({truth0.x, truth0.y, truth0.theta},
                  Eigen::Vector3d(0.2 * 0.2, 0.2 * 0.2, 0.1 * 0.1).asDiagonal());
  std::vector<sextant::pose2d_t> expected;
  for (const Event& e : in) {
    if (e.channel == "ODOMETRY") {
      sextant::odometry2d_t o;
      ASSERT_TRUE(decode(e, o));
      f.add_odometry(o.utime, {o.x, o.y, o.theta});
    } else if (e.channel == "LIDAR_FRONT") {
      sextant::laser_scan_t s;
      ASSERT_TRUE(decode(e, s));
      const pf::ScanView v{s.utime,     s.angle_min, s.angle_increment,
                           s.range_min, s.range_max, s.ranges};
      if (f.update(v) == pf::UpdateResult::kRejected) continue;
      expected.push_back(published_pose(f, s.utime));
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

namespace {

// POSE_ESTIMATE of a localizer output log, in order.
std::vector<sextant::pose2d_t> estimates(const std::vector<Event>& log) {
  std::vector<sextant::pose2d_t> got;
  for (const Event& e : log) {
    sextant::pose2d_t p;
    if (e.channel == "POSE_ESTIMATE" && decode(e, p)) got.push_back(p);
  }
  return got;
}

void expect_same_estimates(const std::vector<sextant::pose2d_t>& got,
                           const std::vector<sextant::pose2d_t>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].utime, want[i].utime) << what << " " << i;
    ASSERT_EQ(got[i].x, want[i].x) << what << " " << i;  // bit-exact: same calls in the same order
    ASSERT_EQ(got[i].y, want[i].y) << what << " " << i;
    ASSERT_EQ(got[i].theta, want[i].theta) << what << " " << i;
    for (int k = 0; k < 9; ++k)
      ASSERT_EQ(got[i].cov[k], want[i].cov[k]) << what << " " << i << " cov " << k;
  }
}

}  // namespace

// On icp-odometry's ICP_ODOMETRY (odometry2d_t stamped with each scan's time, published after
// the scan): lockstep pipeline sim -> icp-odometry (scans passed through) -> localizer
// --odom_in ICP_ODOMETRY --scan_wait_for_odometry true. Scans wait, in order, until odometry at
// or after their time is in; when scan_wait_max_scans are waiting the oldest is used with the
// odometry there is. The output equals the core driven directly that way, bit for bit; it tracks
// GROUND_TRUTH. The same log with each ICP_ODOMETRY delivered 6 scans late (a lagging producer)
// gives the same estimates; with room for only 4 waiting scans it does not, and the output is
// again the core's driven that way. Without the wait (the default) no scan is held.
TEST(LocalizerLockstep, RunsOnIcpOdometry) {
  const std::string icp =
      std::string(SEXTANT_BINARY_DIR) + "/daemons/icp_odometry/sextant-icp-odometry";
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim) ||
      !std::filesystem::exists(icp))
    GTEST_SKIP() << "missing " << kLocalizer << ", " << kSim << " or " << icp;
  const std::string sim = path("sim.lcm"), map_yaml = path("map.yaml"), icp_out = path("icp.lcm"),
                    late = path("icp_late.lcm"), out1 = path("out1.lcm"), out2 = path("out2.lcm"),
                    out_late = path("out_late.lcm"), out_late4 = path("out_late4.lcm"),
                    lag = path("lag.lcm");
  ASSERT_TRUE(make_sim(sim, map_yaml, 30.0)) << read_file(sim + ".txt");
  ASSERT_EQ(run(icp + " --replay_in '" + sim + "' --replay_out '" + icp_out +
                    "' --replay_passthrough true",
                icp_out + ".txt"),
            0)
      << read_file(icp_out + ".txt");
  const auto sim_log = read_log(sim);
  const auto in = read_log(icp_out);

  // Each ICP_ODOMETRY moved to just after the 6th scan following its own (event stamps kept
  // increasing: the moved event takes that scan's).
  constexpr std::size_t kLateScans = 6;
  std::vector<Event> delayed;
  std::vector<Event> held;
  for (const Event& e : in) {
    if (e.channel == "ICP_ODOMETRY") {
      held.push_back(e);
      continue;
    }
    delayed.push_back(e);
    if (e.channel != "LIDAR_FRONT") continue;
    while (held.size() > kLateScans) {
      delayed.push_back(held.front());
      delayed.back().timestamp = e.timestamp;
      held.erase(held.begin());
    }
  }
  for (Event& e : held) {
    e.timestamp = delayed.back().timestamp;
    delayed.push_back(e);
  }
  write_log(late, delayed);

  const std::string args = " --map '" + map_yaml + "' --odom_in ICP_ODOMETRY" + kFilterArgs +
                           init_args(sim_log, 0.2, 0.1);
  const std::string wait = " --scan_wait_for_odometry true";
  auto localize = [&](const std::string& input, const std::string& extra,
                      const std::string& output) {
    return run(
        kLocalizer + args + extra + " --replay_in '" + input + "' --replay_out '" + output + "'",
        output + ".txt");
  };
  ASSERT_EQ(localize(icp_out, wait, out1), 0) << read_file(out1 + ".txt");
  ASSERT_EQ(localize(icp_out, wait, out2), 0) << read_file(out2 + ".txt");
  EXPECT_TRUE(read_file(out1) == read_file(out2)) << "lockstep outputs differ";
  ASSERT_EQ(localize(late, wait, out_late), 0) << read_file(out_late + ".txt");
  ASSERT_EQ(localize(late, wait + " --scan_wait_max_scans 4", out_late4), 0)
      << read_file(out_late4 + ".txt");
  ASSERT_EQ(localize(icp_out, "", lag), 0) << read_file(lag + ".txt");

  // The core, fed from a log the way the daemon is meant to: ICP_ODOMETRY into the buffer, the
  // scans waiting in order for odometry at or after their time, at most `capacity` of them.
  sextant::map_io::GridMap map;
  ASSERT_EQ(sextant::map_io::read_ros_map(map_yaml, map), "");
  sextant::pose2d_t truth0;
  bool have_truth = false;
  for (const Event& e : sim_log)
    if (!have_truth && e.channel == "GROUND_TRUTH") have_truth = decode(e, truth0);
  ASSERT_TRUE(have_truth);
  std::size_t scans = 0;
  for (const Event& e : in) scans += e.channel == "LIDAR_FRONT";
  auto core_driven = [&](const std::vector<Event>& log, std::size_t capacity) {
    pf::ParticleFilterConfig cfg;
    cfg.max_particles = 2000;
    cfg.min_particles = 500;
    cfg.seed = 7;
    pf::ParticleFilter f(
        cfg, {map.width, map.height, map.resolution, map.origin_x, map.origin_y, map.cells.data()});
    f.init_gaussian({truth0.x, truth0.y, truth0.theta},
                    Eigen::Vector3d(0.2 * 0.2, 0.2 * 0.2, 0.1 * 0.1).asDiagonal());
    std::vector<sextant::pose2d_t> expected;
    std::deque<sextant::laser_scan_t> waiting;
    std::int64_t newest_odometry = -1;
    auto use_oldest = [&] {
      const sextant::laser_scan_t& s = waiting.front();
      const pf::ScanView v{s.utime,     s.angle_min, s.angle_increment,
                           s.range_min, s.range_max, s.ranges};
      if (f.update(v) != pf::UpdateResult::kRejected)
        expected.push_back(published_pose(f, s.utime));
      waiting.pop_front();
    };
    for (const Event& e : log) {
      if (e.channel == "ICP_ODOMETRY") {
        sextant::odometry2d_t o;
        if (!decode(e, o)) continue;
        f.add_odometry(o.utime, {o.x, o.y, o.theta});
        newest_odometry = o.utime;
        while (!waiting.empty() && waiting.front().utime <= o.utime) use_oldest();
      } else if (e.channel == "LIDAR_FRONT") {
        sextant::laser_scan_t s;
        if (!decode(e, s)) continue;
        if (waiting.size() == capacity) use_oldest();
        waiting.push_back(
            s);  // every scan here is newer than the newest odometry, or behind one that is
        if (waiting.size() == 1 && s.utime <= newest_odometry) use_oldest();
      }
    }
    while (!waiting.empty()) use_oldest();
    return expected;
  };

  const auto out = read_log(out1);
  const auto got = estimates(out);
  ASSERT_GT(got.size(), 250u);
  expect_same_estimates(got, core_driven(in, 64), "on time");
  for (const auto& p : got) {
    EXPECT_EQ(p.frame, "map");
    EXPECT_EQ(p.child_frame, "base_link");
  }
  // A producer lagging by 6 scans changes nothing; with room for 4 waiting scans the oldest go
  // before their odometry (held), as the core driven that way.
  expect_same_estimates(estimates(read_log(out_late)), got, "6 scans late");
  const auto got4 = estimates(read_log(out_late4));
  expect_same_estimates(got4, core_driven(delayed, 4), "6 scans late, 4 waiting at most");
  bool differs = got4.size() != got.size();
  for (std::size_t i = 0; !differs && i < got.size(); ++i)
    differs = got4[i].x != got[i].x || got4[i].y != got[i].y;
  EXPECT_TRUE(differs) << "4 waiting scans cannot absorb a 6-scan lag";

  for (const std::string& f : {out1, out_late, out_late4}) {
    sextant::daemon_status_t st;
    ASSERT_TRUE(last_status(read_log(f), st));
    // Every scan waited: each one reaches the localizer before the ICP_ODOMETRY of its time.
    EXPECT_EQ(detail_value(st.detail, "scans_waited"), static_cast<long>(scans))
        << f << ": " << st.detail;
    EXPECT_EQ(st.steady_state_allocations, 0) << f << ": " << st.detail;
  }
  sextant::daemon_status_t st;
  ASSERT_TRUE(last_status(out, st));
  EXPECT_EQ(detail_value(st.detail, "drops"), 0) << st.detail;
  // The control run: no scan waited, so its output differs (each scan on the previous one's
  // odometry).
  const auto lag_log = read_log(lag);
  sextant::daemon_status_t st_lag;
  ASSERT_TRUE(last_status(lag_log, st_lag));
  EXPECT_EQ(detail_value(st_lag.detail, "scans_waited"), 0) << st_lag.detail;
  EXPECT_FALSE(read_file(lag) == read_file(out1));

  const TrackError err = track_error(sim_log, out), err_lag = track_error(sim_log, lag_log);
  std::printf(
      "sim 30 s on ICP_ODOMETRY, %zu scans: RMSE %.4f m, max %.4f m, heading RMSE %.3f deg; "
      "without the wait "
      "(previous scan's odometry held): RMSE %.4f m, max %.4f m\n",
      err.matched, err.rmse, err.max, err.heading_rmse * 180.0 / M_PI, err_lag.rmse, err_lag.max);
  EXPECT_EQ(err.matched, scans);
  EXPECT_LT(err.rmse, 0.10);
  EXPECT_LT(err.max, 0.30);
  EXPECT_LT(err.heading_rmse, 2.0 * M_PI / 180.0);

  // A scan the filter drops (non-finite angle_increment) in the 6-scans-late log is dropped at
  // once and does not push the waiting scans out: the estimates are those of the late log.
  std::vector<Event> with_bad = delayed;
  std::size_t seen = 0;
  for (std::size_t i = 0; i < with_bad.size(); ++i) {
    if (with_bad[i].channel != "LIDAR_FRONT" || ++seen != scans / 2) continue;
    sextant::laser_scan_t bad;
    ASSERT_TRUE(decode(with_bad[i], bad));
    bad.utime += 1;
    bad.angle_increment = std::numeric_limits<float>::quiet_NaN();
    Event e = with_bad[i];
    e.data.resize(static_cast<std::size_t>(bad.getEncodedSize()));
    ASSERT_EQ(bad.encode(e.data.data(), 0, static_cast<int>(e.data.size())),
              static_cast<int>(e.data.size()));
    with_bad.insert(with_bad.begin() + static_cast<std::ptrdiff_t>(i) + 1, e);
    break;
  }
  const std::string bad_in = path("icp_late_bad.lcm"), out_bad = path("out_late_bad.lcm");
  write_log(bad_in, with_bad);
  ASSERT_EQ(localize(bad_in, wait, out_bad), 0) << read_file(out_bad + ".txt");
  const auto bad_log = read_log(out_bad);
  expect_same_estimates(estimates(bad_log), got, "6 scans late, one bad scan");
  sextant::daemon_status_t st_bad;
  ASSERT_TRUE(last_status(bad_log, st_bad));
  EXPECT_EQ(detail_value(st_bad.detail, "scans_bad_geometry"), 1) << st_bad.detail;
  EXPECT_EQ(detail_value(st_bad.detail, "scans_wait_flushed"), 0) << st_bad.detail;

  // The producer stops half-way (no ICP_ODOMETRY after the middle scan): the scans after it wait
  // at most scan_wait_max_s (1 s of log time in lockstep, 10 scans of the 10 Hz simulator), not
  // until the ring of 64 is full, then go with the odometry there is.
  std::int64_t middle = 0;
  seen = 0;
  for (const Event& e : in)
    if (e.channel == "LIDAR_FRONT" && ++seen == scans / 2) middle = e.timestamp;
  std::vector<Event> stopped;
  std::size_t scans_after = 0;
  for (const Event& e : in) {
    if (e.channel == "ICP_ODOMETRY" && e.timestamp > middle) continue;
    scans_after += e.channel == "LIDAR_FRONT" && e.timestamp > middle;
    stopped.push_back(e);
  }
  const std::string stop_in = path("icp_stopped.lcm"), out_stop = path("out_stopped.lcm");
  write_log(stop_in, stopped);
  ASSERT_EQ(localize(stop_in, wait, out_stop), 0) << read_file(out_stop + ".txt");
  sextant::daemon_status_t st_stop;
  ASSERT_TRUE(last_status(read_log(out_stop), st_stop));
  ASSERT_GT(scans_after, 100u);
  EXPECT_EQ(detail_value(st_stop.detail, "scans_wait_overflow"), 0) << st_stop.detail;
  EXPECT_EQ(detail_value(st_stop.detail, "scans_waiting"), 0) << st_stop.detail;
  const long expired = detail_value(st_stop.detail, "scans_wait_expired");
  const long flushed = detail_value(st_stop.detail, "scans_wait_flushed");
  EXPECT_EQ(static_cast<std::size_t>(expired + flushed), scans_after) << st_stop.detail;
  EXPECT_LE(flushed, 11) << st_stop.detail;  // at most ~1 s of scans wait at the end of the log
  EXPECT_EQ(st_stop.steady_state_allocations, 0) << st_stop.detail;
}
