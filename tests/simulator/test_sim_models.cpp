// The simulator's models in-process: odometry noise moments, lidar noise, dropouts and garbage,
// the driver on the built-in loop, waypoint files and the command line.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/grid_raycast/grid_raycaster.hpp"
#include "sextant/sim/floor_plan.hpp"
#include "sextant/sim/lidar_model.hpp"
#include "sextant/sim/odometry_noise.hpp"
#include "sextant/sim/sim_cli.hpp"
#include "sextant/sim/simulation.hpp"
#include "sextant/sim/unicycle_driver.hpp"
#include "sextant/sim/waypoint_file.hpp"
#include "sim_test_support.hpp"

using namespace sextant;
using namespace sextant::sim;

namespace {

grid_raycast::GridView view_of(const map_io::GridMap& m) {
  return {m.cells.data(), m.width, m.height, m.resolution, m.origin_x, m.origin_y, m.origin_yaw};
}

// Sample moments of the model's errors against the variances it promises.
TEST(SimOdometryNoise, MomentsMatchTheConfiguredModel) {
  OdometryNoise noise{0.05, 0.02, 0.03, 0.01};
  RandomStream rng(42, 1);
  for (const RtrMotion truth :
       {RtrMotion{0.1, 0.3, -0.05}, RtrMotion{0.0, 0.02, 0.004}, RtrMotion{0.0, 0.0, 0.5}}) {
    const Eigen::Vector3d var = rtr_variances(noise, truth);
    // Analytic variances (Thrun Table 5.6 with variance arguments).
    EXPECT_DOUBLE_EQ(var[0], 0.05 * truth.rot1 * truth.rot1 + 0.02 * truth.trans * truth.trans);
    EXPECT_DOUBLE_EQ(var[1], 0.03 * truth.trans * truth.trans +
                                 0.01 * (truth.rot1 * truth.rot1 + truth.rot2 * truth.rot2));
    EXPECT_DOUBLE_EQ(var[2], 0.05 * truth.rot2 * truth.rot2 + 0.02 * truth.trans * truth.trans);
    const int n = 100000;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
    double cross01 = 0;
    for (int i = 0; i < n; ++i) {
      const RtrMotion s = sample_noisy_motion(noise, truth, rng);
      const Eigen::Vector3d e(s.rot1 - truth.rot1, s.trans - truth.trans, s.rot2 - truth.rot2);
      sum += e;
      sq += e.cwiseProduct(e);
      cross01 += e[0] * e[1];
    }
    for (int k = 0; k < 3; ++k) {
      if (var[k] == 0.0) {
        EXPECT_EQ(sq[k], 0.0);
        continue;
      }
      const double mean = sum[k] / n, v = sq[k] / n - mean * mean;
      EXPECT_NEAR(mean, 0.0, 4.5 * std::sqrt(var[k] / n)) << k;
      EXPECT_NEAR(v / var[k], 1.0, 0.025)
          << k;  // 1 sigma of a variance estimate: sqrt(2/n) = 0.45 %
    }
    if (var[0] > 0 && var[1] > 0) {
      EXPECT_NEAR(cross01 / n / std::sqrt(var[0] * var[1]), 0.0, 0.02);
    }
  }
}

TEST(SimOdometryNoise, DecomposeAndComposeAreInverse) {
  RandomStream rng(3, 9);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d a(rng.uniform() * 10 - 5, rng.uniform() * 10 - 5, rng.uniform() * 6 - 3);
    const Eigen::Vector3d b =
        a + Eigen::Vector3d(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    const Eigen::Vector3d c = compose_motion(a, decompose_motion(a, b));
    EXPECT_NEAR(c.x(), b.x(), 1e-12);
    EXPECT_NEAR(c.y(), b.y(), 1e-12);
    EXPECT_NEAR(wrap_angle(c.z() - b.z()), 0.0, 1e-12);
  }
  const RtrMotion spin = decompose_motion({1, 2, 0.3}, {1, 2, 0.8});  // turning on the spot
  EXPECT_EQ(spin.rot1, 0.0);
  EXPECT_EQ(spin.trans, 0.0);
  EXPECT_NEAR(spin.rot2, 0.5, 1e-15);
  OdometryNoise bad;
  bad.alpha3 = -1;
  EXPECT_NE(bad.validate().find("alpha3"), std::string::npos);
}

// Lidar noise: residuals against an exact cast of the same beam.
TEST(SimLidar, RangeNoiseHasTheConfiguredSigma) {
  const map_io::GridMap map = builtin_floor_plan();
  const auto view = view_of(map);
  LidarConfig cfg;
  cfg.sigma = 0.05;
  LidarModel lidar(cfg, {}, 5);
  grid_raycast::GridRaycaster exact;
  std::vector<float> ranges(static_cast<std::size_t>(cfg.beams));
  double sum = 0, sq = 0;
  int n = 0;
  const Eigen::Vector3d poses[3] = {{4.5, 4.5, 0.0}, {10.5, 9.0, 1.0}, {25.5, 10.0, -2.0}};
  for (int rep = 0; rep < 300; ++rep) {
    const Eigen::Vector3d& p = poses[rep % 3];
    lidar.scan(view, p, ranges);
    for (int i = 0; i < cfg.beams; ++i) {
      const auto h = exact.cast(view, p.x(), p.y(),
                                p.z() + cfg.angle_min() + i * cfg.angle_increment(), cfg.range_max);
      if (!h.hit || h.range < 0.5 || h.range > cfg.range_max - 0.5)
        continue;  // away from the clamps
      const double e = ranges[static_cast<std::size_t>(i)] - h.range;
      sum += e;
      sq += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 50000);
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4.5 * 0.05 / std::sqrt(n) + 1e-6);  // + float rounding of ranges
  EXPECT_NEAR(sd / 0.05, 1.0, 0.02);
}

TEST(SimLidar, DropoutAndGarbageRatesMatchAndScanDoesNotAllocate) {
  const map_io::GridMap map = builtin_floor_plan();
  const auto view = view_of(map);
  LidarConfig cfg;
  cfg.sigma = 0.0;
  cfg.dropout_prob = 0.1;
  cfg.garbage_prob = 0.05;
  LidarModel lidar(cfg, {}, 11);
  grid_raycast::GridRaycaster exact;
  std::vector<float> ranges(static_cast<std::size_t>(cfg.beams));
  const Eigen::Vector3d p(15.0, 4.5, 0.2);
  std::vector<float> truth(ranges.size());
  int hits_in_truth = 0;
  for (int i = 0; i < cfg.beams; ++i) {
    const auto h = exact.cast(view, p.x(), p.y(),
                              p.z() + cfg.angle_min() + i * cfg.angle_increment(), cfg.range_max);
    truth[static_cast<std::size_t>(i)] = static_cast<float>(h.range);
    hits_in_truth += h.hit ? 1 : 0;
  }
  ASSERT_GT(hits_in_truth, cfg.beams / 2);
  const int scans = 500;
  long differ = 0, nonfinite = 0, negative = 0, huge = 0;
  sextant::AllocationScope scope;
  for (int s = 0; s < scans; ++s) {
    lidar.scan(view, p, ranges);
    for (std::size_t i = 0; i < ranges.size(); ++i) {
      const float r = ranges[i];
      if (!(r == truth[i])) ++differ;
      if (!std::isfinite(r)) ++nonfinite;
      if (r == -1.0f) ++negative;
      if (r == 1e9f) ++huge;
    }
  }
  EXPECT_EQ(scope.count(), 0u);
  const double n = static_cast<double>(scans) * cfg.beams;
  const LidarCounters& c = lidar.counters();
  EXPECT_EQ(c.beams, static_cast<std::uint64_t>(n));
  auto within = [n](double count, double p) {
    return std::abs(count / n - p) < 5.0 * std::sqrt(p * (1 - p) / n);
  };
  EXPECT_TRUE(within(static_cast<double>(c.garbage), 0.05)) << c.garbage;
  // Dropouts are drawn only for beams that are not garbage.
  EXPECT_TRUE(within(static_cast<double>(c.dropouts), 0.95 * 0.1)) << c.dropouts;
  // Garbage kinds: NaN, +inf, -1, 1e9, uniform - a fifth each.
  EXPECT_TRUE(within(static_cast<double>(nonfinite), 0.05 * 2 / 5)) << nonfinite;
  EXPECT_TRUE(within(static_cast<double>(negative), 0.05 / 5)) << negative;
  EXPECT_TRUE(within(static_cast<double>(huge), 0.05 / 5)) << huge;
  // Everything else is exact: a reading differs only by garbage or by a dropout on a beam that hit.
  const double expect_differ = 0.05 + 0.95 * 0.1 * hits_in_truth / cfg.beams;
  EXPECT_TRUE(within(static_cast<double>(differ), expect_differ)) << differ;
}

// The built-in loop is collision free with 0.3 m clearance and visits every waypoint.
TEST(SimDriver, BuiltinLoopKeepsClearOfWallsAndCloses) {
  const map_io::GridMap map = builtin_floor_plan();
  const auto view = view_of(map);
  const auto wp = builtin_waypoints();
  UnicycleDriver driver({}, wp);
  grid_raycast::GridRaycaster caster;
  std::vector<bool> visited(wp.size(), false);
  double t = 0;
  int checks = 0;
  while (driver.laps() < 1 && t < 2000) {
    driver.step(0.02);
    t += 0.02;
    const Eigen::Vector3d p = driver.pose();
    for (std::size_t i = 0; i < wp.size(); ++i)
      if ((wp[i] - p.head<2>()).norm() <= 0.1) visited[i] = true;
    if (static_cast<int>(t / 0.02) % 10 == 0) {
      for (int k = 0; k < 72; ++k)
        ASSERT_FALSE(caster.cast(view, p.x(), p.y(), k * M_PI / 36, 0.3).hit) << "t " << t;
      ++checks;
    }
  }
  EXPECT_EQ(driver.laps(), 1);
  EXPECT_GT(checks, 1000);
  for (std::size_t i = 0; i < wp.size(); ++i) EXPECT_TRUE(visited[i]) << "waypoint " << i;
  EXPECT_GT(driver.distance(), 100.0);
}

TEST(SimWaypoints, ParsesAndNamesBadLines) {
  std::vector<Eigen::Vector2d> w;
  ASSERT_EQ(parse_waypoints("# loop\n1 2\n\n3.5, -4 # comment\n", "w.txt", w), "");
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1], Eigen::Vector2d(3.5, -4));
  EXPECT_EQ(parse_waypoints("1 2\n3 x\n", "w.txt", w),
            "w.txt:2: expected 'x y' in metres, got '3 x'");
  EXPECT_EQ(parse_waypoints("1 2 3\n", "w.txt", w),
            "w.txt:1: expected 'x y' in metres, got '1 2 3'");
  EXPECT_EQ(parse_waypoints("1 2\n", "w.txt", w), "w.txt: needs at least 2 waypoints, found 1");
  EXPECT_EQ(read_waypoints("/nonexistent/w.txt", w), "/nonexistent/w.txt: no such file");
}

TEST(SimWaypoints, MutatedFilesNeverCrash) {
  RandomStream rng(8, 8);
  const std::string base = "# loop\n1.5 2.5\n3 -4\n10, 11.25\n";
  int rejected = 0;
  for (int k = 0; k < 3000; ++k) {
    std::string s = base;
    for (int f = 0; f < 3; ++f) s[rng.below(s.size())] = static_cast<char>(rng.below(256));
    std::vector<Eigen::Vector2d> w;
    const std::string err = parse_waypoints(s, "fuzz.txt", w);
    if (!err.empty()) {
      ++rejected;
      EXPECT_EQ(err.rfind("fuzz.txt", 0), 0u) << err;
    } else {
      EXPECT_GE(w.size(), 2u);
      for (const auto& p : w) EXPECT_TRUE(p.allFinite());
    }
  }
  EXPECT_GT(rejected, 500);
}

TEST(SimCli, ParsesOptionsAndNamesErrors) {
  SimCli cli;
  const char* ok[] = {"sextant-sim", "--out",   "x.lcmlog", "--seed=7",  "--fov-deg",
                      "270",         "--beams", "1081",     "--no-noise"};
  ASSERT_EQ(parse_sim_cli(9, ok, cli), "");
  EXPECT_EQ(cli.out, "x.lcmlog");
  EXPECT_EQ(cli.config.seed, 7u);
  EXPECT_NEAR(cli.config.lidar.fov, 1.5 * M_PI, 1e-12);
  EXPECT_EQ(cli.config.lidar.beams, 1081);
  EXPECT_EQ(cli.config.lidar.sigma, 0.0);
  EXPECT_EQ(cli.config.odom_noise.alpha1, 0.0);
  auto err = [](std::vector<const char*> args) {
    SimCli c;
    args.insert(args.begin(), "sextant-sim");
    return parse_sim_cli(static_cast<int>(args.size()), args.data(), c);
  };
  EXPECT_EQ(err({"--seed", "1"}), "option --out: required (the LCM log to write)");
  EXPECT_EQ(err({"--out", "a", "--bogus", "1"}), "unknown option --bogus (see --help)");
  EXPECT_EQ(err({"--out", "a", "--scan-rate", "fast"}),
            "option --scan-rate: expected a number, got 'fast'");
  EXPECT_EQ(err({"--out", "a", "--seed"}), "option --seed: missing value N");
  EXPECT_EQ(err({"--out", "a", "--quiet=1"}), "option --quiet: takes no value");
  EXPECT_EQ(err({"--out", "a", "--map", "m.yaml"}),
            "option --waypoints: required with --map (the built-in loop only fits the built-in "
            "floor plan)");
  EXPECT_NE(err({"--out", "a", "--scan-rate", "0"}).find("'scan_rate'"), std::string::npos);
  EXPECT_NE(err({"--out", "a", "--dropout-prob", "1.5"}).find("'dropout_prob'"), std::string::npos);
  EXPECT_NE(err({"--out", "a", "--laps", "0"}).find("nothing stops the run"), std::string::npos);
  EXPECT_EQ(err({"stray"}), "unexpected argument 'stray' (options start with --)");
  EXPECT_NE(sim_cli_help().find("--truth-tum FILE"), std::string::npos);
}

TEST(SimRun, RejectsAStartInsideAWall) {
  const map_io::GridMap map = builtin_floor_plan();
  sim_test::MemorySink sink;
  SimStats stats;
  const std::vector<Eigen::Vector2d> wp = {{0.0, 10.0}, {4.5, 10.0}};  // x = 0 is the outer wall
  const std::string e = run_simulation(SimConfig{}, map, wp, sink, stats);
  EXPECT_NE(e.find("inside an occupied cell"), std::string::npos) << e;
  EXPECT_TRUE(sink.events.empty());
}

}  // namespace
