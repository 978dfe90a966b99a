// systemd's notify protocol as a daemon speaks it under a unit with Type=notify and WatchdogSec:
// the test plays the service manager (a datagram socket named by $NOTIFY_SOCKET, as systemd
// sets it; sd_notify(3)) and reads what runtime_echo_daemon sends during its life.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "runtime_test_support.hpp"

namespace rt = sextant::runtime;
using namespace rt::testing;

namespace {

// A bound AF_UNIX datagram socket in /tmp (sun_path holds 108 bytes; the build tree may be
// deeper than that) whose thread collects every message sent to it while the daemon runs, as
// systemd does: a unix datagram queue holds only net.unix.max_dgram_qlen (10) messages, after
// which the sender blocks.
class FakeServiceManager {
 public:
  FakeServiceManager() {
    path_ = "/tmp/sextant-notify-" + std::to_string(getpid()) + ".sock";
    unlink(path_.c_str());
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    path_.copy(addr.sun_path, sizeof(addr.sun_path) - 1);
    bound_ = fd_ >= 0 && bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
    if (bound_) reader_ = std::thread([this] { read_until_stopped(); });
  }
  ~FakeServiceManager() {
    stop_ = true;
    if (reader_.joinable()) reader_.join();
    if (fd_ >= 0) close(fd_);
    unlink(path_.c_str());
  }
  [[nodiscard]] bool bound() const { return bound_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  // Everything received so far (call after the daemon has exited).
  std::vector<std::string> drain() {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::lock_guard<std::mutex> lock(mutex_);
    return got_;
  }

 private:
  void read_until_stopped() {
    char buf[512];
    while (!stop_) {
      const ssize_t n = recv(fd_, buf, sizeof(buf), 0);
      if (n < 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      std::lock_guard<std::mutex> lock(mutex_);
      got_.emplace_back(buf, static_cast<std::size_t>(n));
    }
  }

  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<std::string> got_;
  std::thread reader_;
};

// Environment variables for the children started inside one scope.
class ScopedEnv {
 public:
  ScopedEnv(std::initializer_list<std::pair<const char*, std::string>> vars) {
    for (const auto& [k, v] : vars) {
      setenv(k, v.c_str(), 1);
      names_.push_back(k);
    }
  }
  ~ScopedEnv() {
    for (const char* k : names_) unsetenv(k);
  }

 private:
  std::vector<const char*> names_;
};

int count(const std::vector<std::string>& v, const std::string& s) {
  int n = 0;
  for (const auto& x : v) n += x == s;
  return n;
}

}  // namespace

TEST(RuntimeServiceNotify, ReadyThenWatchdogPingsThenStopping) {
  FakeServiceManager manager;
  ASSERT_TRUE(manager.bound()) << manager.path();
  // WatchdogSec=0.2 s: a ping at least every 0.1 s while the loop runs.
  ScopedEnv env{{"NOTIFY_SOCKET", manager.path()}, {"WATCHDOG_USEC", "200000"}};
  const auto r = run_child(echo_daemon_path(), {"--lcm_url=memq://"}, "notify_watchdog", 3000);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto got = manager.drain();
  ASSERT_GE(got.size(), 3u);
  EXPECT_EQ(got.front(), "READY=1");
  EXPECT_EQ(got.back(), "STOPPING=1");
  EXPECT_EQ(count(got, "READY=1"), 1);
  EXPECT_EQ(count(got, "STOPPING=1"), 1);
  // About 3 s of loop at one ping per 0.1 s (30 pings; 5 leaves room for a loaded machine); a
  // loop that stopped pinging would give 0 or 1.
  EXPECT_GE(count(got, "WATCHDOG=1"), 5) << r.err;
  EXPECT_EQ(count(got, "WATCHDOG=1") + 2, static_cast<int>(got.size()));
}

TEST(RuntimeServiceNotify, NoWatchdogPingsWhenTheWatchdogIsForAnotherProcess) {
  FakeServiceManager manager;
  ASSERT_TRUE(manager.bound());
  // WATCHDOG_PID names a process other than the daemon: sd_watchdog_enabled(3) says no.
  ScopedEnv env{
      {"NOTIFY_SOCKET", manager.path()}, {"WATCHDOG_USEC", "200000"}, {"WATCHDOG_PID", "1"}};
  const auto r = run_child(echo_daemon_path(), {"--lcm_url=memq://"}, "notify_other_pid", 500);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto got = manager.drain();
  EXPECT_EQ(count(got, "WATCHDOG=1"), 0);
  EXPECT_EQ(count(got, "READY=1"), 1);
}

TEST(RuntimeServiceNotify, LockstepReplaySendsNothing) {
  FakeServiceManager manager;
  ASSERT_TRUE(manager.bound());
  const std::string in = output_path("notify_in.lcmlog");
  write_log(in, {{0, 1000, "LASER_SCAN", encode(make_scan(8, 1, 1000))},
                 {1, 2000, "LASER_SCAN", encode(make_scan(8, 2, 2000))}});
  ScopedEnv env{{"NOTIFY_SOCKET", manager.path()}, {"WATCHDOG_USEC", "200000"}};
  const auto r = run_child(echo_daemon_path(), {"--replay_in=" + in}, "notify_lockstep");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(manager.drain().empty());
}
