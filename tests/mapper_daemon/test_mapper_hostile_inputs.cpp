// The mapper in lockstep on a drive through the room of room_log.hpp with hostile inputs.
// Time faults: a clock step back of 3 h, one pose stamped 3 h ahead, one pose and one scan
// stamped INT64_MAX. With the runtime's time guard every later scan is still inserted; with it
// off (--time_jump_window 0, the behaviour without the guard) the step and the future pose
// block the rest of the run, which shows each case exercises the guard.
// Content faults: a scan sent twice, a scan with angle_increment 0, a scan and a pose with a
// heading of 1e10 rad: each is rejected and counted, the rest of the drive is inserted.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <numbers>
#include <sextant/daemon_status_t.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <string>
#include <vector>

#include "../common/child_process.hpp"
#include "room_log.hpp"

namespace {

constexpr int kScans = 150;
constexpr std::int64_t kHours3 = 3LL * 3600 * 1'000'000;
constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();

std::string out_path(const std::string& name) {
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
}

struct Faults {
  std::function<std::int64_t(int)> offset = [](int) { return std::int64_t{0}; };  // all stamps
  int extra_pose_at = -1;  // after scan k, one more pose stamped `extra_pose_utime`
  std::int64_t extra_pose_utime = 0;
  int scan_stamp_at = -1;  // scan k stamped `scan_stamp` instead
  std::int64_t scan_stamp = 0;
  int duplicate_scan_at = -1;  // scan k sent twice
  int zero_increment_at = -1;  // scan k with angle_increment 0
  int scan_heading_at = -1;    // scan k with angle_min 1e10
  int pose_heading_at = -1;    // pose k with theta 1e10
};

// Scan k then its pose, 5 Hz, as room_log.hpp's make_log (without its bad poses).
void make_faulty_log(const std::string& path, const Faults& f) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  ASSERT_NE(log, nullptr);
  for (int k = 0; k < kScans; ++k) {
    const double x = 3.0 + 2.0 * std::cos(0.1 * k), y = 2.0 + 1.2 * std::sin(0.1 * k);
    const double th = 0.1 * k + 1.6;
    const std::int64_t t = 1'000'000 + k * 200'000 + f.offset(k);
    sextant::laser_scan_t s{};
    s.utime = k == f.scan_stamp_at ? f.scan_stamp : t;
    s.frame = "laser_front";
    s.angle_min = static_cast<float>(-std::numbers::pi / 2);
    s.angle_increment = static_cast<float>(std::numbers::pi / 180);
    if (k == f.zero_increment_at) s.angle_increment = 0.0f;
    s.range_max = 81.8f;
    s.nranges = 180;
    for (int i = 0; i < 180; ++i)
      s.ranges.push_back(static_cast<float>(
          mapper_test::room_cast(x, y, th + s.angle_min + i * s.angle_increment)));
    if (k == f.scan_heading_at) s.angle_min = 1e10f;
    mapper_test::write(log, "LIDAR_FRONT", s, t);  // received at t, whatever its stamp says
    if (k == f.duplicate_scan_at) mapper_test::write(log, "LIDAR_FRONT", s);
    sextant::pose2d_t p{};
    p.utime = t;
    p.frame = "map";
    p.child_frame = "laser_front";
    p.x = x;
    p.y = y;
    p.theta = k == f.pose_heading_at ? 1e10 : th;
    mapper_test::write(log, "POSE_RECORDED", p);
    if (k == f.extra_pose_at) {
      p.utime = f.extra_pose_utime;
      mapper_test::write(log, "POSE_RECORDED", p, t);
    }
  }
  lcm_eventlog_destroy(log);
}

// Runs the mapper on `log`; returns the detail text of its final status ("" on failure).
std::string final_detail(const std::string& log, const std::string& tag,
                         const std::string& window = "30") {
  const std::string out = out_path(tag + "_out.lcmlog");
  const auto r = sextant::testing::run_child_process(
      {SEXTANT_MAPPER_EXE, "--replay_in", log, "--replay_out", out, "--origin_x", "-2",
       "--origin_y", "-2", "--width", "200", "--height", "160", "--time_jump_window", window},
      out_path(tag + ".stderr"));
  EXPECT_TRUE(r.exited && r.code == 0) << tag << "\n" << r.err;
  sextant::daemon_status_t last;
  bool found = false;
  lcm_eventlog_t* in = lcm_eventlog_create(out.c_str(), "r");
  if (in == nullptr) return "";
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(in)) {
    if (std::string(ev->channel) == "SEXTANT_STATUS")
      found = last.decode(ev->data, 0, ev->datalen) == ev->datalen;
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(in);
  return found ? last.detail : "";
}

// `key=` of a status detail (-1 when absent).
long counter(const std::string& detail, const std::string& key) {
  const std::string padded = " " + detail;
  const auto at = padded.find(" " + key + "=");
  if (at == std::string::npos) return -1;
  return std::stol(padded.substr(at + key.size() + 2));
}

long inserted(const std::string& log, const std::string& tag, const std::string& window) {
  return counter(final_detail(log, tag, window), "inserted");
}

TEST(MapperTimeJumps, LaterScansAreInsertedAfterEachFault) {
  const std::string clean = out_path("clean.lcmlog");
  make_faulty_log(clean, {});
  const long all = inserted(clean, "clean", "30");
  ASSERT_GE(all, kScans - 1);  // every scan (the last may wait for a pose that never comes)

  struct Case {
    const char* name;
    Faults f;
    long guarded_at_least;   // inserted with the guard
    long unguarded_at_most;  // inserted with --time_jump_window 0 (-1: not run)
  };
  Faults step;
  step.offset = [](int k) { return k >= 75 ? -kHours3 : std::int64_t{0}; };
  Faults future_pose;
  future_pose.extra_pose_at = 40;
  future_pose.extra_pose_utime = 1'000'000 + 40 * 200'000 + kHours3;
  Faults max_pose;
  max_pose.extra_pose_at = 40;
  max_pose.extra_pose_utime = kMax;
  Faults max_scan;
  max_scan.scan_stamp_at = 40;
  max_scan.scan_stamp = kMax;
  const Case cases[] = {
      // The scan and the pose held at the step are released; the pending scan waiting for a
      // pose of the old time base may be lost.
      {"step_back_3h", step, all - 2, 80},
      {"pose_3h_ahead", future_pose, all, 45},
      {"pose_int64_max", max_pose, all, -1},  // unguarded, its stamp overflows pose arithmetic
      {"scan_int64_max", max_scan, all - 1, -1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string log = out_path(std::string(c.name) + ".lcmlog");
    make_faulty_log(log, c.f);
    EXPECT_GE(inserted(log, c.name, "30"), c.guarded_at_least);
    if (c.unguarded_at_most >= 0) {
      const long off = inserted(log, std::string(c.name) + "_off", "0");
      EXPECT_GE(off, 0);
      EXPECT_LE(off, c.unguarded_at_most);
    }
  }
}

TEST(MapperHostileInputs, RepeatedScansAndImpossibleGeometryAreRejectedAndCounted) {
  const std::string clean = out_path("clean_content.lcmlog");
  make_faulty_log(clean, {});
  const std::string base = final_detail(clean, "clean_content");
  const long all = counter(base, "inserted");
  ASSERT_GE(all, kScans - 1);
  EXPECT_EQ(counter(base, "duplicate_scans"), -1);  // not listed while zero
  EXPECT_EQ(counter(base, "bad_scan"), 0);

  Faults dup;
  dup.duplicate_scan_at = 40;
  make_faulty_log(out_path("dup.lcmlog"), dup);
  const std::string dd = final_detail(out_path("dup.lcmlog"), "dup");
  EXPECT_EQ(counter(dd, "scans"), kScans + 1);
  EXPECT_EQ(counter(dd, "inserted"), all);  // not inserted twice
  EXPECT_EQ(counter(dd, "duplicate_scans"), 1);

  Faults zero;
  zero.zero_increment_at = 40;
  make_faulty_log(out_path("zero_inc.lcmlog"), zero);
  const std::string dz = final_detail(out_path("zero_inc.lcmlog"), "zero_inc");
  EXPECT_EQ(counter(dz, "inserted"), all - 1);
  EXPECT_EQ(counter(dz, "bad_scan"), 1);

  Faults scan_heading;
  scan_heading.scan_heading_at = 40;
  make_faulty_log(out_path("scan_heading.lcmlog"), scan_heading);
  const std::string ds = final_detail(out_path("scan_heading.lcmlog"), "scan_heading");
  EXPECT_EQ(counter(ds, "inserted"), all - 1);
  EXPECT_EQ(counter(ds, "bad_scan"), 1);

  Faults pose_heading;
  pose_heading.pose_heading_at = 40;
  make_faulty_log(out_path("pose_heading.lcmlog"), pose_heading);
  const std::string dp = final_detail(out_path("pose_heading.lcmlog"), "pose_heading");
  EXPECT_EQ(counter(dp, "bad_pose"), 1);
  // Scan 40 takes the pose interpolated between poses 39 and 41 (0.4 s apart, within twice
  // max_pose_gap), so every scan is still inserted.
  EXPECT_EQ(counter(dp, "inserted"), all);
}

}  // namespace
