// Trajectory metrics vs hand-computed values, TUM round trip, and the Radish reference
// matching on the real Intel logs (skipped when the data is absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/stamp_repair.hpp"
#include "sextant/occupancy_grid/grid_config.hpp"
#include "sextant/trajectory_eval/map_from_log.hpp"
#include "sextant/trajectory_eval/odometry_repair.hpp"
#include "sextant/trajectory_eval/radish_log.hpp"
#include "sextant/trajectory_eval/trajectory.hpp"
#include "sextant/trajectory_eval/trajectory_metrics.hpp"
#include "sextant/trajectory_eval/trajectory_png.hpp"

namespace te = sextant::trajectory_eval;

namespace {

std::string out_dir() {
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return SEXTANT_TEST_OUTPUT_DIR;
}

TEST(LocalizerTrajectoryMetrics, AteAndRpeHandComputed) {
  // Reference: straight line along x. Estimate: offset by (0, 0.1) and rotated by 0.1 rad at k = 2.
  const te::Trajectory ref{{0, 0, 0, 0}, {1, 1, 0, 0}, {2, 2, 0, 0}, {3, 3, 0, 0}};
  const te::Trajectory est{{0, 0, 0.1, 0}, {1, 1, 0.1, 0}, {2, 2, 0.1, 0.1}, {3, 3, 0.1, 0.1}};
  const te::TrajectoryErrors e = te::compare_trajectories(est, ref, 1);
  EXPECT_EQ(e.ate_translation.count, 4u);
  EXPECT_NEAR(e.ate_translation.rmse, 0.1, 1e-12);
  EXPECT_NEAR(e.ate_translation.max, 0.1, 1e-12);
  EXPECT_NEAR(e.ate_heading.rmse, std::sqrt(2 * 0.01 / 4), 1e-12);
  // RPE pairs: (0,1) exact; (1,2): est moves 1 m along x, turns 0.1 -> error heading 0.1, trans 0;
  // (2,3): est moves 1 m along x in the map but its frame is rotated 0.1: relative motion in
  // est frame (cos 0.1, -sin 0.1), vs ref (1, 0): error translation = 2 sin(0.05).
  ASSERT_EQ(e.rpe_translation.count, 3u);
  EXPECT_NEAR(e.rpe_heading.max, 0.1, 1e-12);
  EXPECT_NEAR(e.rpe_translation.max, 2 * std::sin(0.05), 1e-12);
  const te::ErrorStats s = te::error_stats({3, 1, 2, 4});
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4));
}

TEST(LocalizerTrajectoryMetrics, AssociatesByNearestTime) {
  const te::Trajectory ref{{1000, 0, 0, 0}, {2000, 1, 0, 0}, {9000, 2, 0, 0}};
  const te::Trajectory est{{2100, 5, 0, 0}, {990, 4, 0, 0}, {1600, 6, 0, 0}};
  te::Trajectory e, r;
  te::associate_by_time(est, ref, 200, e, r);
  ASSERT_EQ(e.size(), 2u);  // 9000 has nothing within 200 us
  EXPECT_EQ(e[0].x, 4);
  EXPECT_EQ(e[1].x, 5);
  EXPECT_EQ(r[1].utime, 2000);
}

TEST(LocalizerTum, RoundTripAndErrors) {
  const std::string path = out_dir() + "/traj.tum";
  const te::Trajectory t{
      {976052857337284, 1.5, -2.25, 3.0}, {976052857537284, 0, 0, -3.1}, {5, 1, 2, 0.5}};
  ASSERT_EQ(te::write_tum(path, t), "");
  te::Trajectory back;
  ASSERT_EQ(te::read_tum(path, back), "");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back[i].utime, t[i].utime);
    EXPECT_NEAR(back[i].x, t[i].x, 1e-6);
    EXPECT_NEAR(back[i].y, t[i].y, 1e-6);
    EXPECT_NEAR(std::remainder(back[i].theta - t[i].theta, 2 * M_PI), 0.0, 1e-8);
  }
  {
    std::ofstream bad(out_dir() + "/bad.tum");
    bad << "# header\n1.0 2 3 0 0 0 0 1\n1.0 2 three 0 0 0 0 1\n";
  }
  const std::string err = te::read_tum(out_dir() + "/bad.tum", back);
  EXPECT_NE(err.find("bad.tum:3"), std::string::npos) << err;
  EXPECT_NE(te::read_tum(out_dir() + "/does-not-exist.tum", back), "");
}

TEST(LocalizerRadishReference, IntelMatchesEveryCorrectedScan) {
  const std::string dir = SEXTANT_SHARED_DATA_DIR "/radish/";
  if (!std::filesystem::exists(dir + "intel.clf.bz2"))
    GTEST_SKIP() << "missing " << dir << "intel.clf.bz2";
  if (!std::filesystem::exists(dir + "intel-corrected.log.gz"))
    GTEST_SKIP() << "missing " << dir << "intel-corrected.log.gz";
  te::RadishRun run;
  ASSERT_EQ(te::load_radish_run(dir + "intel.clf.bz2", dir + "intel-corrected.log.gz", run), "");
  EXPECT_EQ(run.matched, 910u);  // MANIFEST.md: intel 910/910
  EXPECT_EQ(run.raw.front_scans.size(), 13631u);
  // Matched raw/corrected times agree up to the documented offset (raw ~ corrected + 976052857.337
  // s).
  std::size_t checked = 0;
  for (std::size_t i = 0; i < run.reference.size(); ++i) {
    if (!run.reference[i]) continue;
    ++checked;
    // Dense reference equals the sparse one where both exist.
    EXPECT_NEAR(run.dense_reference[i].x, run.reference[i]->x, 1e-9);
  }
  EXPECT_EQ(checked, 910u);
  // Stamp repair (stamp_repair.hpp): the signature is there and the ODOM records, interpolated
  // at the scan times, agree with the odometry the logger embedded in each FLASER line
  // (as logged, without the repair: 298 of 13,630 scans disagree by > 2 deg, p99 6.7 deg).
  EXPECT_TRUE(run.stamps.applied);
  EXPECT_EQ(run.stamps.below_100ms, 0u);
  EXPECT_GT(run.stamps.repaired, 3000u);
  EXPECT_LT(run.stamps.backwards_after, run.stamps.backwards_before / 2);
  {
    std::vector<std::pair<std::int64_t, sextant::datasets::Pose2>> odom;
    for (const auto& o : run.raw.odometry) odom.emplace_back(o.stamp.utime, o.pose);
    std::stable_sort(odom.begin(), odom.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::size_t compared = 0, over_2deg = 0;
    for (const auto& s : run.raw.front_scans) {
      const auto it = std::upper_bound(odom.begin(), odom.end(), s.stamp.utime,
                                       [](std::int64_t t, const auto& o) { return t < o.first; });
      if (it == odom.begin() || it == odom.end()) continue;
      const auto& a = *(it - 1);
      const auto& b = *it;
      const double u = b.first > a.first ? static_cast<double>(s.stamp.utime - a.first) /
                                               static_cast<double>(b.first - a.first)
                                         : 0.0;
      const double th =
          a.second.theta + u * std::remainder(b.second.theta - a.second.theta, 2 * M_PI);
      ++compared;
      if (std::abs(std::remainder(th - s.robot_pose.theta, 2 * M_PI)) > 2.0 * M_PI / 180.0)
        ++over_2deg;
    }
    EXPECT_GT(compared, 13000u);
    EXPECT_LT(over_2deg, 100u) << "of " << compared;
  }
  // Events are in time order.
  for (std::size_t k = 1; k < run.events.size(); ++k)
    ASSERT_LE(run.events[k - 1].utime, run.events[k].utime);
  // The map from the corrected scans: the reference poses lie on free cells (p < 0.5, the mapper's
  // threshold).
  sextant::map_io::GridMap map;
  ASSERT_EQ(te::build_map_from_scans(run.corrected.front_scans, {}, map), "");
  std::size_t on_free = 0;
  for (const auto& r : run.reference) {
    if (!r) continue;
    const int c = static_cast<int>(std::floor((r->x - map.origin_x) / map.resolution));
    const int row = static_cast<int>(std::floor((r->y - map.origin_y) / map.resolution));
    if (map.contains(c, row) && map.at(c, row) >= 0 && map.at(c, row) < 50) ++on_free;
  }
  EXPECT_GT(on_free, 900u);
  te::Trajectory ref;
  for (const auto& r : run.reference) {
    if (r) ref.push_back({0, r->x, r->y, r->theta});
  }
  EXPECT_EQ(te::write_trajectory_png(out_dir() + "/intel-reference.png", map, ref, {}), "");
  EXPECT_TRUE(std::filesystem::file_size(out_dir() + "/intel-reference.png") > 1000u);
}

// Fraction of the endpoints of `scans` (stamped in [t0, t1] s after the first one, at their own
// corrected laser poses) within `radius` of a cell the filter takes as an obstacle (>= 65).
double endpoints_explained(const std::vector<sextant::datasets::LaserScanRecord>& scans,
                           const sextant::map_io::GridMap& map, double t0, double t1,
                           double radius) {
  const std::int64_t start = scans.front().stamp.utime;
  const int r = static_cast<int>(std::ceil(radius / map.resolution));
  std::size_t total = 0, near = 0;
  for (const auto& s : scans) {
    const double t = 1e-6 * static_cast<double>(s.stamp.utime - start);
    if (t < t0 || t > t1) continue;
    for (std::size_t i = 0; i < s.ranges.size(); ++i) {
      if (!(s.ranges[i] > 0.0f) || s.ranges[i] >= s.max_range) continue;
      const double a =
          s.laser_pose.theta + s.angle_min + static_cast<double>(i) * s.angle_increment;
      const double x = s.laser_pose.x + s.ranges[i] * std::cos(a),
                   y = s.laser_pose.y + s.ranges[i] * std::sin(a);
      const int c = static_cast<int>(std::floor((x - map.origin_x) / map.resolution));
      const int row = static_cast<int>(std::floor((y - map.origin_y) / map.resolution));
      ++total;
      bool hit = false;
      for (int dr = -r; dr <= r && !hit; ++dr) {
        for (int dc = -r; dc <= r && !hit; ++dc) {
          const double dx = dc * map.resolution, dy = dr * map.resolution;
          hit = dx * dx + dy * dy <= radius * radius + 1e-12 && map.contains(c + dc, row + dr) &&
                map.at(c + dc, row + dr) >= 65;
        }
      }
      near += hit ? 1 : 0;
    }
  }
  return total == 0 ? 0.0 : static_cast<double>(near) / static_cast<double>(total);
}

// The FR-079 hall (246-268 s into the corrected log), where a map with no-return beams traced free
// loses the track. The map of those very scans must explain them; with no-return readings traced
// free for 30 m (the SICK also reports "no return" on glass and dark surfaces) the hall's furniture
// and walls were erased: 14.9 % of the endpoints within 0.1 m of an obstacle there, against 93.9 %
// with the default, which ignores no-return readings as the main job's mapper run does (miss
// probability 0.4). With the eval map's miss probability 0.46 each miss
// erases less: 61.1 % traced, 97.9 % ignored.
TEST(LocalizerMapFromLog, Fr079HallScansAreExplainedByTheirMap) {
  const std::string path = SEXTANT_SHARED_DATA_DIR "/radish/freiburg-079-corrected.log.gz";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  sextant::datasets::CarmenLog log;
  ASSERT_EQ(sextant::datasets::read_carmen_log(path, log), "");
  ASSERT_EQ(log.front_scans.size(), 4791u);
  sextant::map_io::GridMap map, map_30m;
  const te::MapBuildOptions defaults;
  EXPECT_EQ(defaults.no_return_free_range, 0.0);
  ASSERT_EQ(te::build_map_from_scans(log.front_scans, defaults, map), "");
  te::MapBuildOptions traced = defaults;
  traced.no_return_free_range = 30.0;
  ASSERT_EQ(te::build_map_from_scans(log.front_scans, traced, map_30m), "");
  const double explained = endpoints_explained(log.front_scans, map, 246.0, 268.0, 0.1);
  const double explained_30m = endpoints_explained(log.front_scans, map_30m, 246.0, 268.0, 0.1);
  std::printf(
      "fr079 hall 246-268 s: endpoints within 0.1 m of an obstacle: %.3f (no-return ignored), %.3f "
      "(traced 30 m)\n",
      explained, explained_30m);
  EXPECT_GT(explained, 0.9);
  EXPECT_LT(explained_30m, 0.75);
  // The whole log: most endpoints explained with the default.
  EXPECT_GT(endpoints_explained(log.front_scans, map, 0.0, 1e9, 0.1), 0.8);
}

// Why MapBuildOptions::prob_miss is 0.46, not the mapper's 0.4: every beam lowers the cells it
// passes, so with 0.4 cells where other beams of the same surface ended (range noise, other
// viewpoints) are erased and the surfaces in the map lie behind where the scans saw them:
// FR-079's reference scans fit the map best 2.3 cm ahead of their own poses (laser frame), and
// the filter tracks 3 cm ahead (core/particle_filter/README.md). Measured here on the
// reference scans themselves: the share of endpoints whose own cell is an obstacle.
TEST(LocalizerMapFromLog, Fr079MissProbabilityKeepsSurfacesWhereTheScansSawThem) {
  const std::string path = SEXTANT_SHARED_DATA_DIR "/radish/freiburg-079-corrected.log.gz";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  sextant::datasets::CarmenLog log;
  ASSERT_EQ(sextant::datasets::read_carmen_log(path, log), "");
  sextant::map_io::GridMap mapper_default_map, eval_map;
  te::MapBuildOptions o;
  EXPECT_EQ(o.prob_miss, 0.46);
  ASSERT_EQ(te::build_map_from_scans(log.front_scans, o, eval_map), "");
  o.prob_miss = sextant::occupancy_grid::GridConfig{}.prob_miss;
  EXPECT_EQ(o.prob_miss, 0.4);
  ASSERT_EQ(te::build_map_from_scans(log.front_scans, o, mapper_default_map), "");
  const double own_default =
      endpoints_explained(log.front_scans, mapper_default_map, 0.0, 1e9, 0.0);
  const double own_eval = endpoints_explained(log.front_scans, eval_map, 0.0, 1e9, 0.0);
  std::printf("fr079 endpoints in an obstacle cell: %.3f (prob_miss 0.4), %.3f (0.46)\n",
              own_default, own_eval);
  EXPECT_GT(own_eval, own_default + 0.05);
}

TEST(LocalizerMapFromLog, InvalidMissProbabilityIsRejected) {
  sextant::datasets::LaserScanRecord s;
  s.angle_min = -std::numbers::pi / 2.0;
  s.angle_increment = std::numbers::pi / 180.0;
  s.ranges.assign(180, 3.0f);
  sextant::map_io::GridMap map;
  te::MapBuildOptions o;
  for (const double p : {0.5, 0.0, 0.7}) {
    o.prob_miss = p;
    EXPECT_NE(te::build_map_from_scans({s}, o, map).find("prob_miss"), std::string::npos) << p;
  }
  o.prob_miss = 0.48;
  EXPECT_EQ(te::build_map_from_scans({s}, o, map), "");
}

// Stamps written the way intel.clf's logger wrote them: the microseconds without leading zeros,
// padded on the right ("137.069049" -> "137.690490"). The repair must give back the true times.
std::int64_t garble(std::int64_t t) {
  const std::int64_t sec = t / 1'000'000, u = t % 1'000'000;
  std::string digits = std::to_string(u);
  digits.resize(6, '0');
  return sec * 1'000'000 + std::stoll(digits);
}

TEST(LocalizerStampRepair, DroppedLeadingZerosAreRestored) {
  std::mt19937_64 rng(5);
  std::vector<std::int64_t> truth;
  std::int64_t t = 976'052'857'000'000;
  for (int k = 0; k < 5000; ++k) {
    // Two interleaved streams: 1-60 ms apart, occasionally a 1-3 s gap.
    t += 1000 + static_cast<std::int64_t>(rng() % 60'000) + (k % 700 == 0 ? 2'000'000 : 0);
    if (t % 1'000'000 == 0) ++t;  // a zero fraction cannot be told apart from "000000"
    truth.push_back(t);
  }
  std::vector<std::int64_t> logged(truth.size());
  std::size_t garbled = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    logged[k] = garble(truth[k]);
    garbled += logged[k] != truth[k] ? 1 : 0;
  }
  ASSERT_GT(garbled, 400u);  // ~10 % of the stamps have a fraction below 0.1 s
  const sextant::datasets::StampRepairStats st =
      sextant::datasets::repair_dropped_leading_zeros(logged);
  EXPECT_TRUE(st.applied);
  EXPECT_GT(st.backwards_before, 100u);
  std::size_t wrong = 0;
  std::int64_t worst = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    wrong += logged[k] != truth[k] ? 1 : 0;
    worst = std::max(worst, std::abs(logged[k] - truth[k]));
  }
  // Residual ambiguity: a shifted stamp that still fits between its neighbours is kept; its
  // error is then below the gap to the next certain stamp (here < ~0.15 s).
  EXPECT_LE(wrong, garbled / 10) << "of " << garbled << " garbled";
  EXPECT_LE(worst, 150'000);
  EXPECT_LE(st.backwards_after, st.backwards_before / 5);
}

TEST(LocalizerStampRepair, LogWithoutTheSignatureIsUnchanged) {
  std::mt19937_64 rng(6);
  std::vector<std::int64_t> t;
  std::int64_t now = 1'211'000'000;
  for (int k = 0; k < 3000; ++k)
    t.push_back(now += 10'000 + static_cast<std::int64_t>(rng() % 100'000));
  const std::vector<std::int64_t> before = t;
  const sextant::datasets::StampRepairStats st = sextant::datasets::repair_dropped_leading_zeros(t);
  EXPECT_FALSE(st.applied);
  EXPECT_GT(st.below_100ms, 0u);
  EXPECT_EQ(st.repaired, 0u);
  EXPECT_EQ(t, before);
  std::vector<std::int64_t> few(before.begin(), before.begin() + 10);  // too few stamps to judge
  for (auto& x : few) x = garble(x);
  const std::vector<std::int64_t> few_before = few;
  EXPECT_FALSE(sextant::datasets::repair_dropped_leading_zeros(few).applied);
  EXPECT_EQ(few, few_before);
}

TEST(LocalizerRadishReference, MissingFileIsAnErrorNamingIt) {
  te::RadishRun run;
  const std::string err = te::load_radish_run("/nonexistent/raw.clf", "/nonexistent/corr.log", run);
  EXPECT_NE(err.find("/nonexistent/raw.clf"), std::string::npos) << err;
}

// A robot drives 1 m forward along a gentle arc, then backs up 0.6 m; the logged poses were
// integrated with |tv| (as FR-079's are), so the reverse part goes forward. The repair must give
// back the signed integration, for ODOM and for FLASER poses between ODOM records.
TEST(LocalizerOdometryRepair, ReversingLoggedAsForwardIsMirrored) {
  namespace ds = sextant::datasets;
  const double dt = 0.1, w = 0.05;
  std::vector<double> tv;
  for (int k = 0; k < 20; ++k) tv.push_back(0.5);   // 1 m forward
  tv.push_back(0.0);                                // a stop (a reversal passes through tv = 0)
  for (int k = 0; k < 12; ++k) tv.push_back(-0.5);  // 0.6 m back
  ds::CarmenLog log;
  te::Pose2 truth{1.0, 2.0, 0.3}, logged = truth;
  std::vector<te::Pose2> truth_at;
  auto step = [&](te::Pose2 p, double v) {  // midpoint integration over dt
    const double h = p.theta + 0.5 * w * dt;
    return te::Pose2{p.x + v * dt * std::cos(h), p.y + v * dt * std::sin(h), p.theta + w * dt};
  };
  for (std::size_t k = 0; k <= tv.size(); ++k) {
    ds::OdometryRecord r;
    r.pose = {logged.x, logged.y, logged.theta};
    r.tv = k == 0 ? 0.0 : tv[k - 1];
    r.stamp.utime = 1'000'000 + static_cast<std::int64_t>(k) * 100'000;
    log.odometry.push_back(r);
    truth_at.push_back(truth);
    // A scan half-way to the next record, logged with the same |tv| integration.
    if (k < tv.size()) {
      ds::LaserScanRecord s;
      const te::Pose2 half_logged = step(logged, 0.5 * std::abs(tv[k]));
      s.robot_pose = {half_logged.x, half_logged.y, half_logged.theta};
      s.stamp.utime = r.stamp.utime + 50'000;
      log.front_scans.push_back(s);
      truth = step(truth, tv[k]);
      logged = step(logged, std::abs(tv[k]));
    }
  }
  const ds::CarmenLog before = log;
  const te::OdometryRepairStats st = te::repair_reverse_odometry(log);
  EXPECT_EQ(st.odom_mirrored, 12u);
  for (std::size_t k = 0; k < log.odometry.size(); ++k) {
    EXPECT_NEAR(log.odometry[k].pose.x, truth_at[k].x, 1e-9) << k;
    EXPECT_NEAR(log.odometry[k].pose.y, truth_at[k].y, 1e-9) << k;
    EXPECT_NEAR(log.odometry[k].pose.theta, truth_at[k].theta, 1e-9) << k;
  }
  // Scans: the half-step from the preceding record, in the signed direction.
  EXPECT_EQ(st.scans_mirrored, 12u);
  for (std::size_t k = 21; k < log.front_scans.size(); ++k) {
    const te::Pose2 expect = step(truth_at[k], 0.5 * tv[k]);
    EXPECT_NEAR(log.front_scans[k].robot_pose.x, expect.x, 1e-9) << k;
    EXPECT_NEAR(log.front_scans[k].robot_pose.y, expect.y, 1e-9) << k;
  }
  // Forward part untouched (bit-identical).
  for (std::size_t k = 0; k < 20; ++k) {
    EXPECT_EQ(log.front_scans[k].robot_pose.x, before.front_scans[k].robot_pose.x) << k;
    EXPECT_EQ(log.odometry[k].pose.y, before.odometry[k].pose.y) << k;
  }
}

TEST(LocalizerOdometryRepair, ConsistentLogIsLeftBitIdentical) {
  namespace ds = sextant::datasets;
  ds::CarmenLog log;
  for (int k = 0; k < 10; ++k) {
    ds::OdometryRecord r;
    r.pose = {0.1 * k, 0.01 * k * k, 0.02 * k};
    r.tv = k % 3 == 0 ? -0.2 : 0.3;  // reverse records whose increments do go backwards are fine
    if (r.tv < 0 && k > 0) r.pose.x = log.odometry.back().pose.x - 0.05;
    r.stamp.utime = k * 100'000;
    log.odometry.push_back(r);
  }
  // Record 3, 6, 9 go back in x; the others forward with tv > 0: nothing contradicts, except
  // where the mean tv of a pair is negative while the motion is forward. Make tv agree.
  for (std::size_t k = 1; k < log.odometry.size(); ++k) {
    const double dx = log.odometry[k].pose.x - log.odometry[k - 1].pose.x;
    log.odometry[k].tv = dx >= 0 ? 0.3 : -0.2;
    if (dx >= 0 && log.odometry[k - 1].tv < 0)
      log.odometry[k].tv = 0.5;  // pair mean stays positive
  }
  const ds::CarmenLog before = log;
  const te::OdometryRepairStats st = te::repair_reverse_odometry(log);
  EXPECT_EQ(st.odom_mirrored, 0u);
  for (std::size_t k = 0; k < log.odometry.size(); ++k) {
    EXPECT_EQ(log.odometry[k].pose.x, before.odometry[k].pose.x);
    EXPECT_EQ(log.odometry[k].pose.theta, before.odometry[k].pose.theta);
  }
}

}  // namespace
