// Converter output read back with lcm::LogFile equals the independently parsed input.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <numbers>
#include <sextant/image_t.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sextant/datasets/carmen_reader.hpp"
#include "sextant/datasets/image_folder.hpp"
#include "sextant/datasets/stamp_repair.hpp"
#include "sextant/logplayer/player.hpp"

namespace ds = sextant::datasets;
namespace lp = sextant::logplayer;
namespace fs = std::filesystem;

namespace {

std::string data(const std::string& rel) {
  return std::string(SEXTANT_SHARED_DATA_DIR) + "/" + rel;
}
std::string out_path(const std::string& name) {
  fs::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
}

struct LoggedEvent {
  std::int64_t timestamp;
  std::string channel;
  std::vector<std::uint8_t> data;
};

std::vector<LoggedEvent> read_log(const std::string& path) {
  std::vector<LoggedEvent> v;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  for (const lcm::LogEvent* e = log.readNextEvent(); e != nullptr; e = log.readNextEvent()) {
    const auto* p = static_cast<const std::uint8_t*>(e->data);
    v.push_back({e->timestamp, e->channel, std::vector<std::uint8_t>(p, p + e->datalen)});
  }
  return v;
}

int convert(const std::vector<std::string>& args, std::string* messages = nullptr) {
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  lp::PlayerOptions o;
  std::string err = lp::parse_player_options(static_cast<int>(argv.size()), argv.data(), true, o);
  EXPECT_EQ(err, "");
  std::atomic<bool> stop{false};
  std::ostringstream log;
  int rc = lp::run_player(o, stop, log);
  if (messages) *messages = log.str();
  return rc;
}

template <typename Msg>
Msg decode(const LoggedEvent& e) {
  Msg m;
  EXPECT_EQ(m.decode(e.data.data(), 0, static_cast<int>(e.data.size())),
            static_cast<int>(e.data.size()));
  return m;
}

}  // namespace

TEST(LogplayerConvert, IntelFirst60sEqualsParsedInput) {
  const std::string in = data("radish/intel.clf.bz2");
  if (!fs::exists(in)) GTEST_SKIP() << "missing " << in;
  const std::string out = out_path("intel60.lcmlog");
  ASSERT_EQ(convert({"--end", "60", "--stamp-repair", "off", in, out}), 0);
  std::vector<LoggedEvent> events = read_log(out);

  // Independent expectation: parse the log, keep records of the first 60 s, stable-sort by utime.
  struct Expected {
    std::int64_t utime;
    ds::CarmenRecord rec;
  };
  std::vector<Expected> expected;
  ds::CarmenReader reader(in);
  ds::CarmenRecord rec;
  std::int64_t first = INT64_MAX;
  std::vector<Expected> all;
  while (reader.next(rec)) {
    if (rec.type == ds::RecordType::kParam) continue;
    std::int64_t u =
        rec.type == ds::RecordType::kLaser ? rec.laser.stamp.utime : rec.odometry.stamp.utime;
    all.push_back({u, rec});
    if (all.size() > 4000) break;  // far past 60 s (about 15 messages/s)
  }
  ASSERT_TRUE(reader.error().empty());
  std::stable_sort(all.begin(), all.end(),
                   [](const Expected& a, const Expected& b) { return a.utime < b.utime; });
  first = all.front().utime;
  for (auto& e : all) {
    if (e.utime - first <= 60'000'000) expected.push_back(e);
  }

  // Each FLASER gives a scan then its pose; ODOM gives one odometry message.
  std::size_t k = 0, scans = 0, odoms = 0;
  for (const auto& ex : expected) {
    ASSERT_LT(k, events.size());
    if (ex.rec.type == ds::RecordType::kLaser) {
      const auto& s = ex.rec.laser;
      ASSERT_EQ(events[k].channel, "LIDAR_FRONT");
      EXPECT_EQ(events[k].timestamp, s.stamp.utime);
      auto scan = decode<sextant::laser_scan_t>(events[k]);
      EXPECT_EQ(scan.utime, s.stamp.utime);
      EXPECT_EQ(scan.frame, "laser_front");
      EXPECT_EQ(scan.nranges, 180);
      EXPECT_EQ(scan.ranges, s.ranges);
      EXPECT_FLOAT_EQ(scan.angle_min, static_cast<float>(-std::numbers::pi / 2));
      EXPECT_FLOAT_EQ(scan.angle_increment, static_cast<float>(std::numbers::pi / 180));
      EXPECT_FLOAT_EQ(scan.range_max, 81.8f);
      EXPECT_EQ(scan.nintensities, 0);
      ++k;
      ASSERT_EQ(events[k].channel, "POSE_RECORDED");
      auto pose = decode<sextant::pose2d_t>(events[k]);
      EXPECT_EQ(pose.utime, s.stamp.utime);
      EXPECT_EQ(pose.frame, "odom");
      EXPECT_EQ(pose.child_frame, "laser_front");
      EXPECT_EQ(pose.x, s.laser_pose.x);
      EXPECT_EQ(pose.y, s.laser_pose.y);
      EXPECT_EQ(pose.theta, s.laser_pose.theta);
      ++scans;
    } else {
      const auto& o = ex.rec.odometry;
      ASSERT_EQ(events[k].channel, "ODOMETRY");
      auto odo = decode<sextant::odometry2d_t>(events[k]);
      EXPECT_EQ(odo.utime, o.stamp.utime);
      EXPECT_EQ(odo.x, o.pose.x);
      EXPECT_EQ(odo.y, o.pose.y);
      EXPECT_EQ(odo.theta, o.pose.theta);
      EXPECT_EQ(odo.v, o.tv);
      EXPECT_EQ(odo.omega, o.rv);
      EXPECT_EQ(odo.frame, "odom");
      EXPECT_EQ(odo.child_frame, "base_link");
      ++odoms;
    }
    ++k;
  }
  EXPECT_EQ(k, events.size());
  EXPECT_GT(scans, 100u);
  EXPECT_GT(odoms, 100u);
  // Time order: the converter sorts the interleaved CARMEN processes.
  EXPECT_TRUE(std::is_sorted(
      events.begin(), events.end(),
      [](const LoggedEvent& a, const LoggedEvent& b) { return a.timestamp < b.timestamp; }));
}

TEST(LogplayerConvert, LcmLogInputRoundTripsAndSelectsChannels) {
  const std::string in = data("radish/intel.clf.bz2");
  if (!fs::exists(in)) GTEST_SKIP() << "missing " << in;
  const std::string a = out_path("rt_a.lcmlog"), b = out_path("rt_b.lcmlog"),
                    c = out_path("rt_c.lcmlog");
  ASSERT_EQ(convert({"--end", "10", in, a}), 0);
  ASSERT_EQ(convert({a, b}), 0);  // LCM log -> LCM log: identical events
  auto ea = read_log(a), eb = read_log(b);
  ASSERT_EQ(ea.size(), eb.size());
  for (std::size_t i = 0; i < ea.size(); ++i) {
    EXPECT_EQ(ea[i].timestamp, eb[i].timestamp);
    EXPECT_EQ(ea[i].channel, eb[i].channel);
    EXPECT_EQ(ea[i].data, eb[i].data);
  }
  ASSERT_EQ(convert({"--channels", "ODOMETRY,LIDAR_FRONT", "--rename", "LIDAR_FRONT=SCAN",
                     "--start", "2", a, c}),
            0);
  auto ec = read_log(c);
  std::size_t expect_odom = 0, expect_scan = 0;
  for (const auto& e : ea) {
    if (e.timestamp - ea.front().timestamp < 2'000'000) continue;
    expect_odom += e.channel == "ODOMETRY";
    expect_scan += e.channel == "LIDAR_FRONT";
  }
  std::map<std::string, std::size_t> got;
  for (const auto& e : ec) ++got[e.channel];
  EXPECT_EQ(got.size(), 2u);
  EXPECT_EQ(got["ODOMETRY"], expect_odom);
  EXPECT_EQ(got["SCAN"], expect_scan);
  EXPECT_GT(expect_scan, 0u);
}

TEST(LogplayerConvert, ImageFolderPassesPngBytesThrough) {
  const std::string dir = data("course/w2/testing");
  if (!fs::exists(dir)) GTEST_SKIP() << "missing " << dir;
  const std::string out = out_path("images.lcmlog"), raw = out_path("images_raw.lcmlog");
  ASSERT_EQ(convert({dir, out}), 0);
  ds::ImageFolder folder;
  ASSERT_EQ(ds::read_image_folder(dir, folder), "");
  auto ev = read_log(out);
  ASSERT_EQ(ev.size(), folder.frames.size());
  for (std::size_t i = 0; i < ev.size(); ++i) {
    ASSERT_EQ(ev[i].channel, "CAMERA");
    auto img = decode<sextant::image_t>(ev[i]);
    std::ifstream f(folder.frames[i].path, std::ios::binary);
    std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(f), {}};
    EXPECT_EQ(img.data, bytes);
    EXPECT_EQ(img.utime, folder.frames[i].utime);
    EXPECT_EQ(img.encoding, sextant::image_t::ENCODING_PNG);
    EXPECT_EQ(img.width, 160);
    EXPECT_EQ(img.height, 120);
  }
  ASSERT_EQ(convert({"--image-raw", "--end", "0.05", dir, raw}), 0);
  auto evr = read_log(raw);
  ASSERT_FALSE(evr.empty());
  auto img = decode<sextant::image_t>(evr[0]);
  EXPECT_EQ(img.encoding, sextant::image_t::ENCODING_RGB8);
  EXPECT_EQ(img.row_stride, 160 * 3);
  EXPECT_EQ(img.size, 160 * 120 * 3);
}

TEST(LogplayerConvert, BadInputFailsNamingFileAndLineAndRemovesOutput) {
  const std::string bad = out_path("bad.clf");
  std::ofstream(bad) << "ODOM 1 2 3 4 5 6 10.0 h 0\nODOM 1 2 nan 4 5 6 11.0 h 0\n";
  const std::string out = out_path("bad.lcmlog");
  std::string msg;
  EXPECT_EQ(convert({bad, out}, &msg), 1);
  EXPECT_NE(msg.find(bad + ":2: field 4 (pose): non-finite value 'nan'"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(out));
  // Lenient: the bad line is skipped and counted.
  EXPECT_EQ(convert({"--lenient", bad, out}, &msg), 0);
  EXPECT_EQ(read_log(out).size(), 1u);
  EXPECT_NE(msg.find("skipped lines 1"), std::string::npos) << msg;
  // A truncated LCM log.
  const std::string good = out_path("good.lcmlog"), cut = out_path("cut.lcmlog");
  std::ofstream(out_path("good.clf")) << "ODOM 1 2 3 4 5 6 10.0 h 0\nODOM 1 2 3 4 5 6 11.0 h 0\n";
  ASSERT_EQ(convert({out_path("good.clf"), good}), 0);
  std::ifstream g(good, std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(g), {}};
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 7);
  EXPECT_EQ(convert({cut, out}, &msg), 1);
  // Two events of the same size: the second starts half-way.
  EXPECT_NE(
      msg.find(cut + ": truncated or corrupt event at byte " + std::to_string(bytes.size() / 2)),
      std::string::npos)
      << msg;
  // Missing input.
  EXPECT_EQ(convert({out_path("missing.clf"), out}, &msg), 1);
  EXPECT_NE(msg.find("missing.clf: cannot open"), std::string::npos) << msg;
}

TEST(LogplayerConvert, ConversionIsByteIdenticalRunToRun) {
  const std::string in = data("radish/intel.clf.bz2");
  if (!fs::exists(in)) GTEST_SKIP() << "missing " << in;
  const std::string a = out_path("det_a.lcmlog"), b = out_path("det_b.lcmlog");
  ASSERT_EQ(convert({"--end", "15", in, a}), 0);
  ASSERT_EQ(convert({"--end", "15", in, b}), 0);
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  std::string ba{std::istreambuf_iterator<char>(fa), {}},
      bb{std::istreambuf_iterator<char>(fb), {}};
  EXPECT_GT(ba.size(), 10000u);
  EXPECT_TRUE(ba == bb);
}

// --loop replays again and again until stopped; the stop flag (set by SIGINT in the tool) ends it
// with status 0. Publishes into LCM's in-process memq:// provider.
TEST(LogplayerReplay, LoopRunsUntilStopped) {
  const std::string clf = out_path("loop.clf");
  std::ofstream(clf) << "ODOM 1 2 3 4 5 6 10.0 h 0\nODOM 1 2 3 4 5 6 10.001 h 0\n";
  std::vector<const char*> argv = {"--speed",   "0",       "--loop",   "--no-keyboard",
                                   "--lcm-url", "memq://", clf.c_str()};
  lp::PlayerOptions o;
  ASSERT_EQ(lp::parse_player_options(static_cast<int>(argv.size()), argv.data(), false, o), "");
  std::atomic<bool> stop{false};
  std::ostringstream log;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop = true;
  });
  int rc = lp::run_player(o, stop, log);
  stopper.join();
  EXPECT_EQ(rc, 0);
  const std::string s = log.str();
  auto at = s.find("published ");
  ASSERT_NE(at, std::string::npos) << s;
  std::size_t n = std::stoul(s.substr(at + 10));
  EXPECT_GT(n, 2u) << s;  // more than one pass over the two-message log
}

TEST(LogplayerConvert, ScanOdometryForLogsWithoutOdom) {
  const std::string in = data("radish/mit-csail.clf.bz2");
  if (!fs::exists(in)) GTEST_SKIP() << "missing " << in;
  const std::string out = out_path("csail.lcmlog");
  ASSERT_EQ(convert({"--scan-odometry", "--no-pose", in, out}), 0);
  ds::CarmenLog log;
  ASSERT_EQ(ds::read_carmen_log(in, log), "");
  ASSERT_EQ(log.front_scans.size(), 1988u);  // MANIFEST: 1,988 FLASER, odometry only inside FLASER
  ASSERT_TRUE(log.odometry.empty());
  std::vector<sextant::odometry2d_t> odo;
  std::size_t scans = 0;
  for (const auto& e : read_log(out)) {
    if (e.channel == "ODOMETRY") odo.push_back(decode<sextant::odometry2d_t>(e));
    scans += e.channel == "LIDAR_FRONT";
    EXPECT_NE(e.channel, "POSE_RECORDED");
  }
  ASSERT_EQ(odo.size(), 1988u);
  EXPECT_EQ(scans, 1988u);
  // Same multiset of (utime, robot pose): compare after sorting both by utime (stable).
  auto scans_sorted = log.front_scans;
  std::stable_sort(scans_sorted.begin(), scans_sorted.end(),
                   [](const auto& a, const auto& b) { return a.stamp.utime < b.stamp.utime; });
  for (std::size_t i = 0; i < odo.size(); ++i) {
    EXPECT_EQ(odo[i].utime, scans_sorted[i].stamp.utime);
    EXPECT_EQ(odo[i].x, scans_sorted[i].robot_pose.x);
    EXPECT_EQ(odo[i].y, scans_sorted[i].robot_pose.y);
    EXPECT_EQ(odo[i].theta, scans_sorted[i].robot_pose.theta);
  }
}

// --odometry-source laser: ODOMETRY is the robot pose of each front scan line, at the scan time,
// just before the scan; no ODOM record goes out. both: the two streams together.
TEST(LogplayerConvert, OdometrySourceLaserPublishesScanOdometryBeforeEachScan) {
  const std::string in = data("radish/intel.clf.bz2");
  if (!fs::exists(in)) GTEST_SKIP() << "missing " << in;
  const std::string out = out_path("intel30_laser_odometry.lcmlog");
  ASSERT_EQ(
      convert({"--end", "30", "--stamp-repair", "off", "--odometry-source", "laser", in, out}), 0);
  const std::vector<LoggedEvent> events = read_log(out);

  // Independent expectation: the FLASER lines of the first 30 s (stable-sorted by utime).
  ds::CarmenReader reader(in);
  ds::CarmenRecord rec;
  std::vector<ds::LaserScanRecord> scans;
  std::size_t odom_records = 0;
  std::int64_t first = INT64_MAX;
  std::size_t records = 0;
  while (reader.next(rec) && ++records < 3000) {
    if (rec.type == ds::RecordType::kLaser) {
      scans.push_back(rec.laser);
      first = std::min(first, rec.laser.stamp.utime);
    } else if (rec.type == ds::RecordType::kOdometry) {
      first = std::min(first, rec.odometry.stamp.utime);
      ++odom_records;
    }
  }
  ASSERT_TRUE(reader.error().empty());
  ASSERT_GT(odom_records, 0u);  // the log has ODOM records: none of them may appear
  std::stable_sort(scans.begin(), scans.end(),
                   [](const auto& a, const auto& b) { return a.stamp.utime < b.stamp.utime; });
  std::vector<ds::LaserScanRecord> expected;
  for (const auto& s : scans)
    if (s.stamp.utime - first <= 30'000'000) expected.push_back(s);
  ASSERT_GT(expected.size(), 50u);

  std::size_t k = 0, n_odo = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (events[i].channel == "ODOMETRY") {
      ++n_odo;
      ASSERT_LT(k, expected.size());
      ASSERT_LT(i + 1, events.size());
      ASSERT_EQ(events[i + 1].channel, "LIDAR_FRONT")
          << "odometry " << i << " is not followed by its scan";
      const auto odo = decode<sextant::odometry2d_t>(events[i]);
      const auto scan = decode<sextant::laser_scan_t>(events[i + 1]);
      const auto& s = expected[k++];
      EXPECT_EQ(odo.utime, s.stamp.utime);
      EXPECT_EQ(scan.utime, s.stamp.utime);
      EXPECT_EQ(events[i].timestamp, s.stamp.utime);
      EXPECT_EQ(scan.ranges, s.ranges);
      EXPECT_EQ(odo.x, s.robot_pose.x);
      EXPECT_EQ(odo.y, s.robot_pose.y);
      EXPECT_EQ(odo.theta, s.robot_pose.theta);
      EXPECT_EQ(odo.frame, "odom");
      EXPECT_EQ(odo.child_frame, "base_link");
    }
  }
  EXPECT_EQ(n_odo, expected.size());
  EXPECT_EQ(k, expected.size());
  EXPECT_EQ(std::count_if(events.begin(), events.end(),
                          [](const LoggedEvent& e) { return e.channel == "LIDAR_FRONT"; }),
            static_cast<std::ptrdiff_t>(expected.size()));

  // both = the default conversion's ODOM records plus one odometry per scan.
  const std::string out_odom = out_path("intel30_odom_odometry.lcmlog");
  const std::string out_both = out_path("intel30_both_odometry.lcmlog");
  ASSERT_EQ(convert({"--end", "30", "--stamp-repair", "off", in, out_odom}), 0);
  ASSERT_EQ(
      convert({"--end", "30", "--stamp-repair", "off", "--odometry-source", "both", in, out_both}),
      0);
  auto count_odo = [](const std::vector<LoggedEvent>& v) {
    return static_cast<std::size_t>(std::count_if(
        v.begin(), v.end(), [](const LoggedEvent& e) { return e.channel == "ODOMETRY"; }));
  };
  const std::size_t from_records = count_odo(read_log(out_odom));
  EXPECT_GT(from_records, 50u);
  EXPECT_EQ(count_odo(read_log(out_both)), from_records + expected.size());
}

namespace {
// A stamp as intel.clf's logger printed it: the microseconds without their leading zeros,
// padded on the right (137.069049 -> "137.690490"; see datasets/stamp_repair.hpp).
std::string defective_stamp(std::int64_t utime) {
  std::string frac = std::to_string(utime % 1000000);
  frac.resize(6, '0');
  return std::to_string(utime / 1000000) + "." + frac;
}
}  // namespace

// The converter repairs the dropped-leading-zero stamps: a synthetic log written with the
// defect (true stamps known) converts to the true stamps; --stamp-repair off keeps the logged ones.
TEST(LogplayerConvert, DroppedLeadingZeroStampsAreRepaired) {
  const std::string in = out_path("dropped_zeros.clf");
  std::vector<std::int64_t> truth;
  {
    std::ofstream f(in);
    std::int64_t t = 976052857'000000;
    for (int k = 0; k < 1500; ++k) {
      t += 37'013 + (k * 7919) % 9'000;  // irregular steps: most last digits are not 0
      truth.push_back(t);
      const std::string s = defective_stamp(t);
      f << "ODOM " << 0.001 * k << " 0.000000 0.000000 0.100000 0.000000 0.000000 " << s
        << " nohost " << s << "\n";
    }
  }
  std::size_t logged_wrong = 0;
  for (const std::int64_t t : truth) logged_wrong += (t % 1000000) < 100000 ? 1 : 0;
  ASSERT_GT(logged_wrong, 100u);  // the defect really is in the file

  const std::string on = out_path("dropped_zeros_on.lcmlog"),
                    off = out_path("dropped_zeros_off.lcmlog");
  std::string msg;
  ASSERT_EQ(convert({in, on}, &msg), 0);
  EXPECT_NE(msg.find("repaired"), std::string::npos) << msg;
  ASSERT_EQ(convert({"--stamp-repair", "off", in, off}), 0);
  std::vector<std::int64_t> got_on, got_off;
  for (const auto& e : read_log(on)) {
    if (e.channel == "ODOMETRY") got_on.push_back(decode<sextant::odometry2d_t>(e).utime);
  }
  for (const auto& e : read_log(off)) {
    if (e.channel == "ODOMETRY") got_off.push_back(decode<sextant::odometry2d_t>(e).utime);
  }
  ASSERT_EQ(got_on.size(), truth.size());
  ASSERT_EQ(got_off.size(), truth.size());
  // Repaired: the stamps are the true ones except where the rule cannot tell (stamp_repair.hpp):
  // a shifted candidate that still fits between its certain neighbours within the 20 ms of
  // allowed interleaving, so its error stays below one step (37-46 ms) plus those 20 ms.
  std::size_t wrong = 0;
  std::int64_t worst = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    wrong += got_on[k] != truth[k] ? 1 : 0;
    worst = std::max(worst, std::abs(got_on[k] - truth[k]));
  }
  EXPECT_LT(wrong, logged_wrong / 10) << "of " << logged_wrong << " logged wrong";
  EXPECT_LT(worst, 66'000);
  // Not repaired: the converter time-sorts the logged stamps, which are wrong where the true
  // fraction was below 0.1 s.
  std::vector<std::int64_t> logged;
  for (const std::int64_t t : truth)
    logged.push_back(t - t % 1000000 + std::stoll(defective_stamp(t).substr(10)));
  std::sort(logged.begin(), logged.end());
  EXPECT_EQ(got_off, logged);
  std::int64_t worst_off = 0;
  for (std::size_t k = 0; k < truth.size(); ++k)
    worst_off = std::max(worst_off, std::abs(got_off[k] - truth[k]));
  EXPECT_GT(worst_off, 300'000);  // without the repair the stamps are off by up to 0.9 s
}

// Lines stamped earlier than the reorder window reaches are sent late and counted as
// out-of-order, as the README says: one 3.4 s older than the line before it (window 2 s), one
// stamped before the log's first message. Nothing is lost; --start still skips by stamp.
TEST(LogplayerConvert, LinesOlderThanTheReorderWindowAreSentLateAndCounted) {
  const std::string in = out_path("late_lines.clf");
  std::vector<double> stamps;
  for (int k = 0; k < 50; ++k) stamps.push_back(1000.0 + 0.1 * k);
  stamps[40] = 1000.5;  // 3.4 s older than line 39
  stamps[45] = 995.0;   // 5 s before the first line, which has been sent by then
  {
    std::ofstream f(in);
    for (std::size_t k = 0; k < stamps.size(); ++k) {
      char s[32];
      std::snprintf(s, sizeof s, "%.6f", stamps[k]);
      f << "ODOM " << 0.01 * static_cast<double>(k)
        << " 0.000000 0.000000 0.100000 0.000000 0.000000 " << s << " nohost " << s << "\n";
    }
  }
  const std::string out = out_path("late_lines.lcmlog");
  std::string msg;
  ASSERT_EQ(convert({"--stamp-repair", "off", in, out}, &msg), 0) << msg;
  EXPECT_NE(msg.find("wrote 50 messages"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out-of-order 2;"), std::string::npos) << msg;
  std::vector<std::int64_t> got;
  for (const auto& e : read_log(out))
    if (e.channel == "ODOMETRY") got.push_back(decode<sextant::odometry2d_t>(e).utime);
  ASSERT_EQ(got.size(), stamps.size());
  EXPECT_NE(std::find(got.begin(), got.end(), 995'000'000LL), got.end());
  EXPECT_NE(std::find(got.begin(), got.end(), 1000'500'000LL), got.end());
  // Every other message in time order; the two late ones come after newer ones.
  std::vector<std::int64_t> in_order;
  for (const std::int64_t t : got)
    if (t != 995'000'000LL && t != 1000'500'000LL) in_order.push_back(t);
  EXPECT_TRUE(std::is_sorted(in_order.begin(), in_order.end()));
  // --start 1 skips what is earlier than first + 1 s: lines 0-9 and both late ones.
  ASSERT_EQ(convert({"--stamp-repair", "off", "--start", "1", in, out}, &msg), 0) << msg;
  got.clear();
  for (const auto& e : read_log(out))
    if (e.channel == "ODOMETRY") got.push_back(decode<sextant::odometry2d_t>(e).utime);
  EXPECT_EQ(std::find(got.begin(), got.end(), 995'000'000LL), got.end());
  EXPECT_EQ(std::find(got.begin(), got.end(), 1000'500'000LL), got.end());
  EXPECT_EQ(got.size(), 38u);
}

// A laser writing "no return" as 32.77 m: the converter detects the code from a first pass,
// says so, and writes it as every scan's range_max (so the mapper, the localizer and the
// offline tools treat exactly those beams as no return); --no-return-range overrides it.
TEST(LogplayerConvert, NoReturnCodeIsDetectedAndWrittenAsRangeMax) {
  const std::string in = out_path("code_32.77.clf");
  std::size_t code_beams = 0;
  {
    std::ofstream f(in);
    for (int k = 0; k < 100; ++k) {
      f << "FLASER 90";
      for (int i = 0; i < 90; ++i) {
        const bool code = (i * 7 + k) % 10 == 0;
        code_beams += code;
        f << ' ' << (code ? std::string("32.77") : std::to_string(1.0 + 0.1 * ((i + k) % 100)));
      }
      f << " 1 2 0.5 1 2 0.5 " << 100 + k << ".250000 host 0.0\n";
    }
  }
  for (const bool override_code : {false, true}) {
    SCOPED_TRACE(override_code);
    const std::string out =
        out_path(override_code ? "code_override.lcmlog" : "code_detected.lcmlog");
    std::string messages;
    std::vector<std::string> args = {in, out};
    if (override_code) args = {"--no-return-range", "20", in, out};
    ASSERT_EQ(convert(args, &messages), 0) << messages;
    const float want = override_code ? 20.0f : 32.77f;
    EXPECT_NE(messages.find(override_code ? "no-return code 20.00 m (--no-return-range)"
                                          : "no-return code 32.77 m (peak"),
              std::string::npos)
        << messages;
    std::size_t scans = 0, no_return = 0;
    for (const auto& e : read_log(out)) {
      if (e.channel != "LIDAR_FRONT") continue;
      const auto s = decode<sextant::laser_scan_t>(e);
      ASSERT_EQ(s.range_max, want);
      for (const float r : s.ranges) no_return += r >= s.range_max;
      ++scans;
    }
    EXPECT_EQ(scans, 100u);
    // Detected: exactly the code beams. Overridden at 20 m: every reading is below 20 m but the
    // code.
    EXPECT_EQ(no_return, code_beams);
  }
}
