// localizer daemon: implausible odometry dropped and counted (a 3 m spike, x = 1e300, an absurd
// heading), a persistent odometry jump re-based, scans with unusable geometry dropped, no
// non-finite estimate published; the map -> odom correction published with each estimate; a
// run-time request for global relocalization.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sextant/laser_scan_t.hpp>
#include <sextant/odometry2d_t.hpp>

#include "localizer_test_support.hpp"
#include "sextant/particle_filter/pose2.hpp"

using namespace loctest;
namespace pf = sextant::particle_filter;

namespace {
std::vector<sextant::pose2d_t> poses(const std::vector<Event>& log, const std::string& channel) {
  std::vector<sextant::pose2d_t> out;
  for (const Event& e : log) {
    sextant::pose2d_t p;
    if (e.channel == channel && decode(e, p)) out.push_back(p);
  }
  return out;
}

std::size_t nonfinite(const std::vector<sextant::pose2d_t>& ps) {
  std::size_t n = 0;
  for (const auto& p : ps) {
    bool ok = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
    for (double c : p.cov) ok = ok && std::isfinite(c);
    n += ok ? 0 : 1;
  }
  return n;
}

sextant::pose2d_t first_truth(const std::vector<Event>& in) {
  sextant::pose2d_t t;
  for (const Event& e : in)
    if (e.channel == "GROUND_TRUTH" && decode(e, t)) break;
  return t;
}

struct DaemonRun {
  std::vector<Event> out;
  sextant::daemon_status_t status;
  TrackError error;
};

DaemonRun run_localizer(const std::vector<Event>& truth_log, const std::vector<Event>& input,
                        const std::string& args, const std::string& name,
                        std::int64_t score_after = 0) {
  DaemonRun r;
  const std::string in = path(name + "_in.lcm"), out = path(name + "_out.lcm");
  write_log(in, input);
  EXPECT_EQ(
      run(kLocalizer + args + " --replay_in '" + in + "' --replay_out '" + out + "'", out + ".txt"),
      0)
      << read_file(out + ".txt");
  r.out = read_log(out);
  EXPECT_TRUE(last_status(r.out, r.status));
  r.error = track_error(truth_log, r.out, score_after);
  return r;
}
}  // namespace

TEST(LocalizerRobustness, ImplausibleOdometryIsDroppedAndCountedAndTrackingHolds) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kLocalizer;
  const std::string sim = path("sim.lcm"), map = path("map.yaml");
  ASSERT_TRUE(make_sim(sim, map, 20.0)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  // Scans 50, 100 and 150: the odometry sample the scan is interpolated at (the last one at or
  // before its time) is replaced by a bad one: moved by 3 m, x = 1e300, heading 1e300.
  std::vector<std::size_t> bad_index;
  {
    int scans = 0;
    std::size_t last_odometry = 0;
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (in[i].channel == "ODOMETRY") last_odometry = i;
      if (in[i].channel == "LIDAR_FRONT" && (++scans == 50 || scans == 100 || scans == 150))
        bad_index.push_back(last_odometry);
    }
  }
  ASSERT_EQ(bad_index.size(), 3u);
  std::vector<Event> log;
  int scans = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Event& e = in[i];
    const auto bad = std::find(bad_index.begin(), bad_index.end(), i);
    if (bad != bad_index.end()) {
      sextant::odometry2d_t o;
      ASSERT_TRUE(decode(e, o));
      const auto k = bad - bad_index.begin();
      if (k == 0) o.x += 3.0;
      if (k == 1) o.x = 1e300;
      if (k == 2) o.theta = 1e300;
      log.push_back(encode("ODOMETRY", o, e.timestamp));
      continue;
    }
    if (e.channel == "LIDAR_FRONT" &&
        (++scans == 60 || scans == 120)) {  // unusable geometry, then the real scan
      sextant::laser_scan_t g;
      ASSERT_TRUE(decode(e, g));
      g.utime -= 1;
      if (scans == 60)
        g.angle_increment = 0.0f;
      else
        g.angle_min = 1e30f;
      log.push_back(encode("LIDAR_FRONT", g, e.timestamp));
    }
    log.push_back(e);
  }
  const std::string args = " --map '" + map + "'" + kFilterArgs + init_args(in);
  const DaemonRun gated = run_localizer(in, log, args, "gated");
  const std::string& d = gated.status.detail;
  EXPECT_EQ(detail_value(d, "odometry_implausible"), 3) << d;
  EXPECT_EQ(detail_value(d, "odometry_rebased"), 0) << d;
  EXPECT_EQ(detail_value(d, "scans_bad_geometry"), 2) << d;
  EXPECT_EQ(detail_value(d, "estimates_nonfinite"), 0) << d;
  EXPECT_EQ(detail_value(d, "localized"), 1) << d;
  EXPECT_EQ(gated.status.steady_state_allocations, 0) << d;
  EXPECT_EQ(nonfinite(poses(gated.out, "POSE_ESTIMATE")), 0u);
  EXPECT_GT(gated.error.matched, 180u);
  EXPECT_LT(gated.error.rmse, 0.10);
  EXPECT_LT(gated.error.max, 0.30);

  // The same input without the gate: the estimate is lost, and no non-finite pose goes out
  // (those are counted instead).
  const DaemonRun open = run_localizer(in, log, args + " --gate_enabled false", "open");
  std::printf(
      "gate on: rmse %.3f m max %.3f m; gate off: rmse %.3f m max %.3f m, estimates_nonfinite "
      "%ld\n",
      gated.error.rmse, gated.error.max, open.error.rmse, open.error.max,
      detail_value(open.status.detail, "estimates_nonfinite"));
  EXPECT_EQ(nonfinite(poses(open.out, "POSE_ESTIMATE")), 0u);
  EXPECT_GT(open.error.max, 1.0) << open.status.detail;
}

// Odometry whose frame jumps at one sample and stays there (an odometry reset): re-based, the
// filter keeps tracking, and MAP_TO_ODOM composed with the odometry as received gives the
// published estimate (before and after the jump).
TEST(LocalizerRobustness, PersistentOdometryJumpIsRebasedAndMapToOdomFollowsIt) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kLocalizer;
  const std::string sim = path("sim.lcm"), map = path("map.yaml");
  ASSERT_TRUE(make_sim(sim, map, 20.0)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  const pf::Pose2 jump{3.0, -1.0, 0.5};
  std::vector<Event> log;
  std::vector<std::pair<std::int64_t, pf::Pose2>> odometry;  // as sent
  int odoms = 0;
  for (const Event& e : in) {
    sextant::odometry2d_t o;
    if (e.channel == "ODOMETRY" && decode(e, o)) {
      if (++odoms >= 300) {
        const pf::Pose2 p = pf::compose(jump, {o.x, o.y, o.theta});
        o.x = p.x;
        o.y = p.y;
        o.theta = p.theta;
      }
      odometry.push_back({o.utime, {o.x, o.y, o.theta}});
      log.push_back(encode("ODOMETRY", o, e.timestamp));
      continue;
    }
    log.push_back(e);
  }
  const std::string args = " --map '" + map + "'" + kFilterArgs + init_args(in);
  const DaemonRun r = run_localizer(in, log, args, "jump");
  const std::string& d = r.status.detail;
  EXPECT_EQ(detail_value(d, "odometry_implausible"), 1) << d;
  EXPECT_EQ(detail_value(d, "odometry_rebased"), 1) << d;
  EXPECT_EQ(detail_value(d, "localized"), 1) << d;
  EXPECT_LT(r.error.rmse, 0.10);
  EXPECT_LT(r.error.max, 0.30);

  const auto est = poses(r.out, "POSE_ESTIMATE");
  const auto corr = poses(r.out, "MAP_TO_ODOM");
  ASSERT_GT(est.size(), 150u);
  // Every estimate has its correction, except scans between the rejected sample and the
  // re-based one (the raw odometry is not interpolated across a jump).
  EXPECT_GE(corr.size() + 2, est.size());
  EXPECT_LE(corr.size(), est.size());
  std::size_t checked = 0, after_jump = 0;
  std::size_t j = 0;
  for (const auto& c : corr) {
    EXPECT_EQ(c.frame, "map");
    EXPECT_EQ(c.child_frame, "odom");
    while (j < est.size() && est[j].utime < c.utime) ++j;
    ASSERT_LT(j, est.size());
    ASSERT_EQ(est[j].utime, c.utime);
    // The odometry at the estimate's time, interpolated here from what was sent (the sample
    // the gate rejected, number 300, left out).
    std::size_t k = 1;
    while (k < odometry.size() && (odometry[k].first < c.utime || k == 299)) ++k;
    std::size_t k0 = k - 1 == 299 ? k - 2 : k - 1;
    if (k >= odometry.size() || odometry[k0].first > c.utime) continue;
    const auto& [t0, p0] = odometry[k0];
    const auto& [t1, p1] = odometry[k];
    const double a = static_cast<double>(c.utime - t0) / static_cast<double>(t1 - t0);
    const pf::Pose2 odom{p0.x + a * (p1.x - p0.x), p0.y + a * (p1.y - p0.y),
                         pf::wrap_angle(p0.theta + a * pf::wrap_angle(p1.theta - p0.theta))};
    const pf::Pose2 map_pose = pf::compose({c.x, c.y, c.theta}, odom);
    EXPECT_NEAR(map_pose.x, est[j].x, 1e-6);
    EXPECT_NEAR(map_pose.y, est[j].y, 1e-6);
    EXPECT_NEAR(pf::wrap_angle(map_pose.theta - est[j].theta), 0.0, 1e-6);
    ++checked;
    after_jump += c.utime > odometry[299].first;
  }
  EXPECT_GT(checked, 150u);
  EXPECT_GT(after_jump, 100u);
  // The correction moved by the jump: before it ~identity-ish sim drift, after it the inverse jump.
  const pf::Pose2 first{corr.front().x, corr.front().y, corr.front().theta};
  const pf::Pose2 final_{corr.back().x, corr.back().y, corr.back().theta};
  const pf::Pose2 moved = pf::between(first, final_);
  EXPECT_GT(std::hypot(moved.x, moved.y), 2.0);
}

// Started 2 m off the truth the filter stays lost; a request on GLOBAL_LOCALIZATION at 2 s
// re-initialises it uniformly over the free cells and it localizes globally and tracks. The
// built-in floor plan has look-alike places: global localization from the start converges for
// 5 of 9 seed / particle-count cases (2000, 5000, 10000 particles x seeds 1, 2, 7); this case
// (2000, seed 1) is one that does, from the start and on request.
TEST(LocalizerRobustness, GlobalLocalizationRequestRelocalizesAtRunTime) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kLocalizer;
  const std::string sim = path("sim.lcm"), map = path("map.yaml");
  ASSERT_TRUE(make_sim(sim, map, 40.0)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  const sextant::pose2d_t t0 = first_truth(in);
  const std::string wrong_start = " --init pose --init_x " + std::to_string(t0.x + 2.0) +
                                  " --init_y " + std::to_string(t0.y) +
                                  " --init_sigma_xy 0.1 --init_sigma_theta 0.05";
  std::vector<Event> log;
  std::int64_t request_utime = 0;
  for (const Event& e : in) {
    log.push_back(e);
    if (request_utime == 0 && e.timestamp > in.front().timestamp + 2'000'000) {
      sextant::pose2d_t req{};
      req.utime = e.timestamp;
      log.push_back(encode("GLOBAL_LOCALIZATION", req, e.timestamp));
      request_utime = e.timestamp;
    }
  }
  const std::string args =
      " --map '" + map + "'" + wrong_start + " --max_particles 2000 --min_particles 500 --seed 1";
  std::vector<Event> control;
  for (const Event& e : log)
    if (e.channel != "GLOBAL_LOCALIZATION") control.push_back(e);
  const std::int64_t score_after = request_utime + 15'000'000;
  const DaemonRun lost = run_localizer(in, control, args, "control", score_after);
  const DaemonRun r = run_localizer(in, log, args, "request", score_after);
  std::printf("after the request + 15 s: rmse %.3f m (without the request %.3f m)\n", r.error.rmse,
              lost.error.rmse);
  EXPECT_GT(lost.error.rmse, 0.5) << "the control run should stay lost";
  EXPECT_EQ(detail_value(r.status.detail, "global_requests"), 1) << r.status.detail;
  EXPECT_EQ(detail_value(r.status.detail, "localized"), 1) << r.status.detail;
  EXPECT_GT(r.error.matched, 100u);
  EXPECT_LT(r.error.rmse, 0.10);
}

// A clock step back of 3 h half way through (every message and log stamp after 10 s moved back
// by 3 h): the runtime confirms the jump, the localizer forgets its odometry and scan time base
// and keeps tracking in the new time base; with the guard off (time_jump_window 0) every later
// scan is rejected as going backwards.
TEST(LocalizerRobustness, ClockStepBackKeepsTracking) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim))
    GTEST_SKIP() << "missing " << kLocalizer;
  const std::string sim = path("sim.lcm"), map = path("map.yaml");
  ASSERT_TRUE(make_sim(sim, map, 20.0)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  constexpr std::int64_t kStep = -3LL * 3600 * 1'000'000;
  const std::int64_t cut = in.front().timestamp + 10'000'000;
  std::vector<Event> log;
  for (const Event& e : in) {
    if (e.timestamp < cut) {
      log.push_back(e);
      continue;
    }
    sextant::odometry2d_t o;
    sextant::laser_scan_t s;
    sextant::pose2d_t p;
    if (e.channel == "ODOMETRY" && decode(e, o)) {
      o.utime += kStep;
      log.push_back(encode("ODOMETRY", o, e.timestamp + kStep));
    } else if (e.channel == "LIDAR_FRONT" && decode(e, s)) {
      s.utime += kStep;
      log.push_back(encode("LIDAR_FRONT", s, e.timestamp + kStep));
    } else if (e.channel == "GROUND_TRUTH" && decode(e, p)) {
      p.utime += kStep;
      log.push_back(encode("GROUND_TRUTH", p, e.timestamp + kStep));
    }
  }
  const std::string args = " --map '" + map + "'" + kFilterArgs + init_args(in);
  // Estimates after the step, and their error against the (stepped) truth of the same stamp.
  std::map<std::int64_t, sextant::pose2d_t> truth;
  for (const Event& e : log) {
    sextant::pose2d_t p;
    if (e.channel == "GROUND_TRUTH" && decode(e, p)) truth[p.utime] = p;
  }
  struct After {
    std::size_t before = 0, after = 0;
    double max_error = 0.0;
  };
  const auto after_step = [&](const DaemonRun& r) {
    After a;
    for (const auto& q : poses(r.out, "POSE_ESTIMATE")) {
      if (q.utime >= cut + kStep / 2) {
        ++a.before;
        continue;
      }
      ++a.after;
      const auto t = truth.find(q.utime);
      if (t != truth.end())
        a.max_error = std::max(a.max_error, std::hypot(q.x - t->second.x, q.y - t->second.y));
    }
    return a;
  };
  const DaemonRun guarded = run_localizer(in, log, args, "guarded");
  const After g = after_step(guarded);
  std::printf("clock step back: %zu estimates before the step, %zu after (max error %.3f m)\n",
              g.before, g.after, g.max_error);
  EXPECT_GT(g.before, 50u);
  EXPECT_GT(g.after, g.before * 8 / 10) << guarded.status.detail;
  EXPECT_LT(g.max_error, 0.30);

  const DaemonRun unguarded = run_localizer(in, log, args + " --time_jump_window 0", "unguarded");
  EXPECT_LT(after_step(unguarded).after, 5u) << unguarded.status.detail;
}
