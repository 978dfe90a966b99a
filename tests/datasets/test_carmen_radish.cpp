// CARMEN reader against the real Radish logs. Reference values were read by hand with
// `bzcat ../shared/data/radish/intel.clf.bz2 | grep ^FLASER | head -1` (and tail, ODOM, fr079,
// fr-clinic) and are written here as the independent reference.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/scan_matching.hpp"

namespace ds = sextant::datasets;

namespace {

std::string data(const std::string& rel) {
  return std::string(SEXTANT_SHARED_DATA_DIR) + "/" + rel;
}

#define REQUIRE_DATA(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << (path)

}  // namespace

TEST(DatasetsRadish, IntelCountsFirstAndLastValues) {
  const std::string path = data("radish/intel.clf.bz2");
  REQUIRE_DATA(path);
  ds::CarmenReader reader(path);
  ds::CarmenRecord rec;
  std::size_t flaser = 0, odom = 0, params = 0;
  ds::LaserScanRecord first_scan, last_scan;
  ds::OdometryRecord first_odom, odom_1000, last_odom;
  std::size_t first_scan_line = 0;
  while (reader.next(rec)) {
    switch (rec.type) {
      case ds::RecordType::kLaser:
        ASSERT_EQ(rec.laser.source, ds::LaserSource::kFront);
        ASSERT_EQ(rec.laser.ranges.size(), 180u);
        if (flaser == 0) {
          first_scan = rec.laser;
          first_scan_line = rec.line;
        }
        last_scan = rec.laser;
        ++flaser;
        break;
      case ds::RecordType::kOdometry:
        if (odom == 0) first_odom = rec.odometry;
        if (odom == 999) odom_1000 = rec.odometry;
        last_odom = rec.odometry;
        ++odom;
        break;
      case ds::RecordType::kParam:
        ++params;
        break;
    }
  }
  ASSERT_TRUE(reader.error().empty()) << reader.error().to_string();
  EXPECT_EQ(flaser, 13631u);
  EXPECT_EQ(odom, 26915u);
  EXPECT_EQ(params, 2u);
  EXPECT_EQ(reader.stats().comment_lines, 9u);
  EXPECT_EQ(reader.stats().skipped_lines, 0u);
  EXPECT_EQ(reader.stats().lines, 9u + 2u + 13631u + 26915u);

  // FLASER 180 1.07 1.07 1.08 ... 1.05 1.05 0.000000 0.000000 -0.002458 0.000000 0.000000 -0.002458
  //   976052857.337530 nohost 0.000246   (line 13 of the file)
  EXPECT_EQ(first_scan_line, 13u);
  EXPECT_EQ(first_scan.ranges[0], 1.07f);
  EXPECT_EQ(first_scan.ranges[1], 1.07f);
  EXPECT_EQ(first_scan.ranges[2], 1.08f);
  EXPECT_EQ(first_scan.ranges[178], 1.05f);
  EXPECT_EQ(first_scan.ranges[179], 1.05f);
  EXPECT_EQ(first_scan.laser_pose.theta, -0.002458);
  EXPECT_EQ(first_scan.robot_pose.theta, -0.002458);
  EXPECT_EQ(first_scan.stamp.utime, 976052857337530);
  EXPECT_EQ(first_scan.stamp.hostname, "nohost");
  EXPECT_DOUBLE_EQ(first_scan.stamp.logger_timestamp, 0.000246);
  EXPECT_DOUBLE_EQ(first_scan.angle_min, -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(first_scan.angle_increment, std::numbers::pi / 180);
  EXPECT_DOUBLE_EQ(first_scan.max_range, 81.8);

  // Last FLASER: 180 1.00 0.99 0.99 ... 1.12 1.12 -50.883999 -35.825001 2.538102 (x2)
  //   976055548.624744 nohost 2691.287460
  EXPECT_EQ(last_scan.ranges[0], 1.00f);
  EXPECT_EQ(last_scan.ranges[1], 0.99f);
  EXPECT_EQ(last_scan.ranges[179], 1.12f);
  EXPECT_EQ(last_scan.laser_pose.x, -50.883999);
  EXPECT_EQ(last_scan.laser_pose.y, -35.825001);
  EXPECT_EQ(last_scan.robot_pose.theta, 2.538102);
  EXPECT_EQ(last_scan.stamp.utime, 976055548624744);

  // ODOM 0.000000 0.000000 -0.002458 0 0 0 976052857.337284 nohost 0.000000
  EXPECT_EQ(first_odom.pose.theta, -0.002458);
  EXPECT_EQ(first_odom.stamp.utime, 976052857337284);
  // 1000th ODOM: 8.236000 -6.973000 -1.667896 0 0 0 976052957.297759 nohost 99.960475
  EXPECT_EQ(odom_1000.pose.x, 8.236);
  EXPECT_EQ(odom_1000.pose.y, -6.973);
  EXPECT_EQ(odom_1000.pose.theta, -1.667896);
  EXPECT_EQ(odom_1000.stamp.utime, 976052957297759);
  // Last ODOM (the last line): -50.883999 -35.825001 2.538102 0 0 0 976055548.625127 nohost
  // 2691.287843
  EXPECT_EQ(last_odom.pose.x, -50.883999);
  EXPECT_EQ(last_odom.stamp.utime, 976055548625127);
  EXPECT_DOUBLE_EQ(last_odom.stamp.logger_timestamp, 2691.287843);

  // PARAM robot_frontlaser_offset 0.0 nohost 0 (no ipc_timestamp in this log)
  ASSERT_TRUE(reader.param_number("robot_frontlaser_offset").has_value());
  EXPECT_EQ(*reader.param_number("robot_frontlaser_offset"), 0.0);
}

TEST(DatasetsRadish, Fr079ParamOffsetAndCounts) {
  const std::string path = data("radish/fr079.clf.bz2");
  REQUIRE_DATA(path);
  ds::CarmenLog log;
  ASSERT_EQ(ds::read_carmen_log(path, log), "");
  EXPECT_EQ(log.front_scans.size(), 4934u);
  EXPECT_EQ(log.odometry.size(), 8951u);
  ASSERT_TRUE(log.params.count("robot_frontlaser_offset"));
  EXPECT_EQ(log.params.at("robot_frontlaser_offset"), "-0.04");
  EXPECT_EQ(log.params.at("robot_front_laser_max"), "80.99");
  // 360 beams at 0.5 deg from -90 deg; first FLASER: "FLASER 360 1.67 ..." at ipc 1211.520329
  ASSERT_FALSE(log.front_scans.empty());
  EXPECT_EQ(log.front_scans[0].ranges.size(), 360u);
  EXPECT_EQ(log.front_scans[0].ranges[0], 1.67f);
  EXPECT_DOUBLE_EQ(log.front_scans[0].angle_increment, std::numbers::pi / 360);
  EXPECT_EQ(log.front_scans[0].stamp.utime, 1211520329);
}

TEST(DatasetsRadish, Fr079StreamingParamCount) {
  const std::string path = data("radish/fr079.clf.bz2");
  REQUIRE_DATA(path);
  ds::CarmenReader reader(path);
  ds::CarmenRecord rec;
  std::size_t params = 0;
  bool offset_stamped = false;
  while (reader.next(rec)) {
    if (rec.type != ds::RecordType::kParam) continue;
    ++params;
    if (rec.param.name == "robot_frontlaser_offset") {
      // PARAM robot_frontlaser_offset -0.04 1071078718.462495 merci 1071078718.462494
      offset_stamped = rec.param.has_stamp && rec.param.stamp.utime == 1071078718462495 &&
                       rec.param.stamp.hostname == "merci";
    }
  }
  ASSERT_TRUE(reader.error().empty()) << reader.error().to_string();
  EXPECT_EQ(params, 187u);
  EXPECT_TRUE(offset_stamped);
  EXPECT_EQ(reader.param_number("robot_frontlaser_offset").value_or(99.0), -0.04);
}

TEST(DatasetsRadish, FrClinicRobotLaser) {
  const std::string path = data("radish/fr-clinic_robotlaser.clf.bz2");
  REQUIRE_DATA(path);
  ds::CarmenLog log;
  ASSERT_EQ(ds::read_carmen_log(path, log), "");
  ASSERT_EQ(log.front_scans.size(), 6917u);
  EXPECT_TRUE(log.rear_scans.empty());
  std::size_t n180 = 0, n181 = 0;
  for (const auto& s : log.front_scans) {
    ASSERT_EQ(s.source, ds::LaserSource::kRobotLaser);
    EXPECT_TRUE(s.remissions.empty());
    if (s.ranges.size() == 180) ++n180;
    if (s.ranges.size() == 181) ++n181;
  }
  // Counted with awk on field 9 (num_readings): 5,169 x 180 beams, 1,748 x 181 beams.
  EXPECT_EQ(n180, 5169u);
  EXPECT_EQ(n181, 1748u);
  // First line: ROBOTLASER1 0 -1.570796 3.141593 0.017453 81.900000 0.010000 0 181 14.120 7.160 ...
  //   ... 15.880 0 0.220000 0 0 0 0 0 0 0 0 0 0 1232658478.161285 zoidberg2 -0.055208
  const auto& f = log.front_scans.front();
  EXPECT_EQ(f.ranges.size(), 181u);
  EXPECT_EQ(f.angle_min, -1.570796);
  EXPECT_EQ(f.fov, 3.141593);
  EXPECT_EQ(f.angle_increment, 0.017453);
  EXPECT_EQ(f.max_range, 81.9);
  EXPECT_EQ(f.accuracy, 0.01);
  EXPECT_EQ(f.ranges[0], 14.12f);
  EXPECT_EQ(f.ranges[1], 7.16f);
  EXPECT_EQ(f.ranges[180], 15.88f);
  EXPECT_EQ(f.laser_pose.x, 0.22);
  EXPECT_EQ(f.stamp.utime, 1232658478161285);
  EXPECT_EQ(f.stamp.hostname, "zoidberg2");
  // Last line: ... 180 8.450 ... 8.540 0 2.289982 -10.869829 0.207979 2.074723 -10.915255 0.207979
  //   0 0 0 0 0 1232663298.321285 zoidberg2 4820.104792
  const auto& l = log.front_scans.back();
  EXPECT_EQ(l.ranges.size(), 180u);
  EXPECT_EQ(l.angle_min, -1.566433);
  EXPECT_EQ(l.ranges[0], 8.45f);
  EXPECT_EQ(l.ranges[179], 8.54f);
  EXPECT_EQ(l.laser_pose.x, 2.289982);
  EXPECT_EQ(l.laser_pose.y, -10.869829);
  EXPECT_EQ(l.robot_pose.x, 2.074723);
  EXPECT_EQ(l.robot_pose.y, -10.915255);
  EXPECT_EQ(l.robot_pose.theta, 0.207979);
  EXPECT_EQ(l.stamp.utime, 1232663298321285);
}

TEST(DatasetsRadish, IntelCorrectedScansMatchRawByRanges) {
  const std::string raw_path = data("radish/intel.clf.bz2");
  const std::string corr_path = data("radish/intel-corrected.log.gz");
  REQUIRE_DATA(raw_path);
  REQUIRE_DATA(corr_path);
  ds::CarmenLog raw, corr;
  ASSERT_EQ(ds::read_carmen_log(raw_path, raw), "");
  ASSERT_EQ(ds::read_carmen_log(corr_path, corr), "");
  ASSERT_EQ(corr.front_scans.size(), 910u);
  EXPECT_EQ(corr.stats.unknown_lines, 910u);  // the NEFF lines
  std::size_t unmatched = 99;
  auto matches = ds::match_scans_by_ranges(raw.front_scans, corr.front_scans, &unmatched);
  EXPECT_EQ(unmatched, 0u);
  ASSERT_EQ(matches.size(), 910u);
  // MANIFEST: raw time = corrected time + 976052857.337 s within a few ms.
  std::size_t within = 0;
  for (const auto& m : matches) {
    double dt = raw.front_scans[m.raw_index].stamp.ipc_timestamp -
                corr.front_scans[m.corrected_index].stamp.ipc_timestamp - 976052857.337;
    if (std::abs(dt) < 0.05) ++within;
  }
  EXPECT_GE(within, 900u);
}
