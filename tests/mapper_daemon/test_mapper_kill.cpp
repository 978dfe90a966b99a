// kill -9 of the mapper mid-replay, then a restart from its last snapshot: the finished map
// agrees with an uninterrupted run (a killed mapper loses at most one snapshot period). The drive
// explores a 60 m corridor from one end to the other, so the map at the moment of the kill is
// visibly incomplete and the restart has real work to do.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sextant/io/ros_map.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "map_file_compare.hpp"
#include "room_log.hpp"
#include "sextant/map_tools/grid_compare.hpp"

namespace {
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kExe = std::string(SEXTANT_BINARY_DIR) + "/daemons/mapper/sextant-mapper";
constexpr int kScans = 1500;  // 300 s of log at 5 Hz
constexpr std::int64_t kT0 = 1'000'000, kDt = 200'000;

double corridor_cast(double x, double y, double a) {  // 60 m x 4 m corridor, pillars every 10 m
  const double dx = std::cos(a), dy = std::sin(a);
  double t = 1e9;
  if (dx > 1e-9) t = std::min(t, (60.0 - x) / dx);
  if (dx < -1e-9) t = std::min(t, (0.0 - x) / dx);
  if (dy > 1e-9) t = std::min(t, (4.0 - y) / dy);
  if (dy < -1e-9) t = std::min(t, (0.0 - y) / dy);
  for (int i = 1; i < 6; ++i) {  // 0.4 m square pillars at (10 i, 0.2): the wall at y = 0.4
    const double px = 10.0 * i;
    if (dy < -1e-9) {
      const double s = (0.4 - y) / dy;
      const double hx = x + s * dx;
      if (s > 0 && hx >= px - 0.2 && hx <= px + 0.2) t = std::min(t, s);
    }
  }
  return t;
}

void make_corridor_log(const std::string& path) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  ASSERT_NE(log, nullptr);
  for (int k = 0; k < kScans; ++k) {
    const double x = 1.0 + 58.0 * k / (kScans - 1), y = 2.0 + 0.8 * std::sin(0.05 * k),
                 th = 0.07 * k;
    sextant::laser_scan_t s{};
    s.utime = kT0 + k * kDt;
    s.frame = "laser_front";
    s.angle_min = static_cast<float>(-std::numbers::pi / 2);
    s.angle_increment = static_cast<float>(std::numbers::pi / 180);
    s.range_min = 0.0f;
    s.range_max = 81.8f;
    s.nranges = 180;
    for (int i = 0; i < 180; ++i)
      s.ranges.push_back(
          static_cast<float>(corridor_cast(x, y, th + s.angle_min + i * s.angle_increment)));
    s.nintensities = 0;
    mapper_test::write(log, "LIDAR_FRONT", s);
    sextant::pose2d_t p{};
    p.utime = s.utime;
    p.frame = "map";
    p.child_frame = "laser_front";
    p.x = x;
    p.y = y;
    p.theta = std::remainder(th, 2 * std::numbers::pi);
    mapper_test::write(log, "POSE_RECORDED", p);
  }
  lcm_eventlog_destroy(log);
}

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::vector<std::string> mapper_args(const std::string& log, const std::string& snap,
                                     double snapshot_period) {
  return {kExe, "--replay_in", log, "--snapshot_dir", snap, "--snapshot_period",
          std::to_string(snapshot_period), "--resolution", "0.1", "--origin_x", "-2", "--origin_y",
          "-2", "--width", "640", "--height", "80", "--publish_period", "3600",
          // One thread: the kill window below is set by the replay's pace, and a helper thread
          // busy on the second core of a 2-core machine running ctest -j2 starves the polling.
          "--grid_threads", "1"};
}

pid_t spawn(const std::vector<std::string>& args, const std::string& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::FILE* f = std::freopen(out.c_str(), "w", stderr);
    (void)f;
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int run_to_end(const std::vector<std::string>& args, const std::string& out) {
  const pid_t pid = spawn(args, out);
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// grid_utime from the manifest of the committed snapshot (<snap>/restore/manifest), or -1.
long long snapshot_utime(const std::string& snap) {
  std::istringstream in(read_all(snap + "/restore/manifest"));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    long long v = -1;
    if (ls >> key >> v && key == "grid_utime") return v;
  }
  return -1;
}

}  // namespace

TEST(MapperDaemonKill, SigkillMidReplayThenRestartKeepsTheMap) {
  if (!std::filesystem::exists(kExe)) GTEST_SKIP() << "missing " << kExe;
  const std::string d = kOut + "/kill";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  const std::string log = d + "/corridor.lcm";
  make_corridor_log(log);
  ASSERT_EQ(run_to_end(mapper_args(log, d + "/snap_full", 1000.0), d + "/full.txt"), 0)
      << read_all(d + "/full.txt");

  // Snapshot every 30 s of log time (each costs ~0.1 s of fsyncs here); SIGKILL once a snapshot
  // past 35% of the drive is on disk.
  const std::string snap = d + "/snap_killed";
  const pid_t pid = spawn(mapper_args(log, snap, 30.0), d + "/killed.txt");
  ASSERT_GT(pid, 0);
  const long long kill_after = kT0 + static_cast<long long>(0.35 * kScans) * kDt;
  int status = 0;
  bool exited = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (snapshot_utime(snap) < kill_after && std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  if (!exited) {
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
  }
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the mapper finished before it could be killed mid-replay: "
      << read_all(d + "/killed.txt");
  const long long at_kill = snapshot_utime(snap);
  ASSERT_GE(at_kill, kill_after);
  ASSERT_LT(at_kill, kT0 + (kScans - 1) * kDt) << "killed after the last scan";
  std::filesystem::copy(snap, d + "/snap_at_kill");

  // Restart on the same log: restores the snapshot, skips the scans it holds, finishes.
  ASSERT_EQ(run_to_end(mapper_args(log, snap, 30.0), d + "/restart.txt"), 0)
      << read_all(d + "/restart.txt");
  const auto at_kill_vs_full =
      mapper_test::compare_map_files(d + "/snap_at_kill/map.yaml", d + "/snap_full/map.yaml");
  const auto final_vs_full =
      mapper_test::compare_map_files(snap + "/map.yaml", d + "/snap_full/map.yaml");
  std::printf(
      "killed at log time %.1f s of %.1f s; snapshot at the kill vs uninterrupted: %.4f; "
      "after the restart: %.5f of %llu known cells\n",
      (at_kill - kT0) / 1e6, (kScans - 1) * kDt / 1e6, at_kill_vs_full.agreement(),
      final_vs_full.agreement(), static_cast<unsigned long long>(final_vs_full.known_either()));
  EXPECT_LT(at_kill_vs_full.agreement(), 0.9) << "the map at the kill should be visibly incomplete";
  EXPECT_GT(final_vs_full.known_either(), 10000u);
  EXPECT_GE(final_vs_full.agreement(), 0.99);
}
