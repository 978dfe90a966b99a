#pragma once
// Helpers of the localizer daemon tests: LCM event logs in memory, running the daemon and the
// simulator, per-test file names (ctest runs test cases in parallel processes).
#include <gtest/gtest.h>
#include <lcm/eventlog.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sextant/daemon_status_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <string>
#include <vector>

namespace loctest {

inline const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
inline const std::string kLocalizer =
    std::string(SEXTANT_BINARY_DIR) + "/daemons/localizer/sextant-localizer";
inline const std::string kSim = std::string(SEXTANT_BINARY_DIR) + "/tools/simulator/sextant-sim";
inline const std::string kPlayer =
    std::string(SEXTANT_BINARY_DIR) + "/tools/logplayer/sextant-logplayer";

// <output dir>/<test name>_<suffix>: no two test cases share a file.
inline std::string path(const std::string& suffix) {
  std::filesystem::create_directories(kOut);
  return kOut + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
         suffix;
}

struct Event {
  std::int64_t timestamp = 0;
  std::string channel;
  std::vector<std::uint8_t> data;
};

inline std::vector<Event> read_log(const std::string& file) {
  std::vector<Event> out;
  lcm_eventlog_t* log = lcm_eventlog_create(file.c_str(), "r");
  if (log == nullptr) return out;
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    Event e;
    e.timestamp = ev->timestamp;
    e.channel.assign(ev->channel, static_cast<std::size_t>(ev->channellen));
    const auto* d = static_cast<const std::uint8_t*>(ev->data);
    e.data.assign(d, d + ev->datalen);
    out.push_back(std::move(e));
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return out;
}

inline void write_log(const std::string& file, const std::vector<Event>& events) {
  lcm_eventlog_t* log = lcm_eventlog_create(file.c_str(), "w");
  ASSERT_NE(log, nullptr) << file;
  for (const Event& e : events) {
    lcm_eventlog_event_t ev{};
    ev.timestamp = e.timestamp;
    ev.channellen = static_cast<std::int32_t>(e.channel.size());
    ev.channel = const_cast<char*>(e.channel.c_str());
    ev.datalen = static_cast<std::int32_t>(e.data.size());
    ev.data = const_cast<std::uint8_t*>(e.data.data());
    ASSERT_EQ(lcm_eventlog_write_event(log, &ev), 0);
  }
  lcm_eventlog_destroy(log);
}

template <class Msg>
Event encode(const std::string& channel, const Msg& m, std::int64_t timestamp) {
  Event e;
  e.timestamp = timestamp;
  e.channel = channel;
  e.data.resize(static_cast<std::size_t>(m.getEncodedSize()));
  (void)m.encode(e.data.data(), 0, static_cast<int>(e.data.size()));
  return e;
}

template <class Msg>
bool decode(const Event& e, Msg& m) {
  return m.decode(e.data.data(), 0, static_cast<int>(e.data.size())) ==
         static_cast<int>(e.data.size());
}

inline std::string read_file(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs a command with stdout+stderr to <cmd_log>; returns the exit status.
inline int run(const std::string& cmd, const std::string& cmd_log) {
  const int rc = std::system((cmd + " > '" + cmd_log + "' 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

// A simulated run of `seconds` (the built-in floor plan, seed 1), its map as YAML+PGM.
inline bool make_sim(const std::string& log, const std::string& map_yaml, double seconds) {
  const std::string cmd = kSim + " --out '" + log + "' --write-map '" + map_yaml + "' --duration " +
                          std::to_string(seconds) + " --seed 1";
  return run(cmd, log + ".txt") == 0;
}

// Common filter settings of the tests: fewer particles than the daemon's default (CI time).
inline const std::string kFilterArgs = " --max_particles 2000 --min_particles 500 --seed 7";

// Initial-pose arguments from the first GROUND_TRUTH message.
inline std::string init_args(const std::vector<Event>& events, double sigma_xy = 0.1,
                             double sigma_theta = 0.05) {
  for (const Event& e : events) {
    sextant::pose2d_t p;
    if (e.channel == "GROUND_TRUTH" && decode(e, p)) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    " --init pose --init_x %.17g --init_y %.17g --init_theta %.17g"
                    " --init_sigma_xy %.17g --init_sigma_theta %.17g",
                    p.x, p.y, p.theta, sigma_xy, sigma_theta);
      return buf;
    }
  }
  return "";
}

// The last status of the log (the final one the daemon writes at exit).
inline bool last_status(const std::vector<Event>& events, sextant::daemon_status_t& s) {
  bool found = false;
  for (const Event& e : events)
    if (e.channel == "SEXTANT_STATUS" && decode(e, s)) found = true;
  return found;
}

// Integer value of `key=` in a status detail, or -1.
inline long detail_value(const std::string& detail, const std::string& key) {
  const auto at = detail.find(key + "=");
  if (at == std::string::npos) return -1;
  return std::strtol(detail.c_str() + at + key.size() + 1, nullptr, 10);
}

struct TrackError {
  std::size_t poses = 0, matched = 0;
  double rmse = 0.0, max = 0.0, heading_rmse = 0.0;
};

// POSE_ESTIMATE against GROUND_TRUTH of the same utime (the simulator writes truth at every scan
// time).
inline TrackError track_error(const std::vector<Event>& truth_log,
                              const std::vector<Event>& out_log,
                              std::int64_t skip_before_utime = 0) {
  std::vector<sextant::pose2d_t> truth;
  for (const Event& e : truth_log) {
    sextant::pose2d_t p;
    if (e.channel == "GROUND_TRUTH" && decode(e, p)) truth.push_back(p);
  }
  TrackError r;
  double se = 0.0, sh = 0.0;
  std::size_t j = 0;
  for (const Event& e : out_log) {
    sextant::pose2d_t p;
    if (e.channel != "POSE_ESTIMATE" || !decode(e, p)) continue;
    ++r.poses;
    while (j < truth.size() && truth[j].utime < p.utime) ++j;
    if (j == truth.size() || truth[j].utime != p.utime || p.utime < skip_before_utime) continue;
    const double d = std::hypot(p.x - truth[j].x, p.y - truth[j].y);
    const double h = std::remainder(p.theta - truth[j].theta, 2.0 * M_PI);
    se += d * d;
    sh += h * h;
    r.max = std::max(r.max, d);
    ++r.matched;
  }
  if (r.matched > 0) {
    r.rmse = std::sqrt(se / static_cast<double>(r.matched));
    r.heading_rmse = std::sqrt(sh / static_cast<double>(r.matched));
  }
  return r;
}

}  // namespace loctest
