#pragma once
// Reading a mapper's output log (its last status) and writing synthetic point-cloud logs, for
// the mapper daemon tests.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <optional>
#include <sextant/daemon_status_t.hpp>
#include <sextant/point_cloud_t.hpp>
#include <sextant/pose3d_t.hpp>
#include <string>

#include "room_log.hpp"

namespace mapper_test {

// The last daemon_status_t of an output log (the final one, written at the end of the replay).
inline std::optional<sextant::daemon_status_t> last_status(const std::string& path) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (log == nullptr) return std::nullopt;
  std::optional<sextant::daemon_status_t> last;
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    if (std::strcmp(ev->channel, "SEXTANT_STATUS") == 0) {
      sextant::daemon_status_t s;
      if (s.decode(ev->data, 0, ev->datalen) == ev->datalen) last = s;
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return last;
}

inline std::int64_t detail_value(const std::string& detail, const std::string& key) {
  const std::size_t at = detail.find(key + "=");
  if (at == std::string::npos) return 0;
  return std::atoll(detail.c_str() + at + key.size() + 1);
}

// Clouds of a sensor 1 m above the floor turning in place: `short_clouds` of 200 points at
// 2 m, then `long_clouds` of 4000 points at 30 m (0.1 m voxels: ~1.2 M ray keys each, far
// beyond what the workers' key lists and hash shards reserve for a cloud).
// Appends to `log` (open for writing); clouds start at log time `t0` [us], 0.1 s apart.
inline void write_clouds(lcm_eventlog_t* log, int short_clouds, int long_clouds,
                         std::int64_t t0 = 1'000'000) {
  for (int k = 0; k < short_clouds + long_clouds; ++k) {
    const bool far = k >= short_clouds;
    const std::int64_t t = t0 + k * 100'000;
    const double yaw = 0.05 * k;
    sextant::pose3d_t p{};
    p.utime = t;
    p.frame = "map";
    p.child_frame = "lidar";
    p.position[0] = 0.0;
    p.position[1] = 0.0;
    p.position[2] = 1.0;
    p.orientation[0] = std::cos(yaw / 2);
    p.orientation[3] = std::sin(yaw / 2);
    sextant::point_cloud_t c{};
    c.utime = t;
    c.frame = "lidar";
    const int n = far ? 4000 : 200;
    const double r = far ? 30.0 : 2.0;
    c.npoints = n;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * i / n, e = 0.3 * std::sin(7.0 * a);
      c.points.push_back({static_cast<float>(r * std::cos(e) * std::cos(a)),
                          static_cast<float>(r * std::cos(e) * std::sin(a)),
                          static_cast<float>(r * std::sin(e))});
    }
    c.nintensities = 0;
    write(log, "GROUND_TRUTH_3D", p);
    write(log, "POINTS", c);
    p.utime = t + 1;  // a pose at or after the cloud: it is inserted at once
    write(log, "GROUND_TRUTH_3D", p);
  }
}

inline void make_cloud_log(const std::string& path, int short_clouds, int long_clouds) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  ASSERT_NE(log, nullptr);
  write_clouds(log, short_clouds, long_clouds);
  lcm_eventlog_destroy(log);
}
}  // namespace mapper_test
