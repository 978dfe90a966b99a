#pragma once
// Helpers for the icp-odometry daemon tests: LCM event logs in and out, child processes, and
// decoding the daemon's outputs. Every file name carries the test's name (ctest runs test cases
// in parallel processes).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <sextant/daemon_status_t.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/scan_registration_t.hpp>
#include <string>
#include <vector>

namespace icp_daemon_test {

inline const std::string kBin = SEXTANT_BINARY_DIR;
inline const std::string kDaemon = kBin + "/daemons/icp_odometry/sextant-icp-odometry";
inline const std::string kSim = kBin + "/tools/simulator/sextant-sim";
inline const std::string kSim3d = kBin + "/tools/lidar3d_simulator/sextant-lidar3d-sim";
inline const std::string kPlayer = kBin + "/tools/logplayer/sextant-logplayer";
inline const std::string kData = SEXTANT_SHARED_DATA_DIR;

// SEXTANT_TEST_OUTPUT_DIR/<test name>_<suffix>
inline std::string out_path(const std::string& suffix) {
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" + suffix;
}

inline std::string read_file(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

struct Event {
  std::int64_t timestamp = 0;
  std::string channel;
  std::vector<std::uint8_t> data;
};

inline std::vector<Event> read_log(const std::string& path) {
  std::vector<Event> out;
  lcm::LogFile log(path, "r");
  if (!log.good()) return out;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    Event ev;
    ev.timestamp = e->timestamp;
    ev.channel = e->channel;
    const auto* d = static_cast<const std::uint8_t*>(e->data);
    ev.data.assign(d, d + e->datalen);
    out.push_back(std::move(ev));
  }
  return out;
}

inline void write_log(const std::string& path, const std::vector<Event>& events) {
  lcm::LogFile log(path, "w");
  ASSERT_TRUE(log.good()) << path;
  for (const Event& e : events) {
    lcm::LogEvent le{};
    le.timestamp = e.timestamp;
    le.channel = e.channel;
    le.datalen = static_cast<std::int32_t>(e.data.size());
    le.data = const_cast<std::uint8_t*>(e.data.data());
    ASSERT_EQ(log.writeEvent(&le), 0);
  }
}

template <class Msg>
std::vector<std::uint8_t> encode(const Msg& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  (void)m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

template <class Msg>
bool decode(const Event& e, Msg& m) {
  return m.decode(e.data.data(), 0, static_cast<int>(e.data.size())) ==
         static_cast<int>(e.data.size());
}

template <class Msg>
std::vector<Msg> messages(const std::vector<Event>& log, const std::string& channel) {
  std::vector<Msg> out;
  for (const Event& e : log) {
    if (e.channel != channel) continue;
    Msg m;
    if (decode(e, m)) out.push_back(m);
  }
  return out;
}

// Runs a shell command line; returns its exit status (-1 if it did not exit normally).
inline int run(const std::string& cmd) {
  const int s = std::system(cmd.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

// The 2D simulator's log for `seconds` of driving (default noise, seed 1).
inline std::string make_sim_log(double seconds, const std::string& name = "sim.lcm") {
  const std::string log = out_path(name);
  const std::string cmd =
      kSim + " --out " + log + " --duration " + std::to_string(seconds) + " > " + log + ".txt 2>&1";
  EXPECT_EQ(run(cmd), 0) << read_file(log + ".txt");
  return log;
}

// Lockstep run of the daemon; stderr/stdout go to out + ".txt".
inline int run_daemon(const std::string& in, const std::string& out,
                      const std::string& extra = "") {
  return run(kDaemon + " --replay_in " + in + " --replay_out " + out + " " + extra + " > " + out +
             ".txt 2>&1");
}

inline Eigen::Isometry2d iso2(double x, double y, double th) {
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.linear() = Eigen::Rotation2Dd(th).toRotationMatrix();
  t.translation() = Eigen::Vector2d(x, y);
  return t;
}
inline double yaw_of(const Eigen::Isometry2d& t) {
  return std::atan2(t.linear()(1, 0), t.linear()(0, 0));
}

inline sextant::daemon_status_t last_status(const std::vector<Event>& log) {
  sextant::daemon_status_t s{};
  for (const Event& e : log)
    if (e.channel == "SEXTANT_STATUS") (void)decode(e, s);
  return s;
}

}  // namespace icp_daemon_test
