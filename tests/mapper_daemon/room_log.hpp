#pragma once
// A synthetic CARMEN-like drive inside a 6 m x 4 m room, as an LCM event log for the mapper
// daemon tests: laser_scan_t on LIDAR_FRONT at 5 Hz, each followed by its pose2d_t on
// POSE_RECORDED (as the log player sends a CARMEN line), plus a NaN pose and a backwards pose
// after scan k0 + 3.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <sextant/laser_scan_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <string>
#include <vector>

namespace mapper_test {

inline double room_cast(double x, double y, double a) {  // 6 m x 4 m box
  const double dx = std::cos(a), dy = std::sin(a);
  double t = 1e9;
  if (dx > 1e-9) t = std::min(t, (6.0 - x) / dx);
  if (dx < -1e-9) t = std::min(t, (0.0 - x) / dx);
  if (dy > 1e-9) t = std::min(t, (4.0 - y) / dy);
  if (dy < -1e-9) t = std::min(t, (0.0 - y) / dy);
  return t;
}

// One event; its log time is the message's utime unless `log_utime` is given (a recording made
// by lcm-logger stamps the receive time, not the message's).
template <class Msg>
void write(lcm_eventlog_t* log, const char* ch, const Msg& m, std::int64_t log_utime = -1) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  (void)m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm_eventlog_event_t ev{};
  ev.timestamp = log_utime >= 0 ? log_utime : m.utime;
  ev.channellen = static_cast<std::int32_t>(std::strlen(ch));
  ev.channel = const_cast<char*>(ch);
  ev.datalen = static_cast<std::int32_t>(buf.size());
  ev.data = buf.data();
  ASSERT_EQ(lcm_eventlog_write_event(log, &ev), 0);
}

// Scans k in [k0, k1) of a robot driving around the room; the pose of scan k is sent after it
// (as the log player does for a CARMEN line), plus a NaN pose and a backwards pose.
inline void make_log(const std::string& path, int k0, int k1) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  ASSERT_NE(log, nullptr);
  for (int k = k0; k < k1; ++k) {
    const double x = 3.0 + 2.0 * std::cos(0.1 * k), y = 2.0 + 1.2 * std::sin(0.1 * k),
                 th = 0.1 * k + 1.6;
    const std::int64_t t = 1'000'000 + k * 200'000;
    sextant::laser_scan_t s{};
    s.utime = t;
    s.frame = "laser_front";
    s.angle_min = static_cast<float>(-std::numbers::pi / 2);
    s.angle_increment = static_cast<float>(std::numbers::pi / 180);
    s.range_min = 0.0f;
    s.range_max = 81.8f;
    s.nranges = 180;
    for (int i = 0; i < 180; ++i)
      s.ranges.push_back(
          static_cast<float>(room_cast(x, y, th + s.angle_min + i * s.angle_increment)));
    s.nintensities = 0;
    write(log, "LIDAR_FRONT", s);
    sextant::pose2d_t p{};
    p.utime = t;
    p.frame = "map";
    p.child_frame = "laser_front";
    p.x = x;
    p.y = y;
    p.theta = th;
    write(log, "POSE_RECORDED", p);
    if (k == k0 + 3) {
      sextant::pose2d_t bad = p;
      bad.utime = t + 1;
      bad.x = std::numeric_limits<double>::quiet_NaN();
      write(log, "POSE_RECORDED", bad);
      bad = p;
      bad.utime = t - 50'000;  // time going backwards
      write(log, "POSE_RECORDED", bad);
    }
  }
  lcm_eventlog_destroy(log);
}

}  // namespace mapper_test
