// Fault campaign: hostile inputs through the real daemon executables in lockstep replay, seeded
// and bounded, with one table of fault class, trials, crashes, hangs and silent wrong outputs
// (target 0 / 0 / 0, asserted).
//
// Daemons and inputs (real data where the daemon takes a recorded log):
//   mapper        the Intel corrected log's first 1200 s (LIDAR_FRONT + POSE_RECORDED)
//   icp-odometry  the raw Intel log's first 60 s (LIDAR_FRONT + ODOMETRY from the laser lines)
//   odometry      20 s of the simulator's wheel encoders and gyro (WHEEL_TICKS + IMU)
// Each trial mutates 1-3 events of the clean input chosen by a seeded generator, runs the daemon
// on it and compares with the clean run:
//   bit flips        1-3 random bits of the payload
//   truncation       the payload cut at a random length
//   length fields    a string length or array count (laser_scan_t nranges / nintensities,
//                    every type's frame) set to -1, INT32_MIN, INT32_MAX, 2^24, 0 or one off
//   absurd values    a decoded, valid payload with NaN, +-Inf, 1e300, 1e30, negative ranges,
//                    zero or huge angle steps, huge encoder counts, impossible counter widths
//   time faults      utime moved +-1e6 s, to INT64_MAX / INT64_MIN / 0, 2 s back, 5 s ahead,
//                    a duplicated event, or a clock step of +1 h for the rest of one channel
//   corrupt snapshot the mapper's committed snapshot (restore/) or its map files for people,
//                    bit-flipped, truncated, deleted, emptied or extended, then a restart
//   kill -9          the mapper killed at seeded points of a replay, then restarted to the end
// Outcomes:
//   crash   the daemon died on a signal or exited non-zero (a sanitizer report exits 1)
//   hang    it did not finish within max(30 s, 20 x the clean run's wall time); killed
//   silent wrong output, per class:
//     payload and time faults: a published pose/odometry/registration/grid field is not
//       finite; or no final status; or the result is off the clean run's (mapper: the final
//       map's cell agreement < 0.99; icp-odometry: final ICP_POSE > 0.5 m or 0.1 rad away;
//       odometry: final ODOMETRY > 0.05 m or 0.02 rad away) while the status reports nothing
//       (no input dropped or undecodable beyond the clean run, no time jump, no last_error,
//       no rejection counter of the detail - bad_*, no_pose, duplicate_*, gated, rejected,
//       fallback - above the clean run's)
//     corrupt snapshot: a damaged restore/ file not refused (restore=refused and a last_error),
//       or, for damaged files for people, the restart not restoring or its final map agreeing
//       < 0.999 with an uninterrupted run
//     kill -9: the restart refusing the snapshot on disk (it must load: restore=restored, or
//       absent if no save had been committed), a temporary file (.<name>.tmp.*, restore.next/.prev)
//       left after the restart, or the final map agreeing < 0.999 with an uninterrupted run
// Trials per daemon and payload/time class: 6 (2 under sanitizers), or SEXTANT_FAULT_TRIALS.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <lcm/eventlog.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <sextant/daemon_status_t.hpp>
#include <sextant/imu_rates_t.hpp>
#include <sextant/io/ros_map.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/occupancy_grid_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/scan_registration_t.hpp>
#include <sextant/wheel_ticks_t.hpp>
#include <string>
#include <thread>
#include <vector>

#include "../common/child_process.hpp"
#include "sextant/map_tools/grid_compare.hpp"

namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kSeed = 20251222;
const std::string kOut = SEXTANT_TEST_OUTPUT_DIR;
const std::string kData = SEXTANT_SHARED_DATA_DIR;

int trials_per_class() {
  if (const char* e = std::getenv("SEXTANT_FAULT_TRIALS")) return std::max(1, std::atoi(e));
#if defined(SEXTANT_SANITIZE)
  return 2;
#else
  return 6;
#endif
}

// ---------------------------------------------------------------- logs and processes

struct Ev {
  std::int64_t ts = 0;
  std::string ch;
  std::vector<std::uint8_t> d;
};

std::vector<Ev> read_log(const std::string& path) {
  std::vector<Ev> v;
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (log == nullptr) return v;
  while (lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(log)) {
    const auto* p = static_cast<const std::uint8_t*>(e->data);
    v.push_back({e->timestamp, e->channel, std::vector<std::uint8_t>(p, p + e->datalen)});
    lcm_eventlog_free_event(e);
  }
  lcm_eventlog_destroy(log);
  return v;
}

void write_log(const std::string& path, const std::vector<Ev>& events) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  ASSERT_NE(log, nullptr) << path;
  for (const Ev& e : events) {
    lcm_eventlog_event_t ev{};
    ev.timestamp = e.ts;
    ev.channellen = static_cast<std::int32_t>(e.ch.size());
    ev.channel = const_cast<char*>(e.ch.c_str());
    ev.datalen = static_cast<std::int32_t>(e.d.size());
    ev.data = const_cast<std::uint8_t*>(e.d.data());
    ASSERT_EQ(lcm_eventlog_write_event(log, &ev), 0);
  }
  lcm_eventlog_destroy(log);
}

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

using sextant::testing::spawn_child_process;

struct Proc {
  enum class Kind { kExited, kSignaled, kHung } kind = Kind::kExited;
  int code = -1;
  int signal = 0;
  double wall_s = 0.0;
  std::string err;
};

Proc wait_for(pid_t pid, double timeout_s, const std::string& err_path) {
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  Proc r;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
        timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.kind = Proc::Kind::kHung;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.kind != Proc::Kind::kHung) {
    if (WIFEXITED(status)) {
      r.code = WEXITSTATUS(status);
    } else {
      r.kind = Proc::Kind::kSignaled;
      r.signal = WTERMSIG(status);
    }
  }
  r.err = read_all(err_path);
  return r;
}

Proc run(const std::vector<std::string>& argv, const std::string& err_path, double timeout_s) {
  return wait_for(spawn_child_process(argv, err_path), timeout_s, err_path);
}

template <class M>
std::vector<std::uint8_t> encode(const M& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  (void)m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
template <class M>
bool decode(const std::vector<std::uint8_t>& d, M& m) {
  try {
    return m.decode(d.data(), 0, static_cast<int>(d.size())) == static_cast<int>(d.size());
  } catch (...) {
    return false;
  }
}

// ---------------------------------------------------------------- what a run produced

struct Status {
  bool present = false;
  std::int64_t dropped = 0;        // over the inputs
  std::int64_t decode_errors = 0;  // over the inputs
  std::string detail, last_error;
  std::map<std::string, double> kv;  // the detail's key=value pairs
};

Status final_status(const std::vector<Ev>& out) {
  Status s;
  for (auto it = out.rbegin(); it != out.rend(); ++it) {
    if (it->ch != "SEXTANT_STATUS") continue;
    sextant::daemon_status_t m;
    if (!decode(it->d, m)) continue;
    s.present = true;
    for (const auto& c : m.channels)
      if (c.subscribed) {
        s.dropped += c.dropped;
        s.decode_errors += c.decode_errors;
      }
    s.detail = m.detail;
    s.last_error = m.last_error;
    std::size_t i = 0;
    while (i < m.detail.size()) {
      const std::size_t sp = std::min(m.detail.find(' ', i), m.detail.size());
      const std::string tok = m.detail.substr(i, sp - i);
      const std::size_t eq = tok.find('=');
      if (eq != std::string::npos) s.kv[tok.substr(0, eq)] = std::atof(tok.c_str() + eq + 1);
      i = sp + 1;
    }
    break;
  }
  return s;
}

// The daemon reported something the clean run did not.
bool reported(const Status& s, const Status& clean) {
  if (s.dropped > clean.dropped || s.decode_errors > clean.decode_errors) return true;
  if (!s.last_error.empty() && s.last_error != clean.last_error) return true;
  for (const auto& [k, v] : s.kv) {
    const bool rejection =
        k.rfind("bad_", 0) == 0 || k == "time_jumps" || k.find("no_pose") != std::string::npos ||
        k.find("duplicate") != std::string::npos || k.find("gate") != std::string::npos ||
        k.find("reject") != std::string::npos || k.find("fallback") != std::string::npos ||
        k.find("invalid") != std::string::npos;
    if (!rejection) continue;
    const auto c = clean.kv.find(k);
    if (v > (c == clean.kv.end() ? 0.0 : c->second)) return true;
  }
  return false;
}

bool finite_all(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// "" or the first published output with a non-finite field.
std::string nonfinite_output(const std::vector<Ev>& out) {
  for (const Ev& e : out) {
    bool ok = true;
    if (e.ch == "ICP_POSE") {
      sextant::pose2d_t m;
      ok = decode(e.d, m) && std::isfinite(m.x) && std::isfinite(m.y) && std::isfinite(m.theta) &&
           finite_all(m.cov, 9);
    } else if (e.ch == "ODOMETRY") {
      sextant::odometry2d_t m;
      ok = decode(e.d, m) && std::isfinite(m.x) && std::isfinite(m.y) && std::isfinite(m.theta) &&
           std::isfinite(m.v) && std::isfinite(m.omega) && finite_all(m.cov, 9);
    } else if (e.ch == "ICP_MOTION") {
      sextant::scan_registration_t m;
      ok = decode(e.d, m) && finite_all(m.translation, 3) && finite_all(m.orientation, 4) &&
           finite_all(m.cov, 36) && std::isfinite(m.inlier_ratio) && std::isfinite(m.rmse);
    } else if (e.ch == "MAP_GRID") {
      sextant::occupancy_grid_t m;
      ok = decode(e.d, m) && std::isfinite(m.resolution) && std::isfinite(m.origin_x) &&
           std::isfinite(m.origin_y);
    } else {
      continue;
    }
    if (!ok)
      return e.ch + " at log time " + std::to_string(e.ts) +
             " has a non-finite field (or does not decode)";
  }
  return "";
}

template <class M>
bool last_of(const std::vector<Ev>& out, const std::string& ch, M& m) {
  for (auto it = out.rbegin(); it != out.rend(); ++it)
    if (it->ch == ch && decode(it->d, m)) return true;
  return false;
}

double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * M_PI)); }

double map_agreement(const std::string& a, const std::string& b, std::string& err) {
  sextant::map_io::GridMap ma, mb;
  sextant::map_tools::GridComparison c;
  err = sextant::map_io::read_ros_map(a, ma);
  if (err.empty()) err = sextant::map_io::read_ros_map(b, mb);
  if (err.empty()) err = sextant::map_tools::compare_grids(ma, mb, c);
  return err.empty() ? c.agreement() : 0.0;
}

// ---------------------------------------------------------------- the daemons

struct Target {
  std::string name;
  std::vector<std::string> args;  // executable and fixed parameters
  bool snapshot = false;          // gets --snapshot_dir <dir>/snap
  std::vector<Ev> clean_in;
  std::vector<std::string> fault_channels;
  // "" when the run's result is within tolerance of the clean one.
  std::function<std::string(const std::string& dir, const std::vector<Ev>& out)> compare;
  std::string clean_dir;
  std::vector<Ev> clean_out;
  Status clean_status;
  double clean_wall_s = 0.0;
  double timeout_s() const { return std::max(30.0, 20.0 * clean_wall_s); }
  std::vector<std::string> argv(const std::string& in, const std::string& dir) const {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--replay_in", in, "--replay_out", dir + "/out.lcm"});
    if (snapshot) a.insert(a.end(), {"--snapshot_dir", dir + "/snap"});
    return a;
  }
};

struct Row {
  std::string name;
  int trials = 0, crashes = 0, hangs = 0, silent_wrong = 0, reported = 0;
  std::vector<std::string> notes;  // what went wrong, for the failure message
};

// ---------------------------------------------------------------- mutations

enum class Fault { kBitFlip, kTruncate, kLength, kAbsurd, kTime };
const char* fault_name(Fault f) {
  switch (f) {
    case Fault::kBitFlip:
      return "payload bit flips";
    case Fault::kTruncate:
      return "payload truncation";
    case Fault::kLength:
      return "length / count fields";
    case Fault::kAbsurd:
      return "non-finite / absurd values";
    case Fault::kTime:
      return "time faults";
  }
  return "";
}

void put_be32(std::vector<std::uint8_t>& d, std::size_t at, std::int32_t v) {
  if (at + 4 > d.size()) return;
  const auto u = static_cast<std::uint32_t>(v);
  for (int k = 0; k < 4; ++k) d[at + k] = static_cast<std::uint8_t>(u >> (24 - 8 * k));
}
std::int32_t get_be32(const std::vector<std::uint8_t>& d, std::size_t at) {
  std::uint32_t u = 0;
  for (int k = 0; k < 4; ++k) u = (u << 8) | d[at + k];
  return static_cast<std::int32_t>(u);
}
void put_be64(std::vector<std::uint8_t>& d, std::size_t at, std::int64_t v) {
  const auto u = static_cast<std::uint64_t>(v);
  for (int k = 0; k < 8; ++k) d[at + k] = static_cast<std::uint8_t>(u >> (56 - 8 * k));
}
std::int64_t get_be64(const std::vector<std::uint8_t>& d, std::size_t at) {
  std::uint64_t u = 0;
  for (int k = 0; k < 8; ++k) u = (u << 8) | d[at + k];
  return static_cast<std::int64_t>(u);
}

using Rng = std::mt19937_64;
std::size_t pick(Rng& rng, std::size_t n) { return static_cast<std::size_t>(rng() % n); }

double absurd_double(Rng& rng) {
  const double v[] = {std::numeric_limits<double>::quiet_NaN(),
                      std::numeric_limits<double>::infinity(),
                      -std::numeric_limits<double>::infinity(),
                      1e300,
                      -1e300,
                      1e10};
  return v[pick(rng, 6)];
}

// Mutates event `i` of `events` (may insert or change others for time faults). Returns a
// one-line description.
std::string mutate(Fault f, std::vector<Ev>& events, std::size_t i, Rng& rng) {
  Ev& e = events[i];
  std::vector<std::uint8_t>& d = e.d;
  char buf[160];
  switch (f) {
    case Fault::kBitFlip: {
      const int bits = 1 + static_cast<int>(pick(rng, 3));
      for (int b = 0; b < bits; ++b) {
        const std::size_t pos = pick(rng, d.size() * 8);
        d[pos / 8] = static_cast<std::uint8_t>(d[pos / 8] ^ (1u << (pos % 8)));
      }
      std::snprintf(buf, sizeof buf, "%d bits flipped", bits);
      return buf;
    }
    case Fault::kTruncate: {
      const std::size_t n = pick(rng, d.size());
      d.resize(n);
      std::snprintf(buf, sizeof buf, "truncated to %zu bytes", n);
      return buf;
    }
    case Fault::kLength: {
      // Offsets: fingerprint 8, utime 8, then the frame string's int32 length.
      std::vector<std::size_t> at = {16};
      if (e.ch == "LIDAR_FRONT") {
        const std::size_t frame = static_cast<std::size_t>(get_be32(d, 16));
        const std::size_t nranges_at = 8 + 8 + 4 + frame + 16;
        const std::size_t n = static_cast<std::size_t>(get_be32(d, nranges_at));
        at.push_back(nranges_at);
        at.push_back(nranges_at + 4 + 4 * n);
        at.push_back(nranges_at);  // the beam count twice as often
      }
      const std::size_t where = at[pick(rng, at.size())];
      const std::int32_t old = get_be32(d, where);
      const std::int32_t values[] = {-1,
                                     std::numeric_limits<std::int32_t>::min(),
                                     std::numeric_limits<std::int32_t>::max(),
                                     1 << 24,
                                     0,
                                     old + 1,
                                     old - 1};
      const std::int32_t v = values[pick(rng, 7)];
      put_be32(d, where, v);
      std::snprintf(buf, sizeof buf, "int32 at byte %zu: %d -> %d", where, old, v);
      return buf;
    }
    case Fault::kAbsurd: {
      if (e.ch == "LIDAR_FRONT") {
        sextant::laser_scan_t m;
        if (!decode(d, m) || m.ranges.empty()) return "not a scan";
        const float fv[] = {std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(),
                            -1.0f,
                            1e30f,
                            0.0f};
        const std::size_t what = pick(rng, 5);
        if (what <= 1) {
          const std::size_t k = 1 + pick(rng, 20);
          for (std::size_t j = 0; j < k; ++j)
            m.ranges[pick(rng, m.ranges.size())] = fv[pick(rng, 6)];
        } else if (what == 2) {
          // Only values no scanner has: -1 or 0 rad would be a valid scan pointing elsewhere.
          const float am[] = {std::numeric_limits<float>::quiet_NaN(),
                              std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(), 1e30f};
          m.angle_min = am[pick(rng, 4)];
        } else if (what == 3) {
          const float inc[] = {std::numeric_limits<float>::quiet_NaN(), 0.0f, 1e30f, -1e-30f};
          m.angle_increment = inc[pick(rng, 4)];
        } else {
          const float rm[] = {std::numeric_limits<float>::quiet_NaN(), -1.0f, 0.0f, 1e30f};
          (pick(rng, 2) == 0 ? m.range_max : m.range_min) = rm[pick(rng, 4)];
        }
        d = encode(m);
        std::snprintf(buf, sizeof buf, "scan field %zu made absurd", what);
        return buf;
      }
      if (e.ch == "POSE_RECORDED") {
        sextant::pose2d_t m;
        if (!decode(d, m)) return "not a pose";
        double* f[] = {&m.x, &m.y, &m.theta, &m.cov[0], &m.cov[8]};
        *f[pick(rng, 5)] = absurd_double(rng);
        d = encode(m);
        return "pose field made absurd";
      }
      if (e.ch == "ODOMETRY") {
        sextant::odometry2d_t m;
        if (!decode(d, m)) return "not odometry";
        double* f[] = {&m.x, &m.y, &m.theta, &m.v, &m.omega, &m.cov[0]};
        *f[pick(rng, 6)] = absurd_double(rng);
        d = encode(m);
        return "odometry field made absurd";
      }
      if (e.ch == "WHEEL_TICKS") {
        sextant::wheel_ticks_t m;
        if (!decode(d, m)) return "not ticks";
        const std::size_t what = pick(rng, 3);
        const std::int64_t big[] = {std::numeric_limits<std::int64_t>::max(),
                                    std::numeric_limits<std::int64_t>::min(), 1'000'000'000'000'000,
                                    m.left + 1'000'000};
        if (what == 0) m.left = big[pick(rng, 4)];
        if (what == 1) m.right = big[pick(rng, 4)];
        if (what == 2) {
          const std::int8_t bits[] = {0, -1, 65, 127};
          m.counter_bits = bits[pick(rng, 4)];
        }
        d = encode(m);
        return "encoder field made absurd";
      }
      if (e.ch == "IMU") {
        sextant::imu_rates_t m;
        if (!decode(d, m)) return "not imu";
        m.gyro[pick(rng, 3)] = absurd_double(rng);
        d = encode(m);
        return "gyro made absurd";
      }
      return "no absurd value for " + e.ch;
    }
    case Fault::kTime: {
      const std::int64_t t = get_be64(d, 8);
      const std::size_t what = pick(rng, 9);
      const std::int64_t to[] = {t + 1'000'000'000'000,
                                 t - 1'000'000'000'000,
                                 std::numeric_limits<std::int64_t>::max(),
                                 std::numeric_limits<std::int64_t>::min(),
                                 0,
                                 t - 2'000'000,
                                 t + 5'000'000};
      if (what < 7) {
        put_be64(d, 8, to[what]);
        std::snprintf(buf, sizeof buf, "utime %lld -> %lld", static_cast<long long>(t),
                      static_cast<long long>(to[what]));
        return buf;
      }
      if (what == 7) {
        const Ev copy = e;
        events.insert(events.begin() + static_cast<std::ptrdiff_t>(i) + 1, copy);
        return "duplicated";
      }
      const std::string ch = e.ch;
      for (std::size_t j = i; j < events.size(); ++j)
        if (events[j].ch == ch) put_be64(events[j].d, 8, get_be64(events[j].d, 8) + 3'600'000'000);
      return "clock step +1 h on " + ch + " from here on";
    }
  }
  return "";
}

// ---------------------------------------------------------------- one trial

void judge(const Target& t, const std::string& dir, const Proc& p, const std::string& what,
           Row& row) {
  ++row.trials;
  if (p.kind == Proc::Kind::kHung) {
    ++row.hangs;
    row.notes.push_back(t.name + " hang (" + what + ")");
    return;
  }
  if (p.kind == Proc::Kind::kSignaled || p.code != 0) {
    ++row.crashes;
    row.notes.push_back(t.name + " crash: " +
                        (p.kind == Proc::Kind::kSignaled ? "signal " + std::to_string(p.signal)
                                                         : "exit " + std::to_string(p.code)) +
                        " (" + what +
                        "): " + p.err.substr(p.err.size() > 600 ? p.err.size() - 600 : 0));
    return;
  }
  const std::vector<Ev> out = read_log(dir + "/out.lcm");
  const Status s = final_status(out);
  const bool rep = s.present && reported(s, t.clean_status);
  if (rep) ++row.reported;
  std::string wrong = nonfinite_output(out);
  if (wrong.empty() && !s.present) wrong = "no final status";
  if (wrong.empty()) {
    const std::string off = t.compare(dir, out);
    if (!off.empty() && !rep) wrong = off + ", and the status reports nothing";
  }
  if (!wrong.empty()) {
    ++row.silent_wrong;
    row.notes.push_back(t.name + " silent wrong output (" + what + "): " + wrong);
  }
}

std::string fresh_dir(const std::string& d) {
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool has_temporaries(const std::string& dir, std::string& which) {
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp.") != std::string::npos || n == "restore.next" || n == "restore.prev") {
      which = e.path().string();
      return true;
    }
  }
  return false;
}

bool prepare(Target& t, const std::string& dir) {
  t.clean_dir = fresh_dir(dir);
  write_log(dir + "/in.lcm", t.clean_in);
  const Proc p = run(t.argv(dir + "/in.lcm", dir), dir + "/err.txt", 600);
  EXPECT_TRUE(p.kind == Proc::Kind::kExited && p.code == 0) << t.name << " clean run: " << p.err;
  t.clean_wall_s = p.wall_s;
  t.clean_out = read_log(dir + "/out.lcm");
  t.clean_status = final_status(t.clean_out);
  EXPECT_TRUE(t.clean_status.present) << t.name;
  EXPECT_EQ(nonfinite_output(t.clean_out), "") << t.name;
  EXPECT_EQ(t.compare(dir, t.clean_out), "") << t.name << ": the clean run against itself";
  return p.kind == Proc::Kind::kExited && p.code == 0 && t.clean_status.present;
}

}  // namespace

TEST(FaultCampaign, DaemonsSurviveHostileInputsWithoutSilentWrongOutputs) {
  for (const char* exe : {SEXTANT_MAPPER_EXE, SEXTANT_ICP_EXE, SEXTANT_ODOMETRY_EXE,
                          SEXTANT_LOG_CONVERT_EXE, SEXTANT_SIM_EXE})
    ASSERT_TRUE(fs::exists(exe)) << "missing executable " << exe;
  const std::string corrected = kData + "/radish/intel-corrected.log.gz";
  const std::string raw = kData + "/radish/intel.clf.bz2";
  for (const std::string& f : {corrected, raw})
    if (!fs::exists(f)) GTEST_SKIP() << "missing " << f;
  const auto t_begin = std::chrono::steady_clock::now();
  const std::string work = fresh_dir(kOut + "/campaign");

  // Inputs.
  ASSERT_EQ(
      run({SEXTANT_LOG_CONVERT_EXE, "--pose-frame", "map", "--channels",
           "LIDAR_FRONT,POSE_RECORDED", "--end", "1200", corrected, work + "/intel_corrected.lcm"},
          work + "/convert1.txt", 120)
          .code,
      0);
  ASSERT_EQ(run({SEXTANT_LOG_CONVERT_EXE, "--odometry-source", "laser", "--channels",
                 "LIDAR_FRONT,ODOMETRY", "--end", "60", raw, work + "/intel_raw.lcm"},
                work + "/convert2.txt", 120)
                .code,
            0);
  ASSERT_EQ(run({SEXTANT_SIM_EXE, "--out", work + "/sim.lcm", "--wheel-ticks", "--gyro",
                 "--duration", "20", "--beams", "8", "--quiet", "--seed", "7"},
                work + "/sim.txt", 120)
                .code,
            0);

  std::vector<Target> targets(3);
  Target& mapper = targets[0];
  mapper.name = "mapper";
  mapper.args = {SEXTANT_MAPPER_EXE,
                 "--no_return_free_range",
                 "0",
                 "--origin_x",
                 "-55",
                 "--origin_y",
                 "-55",
                 "--width",
                 "1050",
                 "--height",
                 "950",
                 "--resolution",
                 "0.1",
                 "--publish_period",
                 "60",
                 "--snapshot_period",
                 "3600"};
  mapper.snapshot = true;
  mapper.clean_in = read_log(work + "/intel_corrected.lcm");
  mapper.fault_channels = {"LIDAR_FRONT", "POSE_RECORDED"};
  mapper.compare = [&mapper](const std::string& dir, const std::vector<Ev>&) -> std::string {
    std::string err;
    const double a =
        map_agreement(dir + "/snap/map.yaml", mapper.clean_dir + "/snap/map.yaml", err);
    if (!err.empty()) return "final map: " + err;
    if (a < 0.99) return "final map agrees " + std::to_string(a) + " with the clean one";
    return "";
  };
  Target& icp = targets[1];
  icp.name = "icp-odometry";
  icp.args = {SEXTANT_ICP_EXE};
  icp.clean_in = read_log(work + "/intel_raw.lcm");
  icp.fault_channels = {"LIDAR_FRONT", "ODOMETRY"};
  icp.compare = [&icp](const std::string&, const std::vector<Ev>& out) -> std::string {
    sextant::pose2d_t a, b;
    if (!last_of(out, "ICP_POSE", a)) return "no ICP_POSE";
    if (!last_of(icp.clean_out, "ICP_POSE", b)) return "clean run has no ICP_POSE";
    const double dp = std::hypot(a.x - b.x, a.y - b.y), dt = angle_diff(a.theta, b.theta);
    if (dp > 0.5 || dt > 0.1)
      return "final ICP_POSE " + std::to_string(dp) + " m, " + std::to_string(dt) +
             " rad from the clean one";
    return "";
  };
  Target& odom = targets[2];
  odom.name = "odometry";
  odom.args = {SEXTANT_ODOMETRY_EXE};
  odom.clean_in = read_log(work + "/sim.lcm");
  odom.fault_channels = {"WHEEL_TICKS", "IMU"};
  odom.compare = [&odom](const std::string&, const std::vector<Ev>& out) -> std::string {
    sextant::odometry2d_t a, b;
    if (!last_of(out, "ODOMETRY", a)) return "no ODOMETRY";
    if (!last_of(odom.clean_out, "ODOMETRY", b)) return "clean run has no ODOMETRY";
    const double dp = std::hypot(a.x - b.x, a.y - b.y), dt = angle_diff(a.theta, b.theta);
    if (dp > 0.05 || dt > 0.02)
      return "final ODOMETRY " + std::to_string(dp) + " m, " + std::to_string(dt) +
             " rad from the clean one";
    return "";
  };
  for (Target& t : targets) {
    std::size_t n = 0;
    for (const Ev& e : t.clean_in)
      n += std::find(t.fault_channels.begin(), t.fault_channels.end(), e.ch) !=
                   t.fault_channels.end()
               ? 1
               : 0;
    ASSERT_GT(n, 100u) << t.name << ": the input has too few events on its fault channels";
    ASSERT_TRUE(prepare(t, work + "/" + t.name + "_clean")) << t.name;
    std::printf("%s: clean run %.2f s on %zu input events\n", t.name.c_str(), t.clean_wall_s,
                t.clean_in.size());
  }

  const int trials = trials_per_class();
  std::vector<Row> rows;
  for (const Fault f :
       {Fault::kBitFlip, Fault::kTruncate, Fault::kLength, Fault::kAbsurd, Fault::kTime}) {
    Row row;
    row.name = fault_name(f);
    for (std::size_t ti = 0; ti < targets.size(); ++ti) {
      const Target& t = targets[ti];
      std::vector<std::size_t> candidates;
      for (std::size_t i = 0; i < t.clean_in.size(); ++i)
        if (std::find(t.fault_channels.begin(), t.fault_channels.end(), t.clean_in[i].ch) !=
            t.fault_channels.end())
          candidates.push_back(i);
      for (int k = 0; k < trials; ++k) {
        Rng rng(kSeed ^ (static_cast<std::uint64_t>(f) << 40) ^ (ti << 32) ^
                static_cast<std::uint64_t>(k));
        std::vector<Ev> in = t.clean_in;
        const int faults = 1 + static_cast<int>(pick(rng, 3));
        std::vector<std::size_t> chosen;
        for (int j = 0; j < faults; ++j) chosen.push_back(candidates[pick(rng, candidates.size())]);
        std::sort(chosen.begin(), chosen.end());
        chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
        std::string what;
        // From the last: a duplicate inserted at i does not move the earlier indices.
        for (auto it = chosen.rbegin(); it != chosen.rend(); ++it)
          what += in[*it].ch + "#" + std::to_string(*it) + " " + mutate(f, in, *it, rng) + "; ";
        const std::string dir =
            fresh_dir(work + "/" + t.name + "_" + std::to_string(static_cast<int>(f)) + "_" +
                      std::to_string(k));
        write_log(dir + "/in.lcm", in);
        judge(t, dir, run(t.argv(dir + "/in.lcm", dir), dir + "/err.txt", t.timeout_s()), what,
              row);
      }
    }
    rows.push_back(row);
  }

  // Corrupt snapshot files, then a restart on the whole log.
  {
    Row row;
    row.name = "corrupt snapshot / map files";
    const std::vector<Ev>& full = mapper.clean_in;
    const std::vector<Ev> first(full.begin(),
                                full.begin() + static_cast<std::ptrdiff_t>(full.size() / 2));
    const std::string base = fresh_dir(work + "/snapshot_base");
    write_log(base + "/first.lcm", first);
    ASSERT_EQ(
        run(mapper.argv(base + "/first.lcm", base), base + "/err.txt", mapper.timeout_s()).code, 0);
    ASSERT_TRUE(fs::exists(base + "/snap/restore/manifest"));
    const std::vector<std::string> restore_files = {"restore/grid.pgm", "restore/grid.yaml",
                                                    "restore/manifest"};
    const std::vector<std::string> people_files = {"map.pgm", "map.yaml", "map_view.pgm",
                                                   "map.png"};
    const int n = std::max(8, 2 * trials);
    for (int k = 0; k < n; ++k) {
      Rng rng(kSeed ^ (0x5eedULL << 40) ^ static_cast<std::uint64_t>(k));
      const bool restore_file = k % 4 != 3;
      const std::string file = restore_file ? restore_files[pick(rng, restore_files.size())]
                                            : people_files[pick(rng, people_files.size())];
      const std::string dir = fresh_dir(work + "/snapshot_" + std::to_string(k));
      fs::copy(base + "/snap", dir + "/snap", fs::copy_options::recursive);
      const std::string path = dir + "/snap/" + file;
      std::string bytes = read_all(path);
      const std::size_t how = pick(rng, 5);
      if (how == 0) {
        for (int b = 0; b < 1 + static_cast<int>(pick(rng, 3)); ++b) {
          const std::size_t pos = pick(rng, bytes.size() * 8);
          bytes[pos / 8] = static_cast<char>(bytes[pos / 8] ^ (1 << (pos % 8)));
        }
      } else if (how == 1) {
        bytes.resize(pick(rng, bytes.size()));
      } else if (how == 2) {
        bytes.clear();
      } else if (how == 3) {
        bytes += "garbage";
      }
      if (how == 4) {
        fs::remove(path);
      } else {
        std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
      }
      const char* hows[] = {"bit flips", "truncated", "emptied", "extended", "deleted"};
      const std::string what = file + " " + hows[how];
      const Proc p = run(mapper.argv(work + "/intel_corrected.lcm", dir), dir + "/err.txt",
                         mapper.timeout_s());
      ++row.trials;
      if (p.kind == Proc::Kind::kHung) {
        ++row.hangs;
        row.notes.push_back("mapper hang (" + what + ")");
        continue;
      }
      if (p.kind == Proc::Kind::kSignaled || p.code != 0) {
        ++row.crashes;
        row.notes.push_back("mapper crash (" + what + "): " + p.err);
        continue;
      }
      const Status s = final_status(read_log(dir + "/out.lcm"));
      std::string wrong;
      if (restore_file) {
        if (s.detail.find("restore=refused") == std::string::npos || s.last_error.empty())
          wrong = "a damaged " + file + " was not refused: " + s.detail + " / " + s.last_error;
        else
          ++row.reported;
      } else {
        std::string err;
        const double a =
            map_agreement(dir + "/snap/map.yaml", mapper.clean_dir + "/snap/map.yaml", err);
        if (s.detail.find("restore=restored") == std::string::npos)
          wrong = "the intact snapshot was not restored: " + s.detail + " / " + s.last_error;
        else if (!err.empty() || a < 0.999)
          wrong = "final map agrees " + std::to_string(a) + " with an uninterrupted run " + err;
      }
      if (!wrong.empty()) {
        ++row.silent_wrong;
        row.notes.push_back("mapper silent wrong output (" + what + "): " + wrong);
      }
    }
    rows.push_back(row);
  }

  // kill -9 at seeded points of a replay, then a restart to the end.
  {
    Row row;
    row.name = "kill -9 + restart (mapper)";
    Target t = mapper;
    // A snapshot every 30 s of log time: 40 saves in the replay, so kills land in and between
    // saves.
    *std::find(t.args.begin(), t.args.end(), std::string("3600")) = "30";
    const std::string ref = fresh_dir(work + "/kill_reference");
    const Proc pr =
        run(t.argv(work + "/intel_corrected.lcm", ref), ref + "/err.txt", t.timeout_s());
    ASSERT_EQ(pr.code, 0) << pr.err;
    const double wall = pr.wall_s;
    int kills = 0, attempts = 0, kills_in_saves = 0;
    Rng rng(kSeed ^ (0x4b111ULL << 40));
    double scale = 1.0;
    while (kills < 10 && attempts < 40) {
      ++attempts;
      const double at = scale * wall * std::uniform_real_distribution<double>(0.05, 0.9)(rng);
      const std::string dir = fresh_dir(work + "/kill_" + std::to_string(attempts));
      const pid_t pid =
          spawn_child_process(t.argv(work + "/intel_corrected.lcm", dir), dir + "/killed.txt");
      std::this_thread::sleep_for(std::chrono::duration<double>(at));
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid) {
        scale *= 0.7;  // finished before the kill point: try earlier points
        continue;
      }
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      ++kills;
      // A kill between the two renames of the fallback commit leaves restore.prev/, which the
      // restart finishes (verified_snapshot.cpp): that snapshot is committed too.
      const bool committed = fs::exists(dir + "/snap/restore/manifest") ||
                             fs::exists(dir + "/snap/restore.prev/manifest");
      std::string temp;
      if (has_temporaries(dir + "/snap", temp)) ++kills_in_saves;
      char what[96];
      std::snprintf(what, sizeof what, "killed %.3f s into a %.3f s replay", at, wall);
      const Proc p =
          run(t.argv(work + "/intel_corrected.lcm", dir), dir + "/err.txt", t.timeout_s());
      ++row.trials;
      if (p.kind == Proc::Kind::kHung) {
        ++row.hangs;
        row.notes.push_back(std::string("mapper restart hang (") + what + ")");
        continue;
      }
      if (p.kind == Proc::Kind::kSignaled || p.code != 0) {
        ++row.crashes;
        row.notes.push_back(std::string("mapper restart crash (") + what + "): " + p.err);
        continue;
      }
      const Status s = final_status(read_log(dir + "/out.lcm"));
      std::string wrong;
      const std::string want = committed ? "restore=restored" : "restore=absent";
      std::string err;
      const double a = map_agreement(dir + "/snap/map.yaml", ref + "/snap/map.yaml", err);
      if (s.detail.find(want) == std::string::npos)
        wrong = "the snapshot on disk did not load (want " + want + "): " + s.detail + " / " +
                s.last_error;
      else if (has_temporaries(dir + "/snap", temp))
        wrong = "temporary file survived the restart: " + temp;
      else if (!err.empty() || a < 0.999)
        wrong = "final map agrees " + std::to_string(a) + " with an uninterrupted run " + err;
      if (committed) ++row.reported;
      if (!wrong.empty()) {
        ++row.silent_wrong;
        row.notes.push_back(std::string("mapper silent wrong output (") + what + "): " + wrong);
      }
    }
    EXPECT_GE(kills, 10) << "could not kill the mapper mid-replay 10 times";
    std::printf("kill -9: %d kills, %d of them left temporaries of an unfinished save behind\n",
                kills, kills_in_saves);
    rows.push_back(row);
  }

  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  std::printf("\nfault campaign, seed %llu, %d trials per daemon and payload/time class, %.0f s\n",
              static_cast<unsigned long long>(kSeed), trials, total_s);
  std::printf("%-30s %7s %8s %6s %13s %9s\n", "fault class", "trials", "crashes", "hangs",
              "silent wrong", "reported");
  int all_trials = 0;
  for (const Row& r : rows) {
    std::printf("%-30s %7d %8d %6d %13d %9d\n", r.name.c_str(), r.trials, r.crashes, r.hangs,
                r.silent_wrong, r.reported);
    all_trials += r.trials;
  }
  std::printf(
      "(reported: trials where the daemon's status flagged the fault; kill -9: restarts that "
      "restored a "
      "committed snapshot)\n");
  std::fflush(stdout);
  for (const Row& r : rows) {
    EXPECT_EQ(r.crashes, 0) << r.name;
    EXPECT_EQ(r.hangs, 0) << r.name;
    EXPECT_EQ(r.silent_wrong, 0) << r.name;
    for (const std::string& n : r.notes) ADD_FAILURE() << r.name << ": " << n;
  }
  EXPECT_GT(all_trials, 0);
}
