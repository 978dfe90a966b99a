#pragma once
// Helpers shared by the runtime tests: seeded scans, encoding, LCM event logs, child processes.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <random>
#include <sextant/laser_scan_t.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace sextant::runtime::testing {

#ifdef SEXTANT_TEST_OUTPUT_DIR
inline std::string output_path(const std::string& name) {
  std::filesystem::create_directories(SEXTANT_TEST_OUTPUT_DIR);
  return std::string(SEXTANT_TEST_OUTPUT_DIR) + "/" + name;
}
#endif

// A scan of n beams with seeded ranges in [0.1, 30) m (and intensities when asked).
inline sextant::laser_scan_t make_scan(int n, std::uint64_t seed, std::int64_t utime,
                                       bool intensities = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> range(0.1f, 30.0f);
  sextant::laser_scan_t s;
  s.utime = utime;
  s.frame = "laser_front";
  s.angle_min = -1.5708f;
  s.angle_increment = 3.1416f / static_cast<float>(n);
  s.range_min = 0.05f;
  s.range_max = 30.0f;
  s.nranges = n;
  s.ranges.resize(static_cast<std::size_t>(n));
  for (float& r : s.ranges) r = range(rng);
  s.nintensities = intensities ? n : 0;
  s.intensities.assign(static_cast<std::size_t>(s.nintensities), 100.0f);
  return s;
}

template <class Msg>
std::vector<std::uint8_t> encode(const Msg& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

struct LoggedEvent {
  std::int64_t eventnum = 0;
  std::int64_t timestamp = 0;
  std::string channel;
  std::vector<std::uint8_t> data;
};

inline void write_log(const std::string& path, const std::vector<LoggedEvent>& events) {
  lcm::LogFile log(path, "w");
  for (const LoggedEvent& e : events) {
    lcm::LogEvent ev{};
    ev.eventnum = e.eventnum;
    ev.timestamp = e.timestamp;
    ev.channel = e.channel;
    ev.datalen = static_cast<std::int32_t>(e.data.size());
    ev.data = const_cast<std::uint8_t*>(e.data.data());
    log.writeEvent(&ev);
  }
}

inline std::vector<LoggedEvent> read_log(const std::string& path) {
  std::vector<LoggedEvent> out;
  lcm::LogFile log(path, "r");
  if (!log.good()) return out;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    LoggedEvent e;
    e.eventnum = ev->eventnum;
    e.timestamp = ev->timestamp;
    e.channel = ev->channel;
    const auto* p = static_cast<const std::uint8_t*>(ev->data);
    e.data.assign(p, p + ev->datalen);
    out.push_back(std::move(e));
  }
  return out;
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Path of the runtime_echo_daemon executable (passed by tests/runtime/CMakeLists.txt).
#ifdef RUNTIME_ECHO_DAEMON
inline std::string echo_daemon_path() { return RUNTIME_ECHO_DAEMON; }
#endif

#ifdef SEXTANT_TEST_OUTPUT_DIR
struct ChildResult {
  int exit_code = -1;  // -1 if killed by a signal
  std::string out;
  std::string err;
};

// Runs `exe args...` with stdout/stderr in files; if signal_after_ms >= 0, sends `signo` after
// that delay after the child printed its "effective config" line. Waits at most `timeout_ms`
// overall (then SIGKILL, exit_code -1).
inline ChildResult run_child(const std::string& exe, const std::vector<std::string>& args,
                             const std::string& tag, int signal_after_ms = -1, int signo = SIGTERM,
                             int timeout_ms = 20000) {
  const std::string out_path = output_path(tag + ".stdout");
  const std::string err_path = output_path(tag + ".stderr");
  const pid_t pid = fork();
  if (pid == 0) {
    const int fo = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fo, 1);
    dup2(fe, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  ChildResult r;
  int status = 0;
  bool signalled = false;
  long long ready_ms = -1;
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                        std::chrono::steady_clock::now() - start)
                        .count();
    if (!signalled && signal_after_ms >= 0) {
      // Count the delay from the "effective config" line: it is printed once the daemon is
      // configured and its handlers are installed, so the signal tests the daemon, not start-up.
      if (ready_ms < 0 && read_bytes(err_path).find("effective config") != std::string::npos)
        ready_ms = ms;
      if (ready_ms >= 0 && ms >= ready_ms + signal_after_ms) {
        kill(pid, signo);
        signalled = true;
      }
    }
    if (ms > timeout_ms) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_bytes(out_path);
  r.err = read_bytes(err_path);
  return r;
}
#endif  // SEXTANT_TEST_OUTPUT_DIR

}  // namespace sextant::runtime::testing
