// The simulator end to end: the sextant-sim executable and run_simulation() writing logs,
// checked against the map, the ray caster, the odometry model and each other.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sextant/laser_scan_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sstream>
#include <string>

#include "sextant/grid_raycast/grid_raycaster.hpp"
#include "sextant/io/atomic_file.hpp"
#include "sextant/io/ros_map.hpp"
#include "sextant/sim/floor_plan.hpp"
#include "sextant/sim/odometry_noise.hpp"
#include "sextant/sim/simulation.hpp"
#include "sextant/sim/unicycle_driver.hpp"
#include "sim_test_support.hpp"

namespace fs = std::filesystem;
using namespace sextant;
using namespace sextant::sim;

namespace {

fs::path out_dir() {
  fs::path d = fs::path(SEXTANT_TEST_OUTPUT_DIR);
  fs::create_directories(d);
  return d;
}

struct ExeResult {
  int status;
  std::string output;
};
ExeResult run_sim(const std::string& args) {
  // ctest runs each test in its own process, two at a time: one output file per test.
  const fs::path log =
      out_dir() / (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                   ".sim_output.txt");
  const std::string cmd =
      std::string(SEXTANT_SIM_EXE) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::string text;
  (void)map_io::read_whole_file(log, text);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, text};
}

std::string slurp(const fs::path& p) {
  std::string s;
  EXPECT_EQ(map_io::read_whole_file(p, s), "");
  return s;
}

grid_raycast::GridView view_of(const map_io::GridMap& m) {
  return {m.cells.data(), m.width, m.height, m.resolution, m.origin_x, m.origin_y, m.origin_yaw};
}

TEST(SimLog, SameSeedIsByteIdenticalOtherSeedDiffers) {
  const fs::path d = out_dir();
  const std::string common =
      " --duration 10 --dropout-prob 0.05 --garbage-prob 0.01 --corrupt-prob 0.02 --quiet";
  const ExeResult a = run_sim("--out " + (d / "a.lcmlog").string() + " --truth-tum " +
                              (d / "a.tum").string() + " --seed 5" + common);
  const ExeResult b = run_sim("--out " + (d / "b.lcmlog").string() + " --truth-tum " +
                              (d / "b.tum").string() + " --seed 5" + common);
  const ExeResult c = run_sim("--out " + (d / "c.lcmlog").string() + " --seed 6" + common);
  ASSERT_EQ(a.status, 0) << a.output;
  ASSERT_EQ(b.status, 0) << b.output;
  ASSERT_EQ(c.status, 0) << c.output;
  const std::string la = slurp(d / "a.lcmlog"), lb = slurp(d / "b.lcmlog"),
                    lc = slurp(d / "c.lcmlog");
  EXPECT_GT(la.size(), 100000u);
  EXPECT_TRUE(la == lb) << "same seed, different logs";
  EXPECT_FALSE(la == lc) << "different seeds, same log";
  EXPECT_TRUE(slurp(d / "a.tum") == slurp(d / "b.tum"));
  EXPECT_FALSE(fs::exists(d / "a.lcmlog.partial"));
}

// Rates, timestamps, frames and the contents of every channel of a default run.
TEST(SimLog, ChannelsRatesAndTimestamps) {
  const fs::path d = out_dir();
  const ExeResult r = run_sim("--out " + (d / "rates.lcmlog").string() +
                              " --duration 20 --start-utime 1000000 --quiet" + " --truth-tum " +
                              (d / "rates.tum").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto events = sim_test::read_log((d / "rates.lcmlog").string());
  std::map<std::string, std::vector<std::int64_t>> times;
  sextant::laser_scan_t scan;
  sextant::odometry2d_t odom;
  sextant::pose2d_t pose;
  std::int64_t last = 0;
  for (const auto& e : events) {
    ASSERT_GE(e.utime, last);  // log in time order
    last = e.utime;
    times[e.channel].push_back(e.utime);
    if (e.channel == "LIDAR_FRONT") {
      ASSERT_TRUE(sim_test::decode(e, scan));
      ASSERT_EQ(scan.utime, e.utime);
      ASSERT_EQ(scan.nranges, 360);
      ASSERT_EQ(scan.frame, "laser_front");
      ASSERT_FLOAT_EQ(scan.angle_min, static_cast<float>(-M_PI));
      ASSERT_FLOAT_EQ(scan.angle_increment, static_cast<float>(2 * M_PI / 360));
      ASSERT_EQ(scan.range_max, 12.0f);
      ASSERT_EQ(scan.nintensities, 0);
    } else if (e.channel == "ODOMETRY") {
      ASSERT_TRUE(sim_test::decode(e, odom));
      ASSERT_EQ(odom.utime, e.utime);
      ASSERT_EQ(odom.frame, "odom");
      ASSERT_EQ(odom.child_frame, "base_link");
    } else if (e.channel == "GROUND_TRUTH") {
      ASSERT_TRUE(sim_test::decode(e, pose));
      ASSERT_EQ(pose.utime, e.utime);
      ASSERT_EQ(pose.frame, "map");
      ASSERT_GT(pose.theta, -M_PI);
      ASSERT_LE(pose.theta, M_PI);
    } else {
      FAIL() << "unexpected channel " << e.channel;
    }
  }
  // 20 s at 50 Hz and 10 Hz, both ends included; every scan time is an odometry time.
  ASSERT_EQ(times["ODOMETRY"].size(), 1001u);
  ASSERT_EQ(times["LIDAR_FRONT"].size(), 201u);
  ASSERT_EQ(times["GROUND_TRUTH"].size(), 1001u);
  for (std::size_t k = 0; k < 1001; ++k)
    ASSERT_EQ(times["ODOMETRY"][k], 1000000 + static_cast<std::int64_t>(k) * 20000);
  for (std::size_t k = 0; k < 201; ++k)
    ASSERT_EQ(times["LIDAR_FRONT"][k], 1000000 + static_cast<std::int64_t>(k) * 100000);
  EXPECT_EQ(times["GROUND_TRUTH"], times["ODOMETRY"]);
  // The TUM file holds the same poses.
  std::ifstream tum(d / "rates.tum");
  std::string line;
  int lines = 0;
  double t0 = 0, x0 = 0, y0 = 0, z = 1, qx = 1, qy = 1, qz = 0, qw = 0;
  while (std::getline(tum, line)) {
    if (lines == 0) std::istringstream(line) >> t0 >> x0 >> y0 >> z >> qx >> qy >> qz >> qw;
    ++lines;
  }
  EXPECT_EQ(lines, 1001);
  EXPECT_DOUBLE_EQ(t0, 1.0);
  EXPECT_NEAR(x0, 4.5, 1e-9);  // the built-in loop starts at (4.5, 4.5) facing east
  EXPECT_NEAR(y0, 4.5, 1e-9);
  EXPECT_EQ(z, 0.0);
  EXPECT_EQ(qx, 0.0);
  EXPECT_EQ(qy, 0.0);
  EXPECT_NEAR(qz * qz + qw * qw, 1.0, 1e-9);
  EXPECT_NEAR(qz, 0.0, 1e-9);
}

// Noise-free: every scan equals the ray cast of its ground-truth pose (through the laser mount)
// in the map the simulator wrote out, every hit end point lies on an occupied cell, and the
// odometry equals the ground truth expressed in the start frame.
TEST(SimLog, NoiseFreeScansAndOdometryAreExact) {
  const fs::path d = out_dir();
  const ExeResult r = run_sim(
      "--out " + (d / "exact.lcmlog").string() + " --write-map " + (d / "exact_map.yaml").string() +
      " --no-noise --duration 30 --laser-x 0.2 --laser-y -0.05 --laser-yaw-deg 10 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  map_io::GridMap map;
  ASSERT_EQ(map_io::read_ros_map(d / "exact_map.yaml", map), "");
  const auto view = view_of(map);
  grid_raycast::GridRaycaster caster;
  std::map<std::int64_t, Eigen::Vector3d> truth;
  Eigen::Vector3d start(0, 0, 0);
  sextant::pose2d_t pose;
  sextant::laser_scan_t scan;
  sextant::odometry2d_t odom;
  int scans = 0, hits = 0, odoms = 0;
  const auto events = sim_test::read_log((d / "exact.lcmlog").string());
  for (const auto& e : events) {
    if (e.channel == "GROUND_TRUTH") {
      ASSERT_TRUE(sim_test::decode(e, pose));
      if (truth.empty()) start = {pose.x, pose.y, pose.theta};
      truth[e.utime] = {pose.x, pose.y, pose.theta};
    } else if (e.channel == "ODOMETRY") {
      ASSERT_TRUE(sim_test::decode(e, odom));
      const Eigen::Vector3d& p = truth.at(e.utime);
      // Ground truth in the start frame: R(-theta0) (p - p0), theta - theta0.
      const double c = std::cos(start.z()), s = std::sin(start.z());
      const double ex = c * (p.x() - start.x()) + s * (p.y() - start.y());
      const double ey = -s * (p.x() - start.x()) + c * (p.y() - start.y());
      ASSERT_NEAR(odom.x, ex, 1e-9) << e.utime;
      ASSERT_NEAR(odom.y, ey, 1e-9) << e.utime;
      ASSERT_NEAR(wrap_angle(odom.theta - (p.z() - start.z())), 0.0, 1e-9) << e.utime;
      ++odoms;
    } else if (e.channel == "LIDAR_FRONT") {
      ASSERT_TRUE(sim_test::decode(e, scan));
      const Eigen::Vector3d& b = truth.at(e.utime);
      const double sx = b.x() + std::cos(b.z()) * 0.2 - std::sin(b.z()) * -0.05;
      const double sy = b.y() + std::sin(b.z()) * 0.2 + std::cos(b.z()) * -0.05;
      const double sth = b.z() + 10.0 * M_PI / 180.0;
      for (int i = 0; i < scan.nranges; ++i) {
        const double a = sth + (-M_PI) + i * (2 * M_PI / 360);
        const auto h = caster.cast(view, sx, sy, a, 12.0);
        ASSERT_EQ(scan.ranges[static_cast<std::size_t>(i)], static_cast<float>(h.range))
            << "scan " << scans << " beam " << i;
        if (!h.hit) continue;
        ++hits;
        // The end point lies on the border of the occupied cell that was hit.
        ASSERT_EQ(map.at(h.col, h.row), 100);
        const double ex = sx + h.range * std::cos(a) - map.origin_x;
        const double ey = sy + h.range * std::sin(a) - map.origin_y;
        const double res = map.resolution, eps = 1e-9;
        ASSERT_TRUE(ex >= h.col * res - eps && ex <= (h.col + 1) * res + eps &&
                    ey >= h.row * res - eps && ey <= (h.row + 1) * res + eps);
        const bool on_border =
            std::abs(ex - h.col * res) < eps || std::abs(ex - (h.col + 1) * res) < eps ||
            std::abs(ey - h.row * res) < eps || std::abs(ey - (h.row + 1) * res) < eps;
        ASSERT_TRUE(on_border) << ex << " " << ey;
      }
      ++scans;
    }
  }
  EXPECT_EQ(scans, 301);
  EXPECT_EQ(odoms, 1501);
  EXPECT_GT(hits, scans * 300);  // indoors nearly every beam returns
}

// With noise, the per-step odometry errors, normalised by the model's standard deviations,
// have zero mean and unit variance (the log carries the configured model).
TEST(SimLog, OdometryIncrementsFollowTheNoiseModel) {
  SimConfig cfg;
  cfg.seed = 21;
  cfg.laps = 0;
  cfg.duration = 200;
  // Translation noise small against a step (sigma about 0.1 * 1 cm), so a noisy step never
  // runs backwards, which would flip the recovered rot1 by pi.
  cfg.odom_noise = {0.05, 0.05, 0.01, 0.001};
  cfg.lidar.beams = 8;  // keep it quick: only odometry matters here
  const map_io::GridMap map = builtin_floor_plan();
  sim_test::MemorySink sink;
  SimStats stats;
  std::vector<TruthSample> truth;
  ASSERT_EQ(run_simulation(cfg, map, builtin_waypoints(), sink, stats, &truth), "");
  std::map<std::int64_t, Eigen::Vector3d> truth_at;
  for (const auto& t : truth) truth_at[t.utime] = t.pose;
  sextant::odometry2d_t msg;
  bool have_prev = false;
  Eigen::Vector3d prev_odom, prev_truth;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& e : sink.events) {
    if (e.channel != "ODOMETRY") continue;
    ASSERT_TRUE(sim_test::decode(e, msg));
    const Eigen::Vector3d o(msg.x, msg.y, msg.theta), t = truth_at.at(e.utime);
    if (have_prev) {
      const RtrMotion tm = decompose_motion(prev_truth, t);
      if (tm.trans >
          0.009) {  // cruising steps (0.5 m/s at 50 Hz = 1 cm); turning on the spot has no rot1
        const RtrMotion om = decompose_motion(prev_odom, o);
        const Eigen::Vector3d var = rtr_variances(cfg.odom_noise, tm);
        const Eigen::Vector3d z((tm.rot1 - wrap_angle(om.rot1)) / std::sqrt(var[0]),
                                (tm.trans - om.trans) / std::sqrt(var[1]),
                                wrap_angle(tm.rot2 - om.rot2) / std::sqrt(var[2]));
        sum += z;
        sq += z.cwiseProduct(z);
        ++n;
      }
    }
    prev_odom = o;
    prev_truth = t;
    have_prev = true;
  }
  ASSERT_GT(n, 5000);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(sum[k] / n, 0.0, 4.5 / std::sqrt(n)) << k;
    EXPECT_NEAR(sq[k] / n, 1.0, 4.5 * std::sqrt(2.0 / n)) << k;
  }
  // The noise did move the odometry away from the truth.
  EXPECT_GT((stats.final_odom - Eigen::Vector3d::Zero()).norm(), 0.0);
}

TEST(SimLog, CorruptedPayloadsAreCountedAndMostlyUndecodable) {
  SimConfig cfg;
  cfg.laps = 0;
  cfg.duration = 60;
  cfg.corrupt_prob = 0.2;
  sim_test::MemorySink sink;
  SimStats stats;
  ASSERT_EQ(run_simulation(cfg, builtin_floor_plan(), builtin_waypoints(), sink, stats), "");
  long eligible = 0, bad = 0;
  sextant::laser_scan_t scan;
  sextant::odometry2d_t odom;
  sextant::pose2d_t pose;
  for (const auto& e : sink.events) {
    if (e.channel == "GROUND_TRUTH") {
      ASSERT_TRUE(sim_test::decode(e, pose));  // never corrupted
      continue;
    }
    ++eligible;
    const bool ok =
        e.channel == "LIDAR_FRONT" ? sim_test::decode(e, scan) : sim_test::decode(e, odom);
    bad += ok ? 0 : 1;
  }
  const double p = static_cast<double>(stats.corrupted_messages) / static_cast<double>(eligible);
  EXPECT_NEAR(p, 0.2, 5.0 * std::sqrt(0.2 * 0.8 / static_cast<double>(eligible)));
  EXPECT_LE(bad, stats.corrupted_messages);      // an intact message always decodes
  EXPECT_GE(bad * 2, stats.corrupted_messages);  // truncation and random bytes never decode
}

TEST(SimLog, WrittenMapRoundTripsToTheBuiltinPlan) {
  const fs::path d = out_dir();
  const ExeResult r = run_sim("--out " + (d / "m.lcmlog").string() + " --write-map " +
                              (d / "builtin.yaml").string() + " --write-map-png " +
                              (d / "builtin.png").string() + " --duration 1 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  map_io::GridMap back;
  ASSERT_EQ(map_io::read_ros_map(d / "builtin.yaml", back), "");
  const map_io::GridMap plan = builtin_floor_plan();
  EXPECT_EQ(back.width, plan.width);
  EXPECT_EQ(back.height, plan.height);
  EXPECT_EQ(back.origin_x, plan.origin_x);
  EXPECT_EQ(back.origin_y, plan.origin_y);
  EXPECT_EQ(back.resolution, plan.resolution);
  EXPECT_TRUE(back.cells == plan.cells);
  EXPECT_GT(fs::file_size(d / "builtin.png"), 100u);
}

// A user map (rotated, with its own waypoints): scans are still the exact casts.
TEST(SimLog, UserMapWithWaypointFile) {
  const fs::path d = out_dir();
  map_io::GridMap room;
  room.resolution = 0.1;
  room.origin_x = 2.0;
  room.origin_y = -1.0;
  room.origin_yaw = 0.5;
  room.resize(60, 40, 0);
  for (int c = 0; c < 60; ++c) room.at(c, 0) = room.at(c, 39) = 100;
  for (int r = 0; r < 40; ++r) room.at(0, r) = room.at(59, r) = 100;
  ASSERT_EQ(map_io::write_ros_map(d / "room.yaml", room), "");
  // Waypoints in the map frame: grid points (1.5, 1.5) .. (4.5, 2.5) m rotated by 0.5 rad.
  std::ofstream w(d / "room_wp.txt");
  const double c = std::cos(0.5), s = std::sin(0.5);
  for (auto [gx, gy] :
       {std::pair{1.5, 1.5}, std::pair{4.5, 1.5}, std::pair{4.5, 2.5}, std::pair{1.5, 2.5}})
    w << 2.0 + c * gx - s * gy << " " << -1.0 + s * gx + c * gy << "\n";
  w.close();
  const ExeResult r = run_sim("--out " + (d / "room.lcmlog").string() + " --map " +
                              (d / "room.yaml").string() + " --waypoints " +
                              (d / "room_wp.txt").string() + " --no-noise --laps 2 --range-max 30");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("2 laps"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("100%"), std::string::npos) << r.output;  // progress lines
  map_io::GridMap back;
  ASSERT_EQ(map_io::read_ros_map(d / "room.yaml", back), "");
  grid_raycast::GridRaycaster caster;
  const auto view = view_of(back);
  std::map<std::int64_t, Eigen::Vector3d> truth;
  sextant::pose2d_t pose;
  sextant::laser_scan_t scan;
  int scans = 0;
  for (const auto& e : sim_test::read_log((d / "room.lcmlog").string())) {
    if (e.channel == "GROUND_TRUTH" && sim_test::decode(e, pose))
      truth[e.utime] = {pose.x, pose.y, pose.theta};
    if (e.channel != "LIDAR_FRONT") continue;
    ASSERT_TRUE(sim_test::decode(e, scan));
    const Eigen::Vector3d& b = truth.at(e.utime);
    for (int i = 0; i < scan.nranges; ++i) {
      const auto h = caster.cast(view, b.x(), b.y(), b.z() - M_PI + i * (2 * M_PI / 360), 30.0);
      ASSERT_TRUE(h.hit);  // a closed room
      ASSERT_EQ(scan.ranges[static_cast<std::size_t>(i)], static_cast<float>(h.range));
    }
    ++scans;
  }
  EXPECT_GT(scans, 50);
}

TEST(SimLog, BadInputGivesClearErrorsAndNonZeroExit) {
  const fs::path d = out_dir();
  const std::string out = " --out " + (d / "bad.lcmlog").string();
  ExeResult r = run_sim("--duration 1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("option --out: required"), std::string::npos) << r.output;
  r = run_sim(out + " --map " + (d / "missing.yaml").string() + " --waypoints x.txt");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("missing.yaml: no such file"), std::string::npos) << r.output;
  std::ofstream(d / "bad_wp.txt") << "1 1\n2 oops\n";
  r = run_sim(out + " --waypoints " + (d / "bad_wp.txt").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad_wp.txt:2: expected 'x y'"), std::string::npos) << r.output;
  r = run_sim(out + " --beams -3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("'beams'"), std::string::npos) << r.output;
  r = run_sim("--out /nonexistent_dir/x.lcmlog --duration 1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("/nonexistent_dir/x.lcmlog"), std::string::npos) << r.output;
  r = run_sim("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("--alpha1"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "bad.lcmlog"));
}

}  // namespace
