// Fault campaign: hostile inputs through the real daemon executables in lockstep replay, seeded
// and bounded, with one table of fault class, trials, crashes, hangs and silent wrong outputs
// (target 0 / 0 / 0, asserted).
//
// Daemons and inputs (real data where the daemon takes a recorded log):
//   mapper        the Intel corrected log's first 1200 s (LIDAR_FRONT + POSE_RECORDED)
//   icp-odometry  the raw Intel log's first 60 s (LIDAR_FRONT + ODOMETRY from the laser lines)
//   odometry      20 s of the simulator's wheel encoders and gyro (WHEEL_TICKS + IMU)
//   localizer     the raw Intel log's first 100 s, converted as for icp-odometry, on the
//                 mapper's clean map (its map_view.yaml/.pgm), started at the corrected log's first
//                 scan (found in the raw log by its ranges) from that scan's corrected pose; 2000
//                 particles
//   tracker       course w2/training6 (91 PNG frames on CAMERA) with the colour model
//                 sextant-train-color learns from the project's training6 regions
// Each trial mutates 1-3 events of the clean input chosen by a seeded generator (localizer: from
// 2 s before its start), runs the daemon on it and compares with the clean run:
//   bit flips        1-3 random bits of the payload
//   truncation       the payload cut at a random length
//   length fields    a string length or array count (laser_scan_t nranges / nintensities,
//                    image_t width / height / row_stride / size, every type's frame) set to -1,
//                    INT32_MIN, INT32_MAX, 2^24, 0 or one off
//   absurd values    a decoded, valid payload with NaN, +-Inf, 1e300, 1e30, negative ranges,
//                    zero or huge angle steps, huge encoder counts, impossible counter widths,
//                    image sizes 0 / -1 / INT32_MIN / INT32_MAX / 2^20 / 2^16, strides -1 / 1 /
//                    7 / INT32_MAX, encodings 0 / -1 / 99 / MONO8 / RGB8 / JPEG over PNG bytes,
//                    the PNG bytes replaced by noise or removed
//   time faults      utime moved +-1e6 s, to INT64_MAX / INT64_MIN / 0, 2 s back, 5 s ahead,
//                    a duplicated event, or a clock step of +1 h for the rest of one channel
//   corrupt snapshot the mapper's committed snapshot (restore/) or its map files for people,
//                    bit-flipped, truncated, deleted, emptied or extended, then a restart
//   corrupt map      the localizer's map: PGM header or raster bits flipped, truncated, emptied,
//                    extended, deleted, a P2 header of 16384 x 16384 over 64 bytes, a symlink to
//                    /dev/zero, a FIFO; YAML truncated, emptied, deleted, or one field set to a
//                    value the format or the localizer refuses (resolution 0 / -0.1 / nan / 1e-320
//                    / abc, origin with nan / 1e308 / two elements / yaw 0.5, negate 2,
//                    occupied_thresh 1.5, free_thresh above occupied_thresh, mode bogus, image
//                    /dev/zero / a missing file / a directory); each of the 12 kinds of damage
//                    and each of the 16 field values at least once
//   corrupt model    the tracker's colour model: bits flipped, truncated, emptied, deleted,
//                    extended, threshold nan / inf / abc / 1e999, ball_components 0 / -1 / 1e6 /
//                    2^31 / 1.5, a weight 0 / -0.5 / 2 / nan, a covariance not positive definite,
//                    color_space lab, version 2, a symlink to /dev/zero, a FIFO; each of the 26
//                    kinds (every value listed is one) at least once
//   kill -9          the mapper killed at seeded points of a replay, then restarted to the end
// Outcomes:
//   crash   the daemon died on a signal or exited non-zero (a sanitizer report exits 1); for the
//           corrupt map / model classes exit 2 (a configuration error) is the expected refusal
//   hang    it did not finish within max(30 s, 20 x the clean run's wall time); killed
//   silent wrong output, per class:
//     payload and time faults, every daemon: a published pose/odometry/registration/grid/
//       estimate/particle/track/detection field is not finite; or no final status
//     payload and time faults, mapper / icp-odometry / odometry: the result is off the clean
//       run's (mapper: the final map's cell agreement < 0.99; icp-odometry: final ICP_POSE
//       > 0.5 m or 0.1 rad away; odometry: final ODOMETRY > 0.05 m or 0.02 rad away) while the
//       status reports nothing (no input dropped or undecodable beyond the clean run, no time
//       jump, no last_error, no rejection counter of the detail - bad_*, no_pose, duplicate_*,
//       gated, rejected, fallback, and the daemon's own counters below - above the clean run's)
//     payload and time faults, localizer: any POSE_ESTIMATE more than 10 s of log time after the
//       last mutated message more than 0.25 m or 0.1 rad from the clean run's estimate of the
//       same scan (whatever the status says: it must have recovered); or fewer than 90 % of the
//       clean run's estimates after that time while the status reports nothing (its counters:
//       drops, odometry_implausible, odometry_rebased, scans_bad_geometry, estimates_nonfinite,
//       scans_no_beams, scans_rejected). Between the fault and the 10 s any finite estimate goes
//     payload and time faults, tracker: BALL_DETECTIONS of a frame that was not mutated not
//       byte-identical to the clean run's (detection is per frame); or a BALL_TRACK more than 1 s
//       after the last mutated frame with another status than the clean run's at that frame, or
//       (confirmed or coasting) more than 2 px away (whatever the status says); or fewer than
//       90 % of the clean run's tracks after that time while the status reports nothing (its
//       counters: bad_*, oversize, decode_failed, backwards)
//     corrupt snapshot: a damaged restore/ file not refused (restore=refused and a last_error),
//       or, for damaged files for people, the restart not restoring or its final map agreeing
//       < 0.999 with an uninterrupted run
//     corrupt map: refused (exit 2) without naming the damaged file; or it ran although the map
//       as read is not the clean one (geometry, or more cells differing than raster bits were
//       flipped: pixel values are the only damage no reader can see), or ran with a non-finite
//       output or a final POSE_ESTIMATE 0.25 m / 0.1 rad off the clean run's; a header flip
//       that leaves another valid PGM header for the raster (maxval 254) is such a change of
//       values too: then the map must read with that header's size and the run be finite
//     corrupt model: refused (exit 2) without naming the damaged file; or it ran on a model that
//       an independent check of the format (same keywords and counts as the clean file, every
//       number finite, weights > 0 summing to 1 within 1e-6, covariances positive definite)
//       finds invalid, or ran with a non-finite output or no final status
//     kill -9: the restart refusing the snapshot on disk (it must load: restore=restored, or
//       absent if no save had been committed), a temporary file (.<name>.tmp.*, restore.next/.prev)
//       left after the restart, or the final map agreeing < 0.999 with an uninterrupted run
// The clean localizer and tracker runs are checked first (against the corrected log's poses; the
// ball in every training6 frame), so that "back on the clean run" means back on a right answer.
// Trials per daemon and payload/time class: 6 (2 under sanitizers), or SEXTANT_FAULT_TRIALS;
// corrupt snapshot max(8, 2 x that); corrupt map max(28, 2 x that); corrupt model max(26, 2 x
// that); kill -9 always 10 kills.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <lcm/eventlog.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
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
#include <set>
#include <sextant/ball_detections_t.hpp>
#include <sextant/daemon_status_t.hpp>
#include <sextant/image_t.hpp>
#include <sextant/imu_rates_t.hpp>
#include <sextant/io/ros_map.hpp>
#include <sextant/laser_scan_t.hpp>
#include <sextant/occupancy_grid_t.hpp>
#include <sextant/odometry2d_t.hpp>
#include <sextant/particle_set_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/scan_registration_t.hpp>
#include <sextant/track_state_t.hpp>
#include <sextant/wheel_ticks_t.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../common/child_process.hpp"
#include "sextant/map_tools/grid_compare.hpp"

namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kSeed = 20251222;
// Localizer and tracker: how long after the last mutated message the output must be back on the
// clean run's, and how close.
constexpr std::int64_t kLocalizerSettleUs = 10'000'000;  // 10 s of log time, ~50 scans
constexpr double kLocalizerTolM = 0.25, kLocalizerTolRad = 0.1;
constexpr std::int64_t kTrackerSettleUs = 1'000'000;  // 1 s, 30 frames
constexpr double kTrackerTolPx = 2.0;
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

// CPU seconds (user + system) of the daemons' processes by executable name: the campaign's cost
// without the waits of a loaded machine.
std::map<std::string, double> g_cpu_by_exe;

double cpu_seconds(const rusage& ru) {
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

Proc wait_for(pid_t pid, double timeout_s, const std::string& err_path,
              const std::string& exe = "") {
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  rusage ru{};
  Proc r;
  while (wait4(pid, &status, WNOHANG, &ru) != pid) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
        timeout_s) {
      kill(pid, SIGKILL);
      wait4(pid, &status, 0, &ru);
      r.kind = Proc::Kind::kHung;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!exe.empty()) g_cpu_by_exe[exe] += cpu_seconds(ru);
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
  return wait_for(spawn_child_process(argv, err_path), timeout_s, err_path,
                  fs::path(argv.at(0)).filename().string());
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
bool reported(const Status& s, const Status& clean,
              const std::vector<std::string>& extra_keys = {}) {
  if (s.dropped > clean.dropped || s.decode_errors > clean.decode_errors) return true;
  if (!s.last_error.empty() && s.last_error != clean.last_error) return true;
  for (const auto& [k, v] : s.kv) {
    const bool rejection =
        k.rfind("bad_", 0) == 0 || k == "time_jumps" || k.find("no_pose") != std::string::npos ||
        k.find("duplicate") != std::string::npos || k.find("gate") != std::string::npos ||
        k.find("reject") != std::string::npos || k.find("fallback") != std::string::npos ||
        k.find("invalid") != std::string::npos ||
        std::find(extra_keys.begin(), extra_keys.end(), k) != extra_keys.end();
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
    } else if (e.ch == "POSE_ESTIMATE" || e.ch == "MAP_TO_ODOM") {
      sextant::pose2d_t m;
      ok = decode(e.d, m) && std::isfinite(m.x) && std::isfinite(m.y) && std::isfinite(m.theta) &&
           finite_all(m.cov, 9);
    } else if (e.ch == "PARTICLES") {
      sextant::particle_set_t m;
      ok = decode(e.d, m) && finite_all(m.mode_weight, 2) && finite_all(m.mode_x, 2) &&
           finite_all(m.mode_y, 2) && finite_all(m.mode_theta, 2);
      for (int i = 0; ok && i < m.nparticles; ++i)
        ok = std::isfinite(m.x[i]) && std::isfinite(m.y[i]) && std::isfinite(m.theta[i]) &&
             std::isfinite(m.weight[i]);
    } else if (e.ch == "BALL_TRACK") {
      sextant::track_state_t m;
      ok = decode(e.d, m) && finite_all(m.state, 4) && finite_all(m.cov, 16) &&
           std::isfinite(m.nis) && finite_all(m.predicted, 2) && finite_all(m.predicted_cov, 4);
    } else if (e.ch == "BALL_DETECTIONS") {
      sextant::ball_detections_t m;
      ok = decode(e.d, m);
      for (const auto& b : m.detections)
        ok = ok && std::isfinite(b.u) && std::isfinite(b.v) && std::isfinite(b.radius) &&
             std::isfinite(b.area) && std::isfinite(b.score);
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
  std::int64_t fault_from_ts = std::numeric_limits<std::int64_t>::min();  // mutate events from here
  std::size_t min_fault_events = 100;
  std::vector<std::string> report_keys;  // status detail counters that report a fault, beyond
                                         // the common ones (reported())
  // What is wrong with a run against the clean one, given the clean-log times of the mutated
  // events: `hard` is wrong whatever the status says, `soft` only when the status reports nothing.
  struct Verdict {
    std::string hard, soft;
  };
  std::function<Verdict(const std::string& dir, const std::vector<Ev>& out,
                        const std::vector<std::int64_t>& mutated_ts)>
      compare;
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
  void add(const Row& o) {
    trials += o.trials;
    crashes += o.crashes;
    hangs += o.hangs;
    silent_wrong += o.silent_wrong;
    reported += o.reported;
    notes.insert(notes.end(), o.notes.begin(), o.notes.end());
  }
};

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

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
      if (e.ch == "CAMERA") {
        // image_t: frame, then width, height, row_stride, encoding (int8), size, data.
        const std::size_t p = 8 + 8 + 4 + static_cast<std::size_t>(get_be32(d, 16));
        at.insert(at.end(), {p, p + 4, p + 8, p + 13, p + 13});  // the data size twice as often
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
      if (e.ch == "CAMERA") {
        sextant::image_t m;
        if (!decode(d, m)) return "not an image";
        const std::size_t what = pick(rng, 5);
        const std::int32_t dims[] = {0,
                                     -1,
                                     std::numeric_limits<std::int32_t>::min(),
                                     std::numeric_limits<std::int32_t>::max(),
                                     1 << 20,
                                     1 << 16};
        if (what == 0) m.width = dims[pick(rng, 6)];
        if (what == 1) m.height = dims[pick(rng, 6)];
        if (what == 2) {
          const std::int32_t strides[] = {-1, 1, std::numeric_limits<std::int32_t>::max(), 7};
          m.row_stride = strides[pick(rng, 4)];
        }
        if (what == 3) {
          const std::int8_t enc[] = {0,
                                     -1,
                                     99,
                                     sextant::image_t::ENCODING_MONO8,
                                     sextant::image_t::ENCODING_RGB8,
                                     sextant::image_t::ENCODING_JPEG};
          m.encoding = enc[pick(rng, 6)];
        }
        if (what == 4) {
          // The pixels replaced by noise or cut to nothing (a valid message around them).
          if (pick(rng, 2) == 0) {
            for (auto& b : m.data) b = static_cast<std::uint8_t>(rng());
          } else {
            m.data.clear();
            m.size = 0;
          }
        }
        d = encode(m);
        std::snprintf(buf, sizeof buf, "image field %zu made absurd", what);
        return buf;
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
           const std::vector<std::int64_t>& mutated_ts, Row& row) {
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
  const bool rep = s.present && reported(s, t.clean_status, t.report_keys);
  if (rep) ++row.reported;
  std::string wrong = nonfinite_output(out);
  if (wrong.empty() && !s.present) wrong = "no final status";
  if (wrong.empty()) {
    const Target::Verdict v = t.compare(dir, out, mutated_ts);
    if (!v.hard.empty())
      wrong = v.hard;
    else if (!v.soft.empty() && !rep)
      wrong = v.soft + ", and the status reports nothing";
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
  const Target::Verdict self = t.compare(dir, t.clean_out, {});
  EXPECT_EQ(self.hard + self.soft, "") << t.name << ": the clean run against itself";
  return p.kind == Proc::Kind::kExited && p.code == 0 && t.clean_status.present;
}

// True when `bytes` is a binary PGM (netpbm's P5: magic, width, height, maxval separated by
// whitespace or '#' comments, one whitespace byte, then exactly width x height samples of 1 byte,
// 2 when maxval > 255) whose pixels all fit maxval: a file any PGM reader must accept. Written
// from the netpbm description, independently of io/map's reader.
bool is_valid_p5(const std::string& bytes, int& width, int& height) {
  std::size_t i = 2;
  if (bytes.compare(0, 2, "P5") != 0) return false;
  long v[3] = {0, 0, 0};
  for (long& x : v) {
    bool gap = false;
    while (i < bytes.size()) {
      if (bytes[i] == '#') {
        while (i < bytes.size() && bytes[i] != '\n' && bytes[i] != '\r') ++i;
      } else if (std::isspace(static_cast<unsigned char>(bytes[i]))) {
        ++i;
      } else {
        break;
      }
      gap = true;
    }
    const auto digit = [&] {
      return i < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[i])) != 0;
    };
    if (!gap || !digit()) return false;
    for (; digit() && x < 1'000'000; ++i) x = 10 * x + (bytes[i] - '0');
  }
  if (v[0] < 1 || v[1] < 1 || v[2] < 1 || v[2] > 65535) return false;
  if (i >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[i]))) return false;
  ++i;
  const std::size_t bps = v[2] > 255 ? 2 : 1;
  const std::size_t n = static_cast<std::size_t>(v[0]) * static_cast<std::size_t>(v[1]);
  if (bytes.size() - i != n * bps) return false;
  for (std::size_t k = 0; k < n; ++k) {
    const long px = bps == 1 ? static_cast<unsigned char>(bytes[i + k])
                             : (long{static_cast<unsigned char>(bytes[i + 2 * k])} << 8) |
                                   static_cast<unsigned char>(bytes[i + 2 * k + 1]);
    if (px > v[2]) return false;
  }
  width = static_cast<int>(v[0]);
  height = static_cast<int>(v[1]);
  return true;
}

// "" when `text` is a colour model the format (io/color_model_file.hpp) allows and has the same
// structure as `clean` (the same keywords and counts, only numbers changed), else why not. Written
// from the format's description, independently of the daemon's reader.
std::string independent_model_check(const std::string& text, const std::string& clean) {
  auto lines_of = [](const std::string& t) {
    std::vector<std::vector<std::string>> v;
    std::istringstream in(t);
    for (std::string line; std::getline(in, line);) {
      if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
      std::istringstream ws(line);
      std::vector<std::string> w;
      for (std::string x; ws >> x;) w.push_back(x);
      if (!w.empty()) v.push_back(w);
    }
    return v;
  };
  auto number = [](const std::string& s, double& v) {
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end != s.c_str() && *end == '\0' && std::isfinite(v);
  };
  const auto a = lines_of(text), b = lines_of(clean);
  if (a.size() != b.size()) return "a different number of lines";
  double sum = 0.0;
  std::string mixture;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].size() != b[i].size() || a[i][0] != b[i][0])
      return "line " + std::to_string(i + 1) + " changed its form";
    const std::string& key = a[i][0];
    if (key == "sextant_color_model" || key == "color_space" || key == "ball_components" ||
        key == "background_components") {
      if (a[i][1] != b[i][1]) return key + " changed";
      if (key != "sextant_color_model" && key != "color_space") {
        if (!mixture.empty() && std::abs(sum - 1.0) > 1e-6)
          return mixture + " weights do not sum to 1";
        mixture = key;
        sum = 0.0;
      }
      continue;
    }
    std::vector<double> v(a[i].size() - 1);
    for (std::size_t j = 1; j < a[i].size(); ++j)
      if (!number(a[i][j], v[j - 1])) return key + " '" + a[i][j] + "' is not a finite number";
    if (key == "component") {
      if (!(v[0] > 0.0)) return "a component weight is not positive";
      sum += v[0];
      // Positive definite: leading principal minors of [[c00 c01 c02] [c01 c11 c12] [c02 c12 c22]].
      const double c00 = v[4], c01 = v[5], c02 = v[6], c11 = v[7], c12 = v[8], c22 = v[9];
      const double m2 = c00 * c11 - c01 * c01;
      const double m3 = c00 * (c11 * c22 - c12 * c12) - c01 * (c01 * c22 - c12 * c02) +
                        c02 * (c01 * c12 - c11 * c02);
      if (!(c00 > 0.0 && m2 > 0.0 && m3 > 0.0)) return "a covariance is not positive definite";
    }
  }
  if (!mixture.empty() && std::abs(sum - 1.0) > 1e-6) return mixture + " weights do not sum to 1";
  return "";
}

}  // namespace

TEST(FaultCampaign, DaemonsSurviveHostileInputsWithoutSilentWrongOutputs) {
  for (const char* exe :
       {SEXTANT_MAPPER_EXE, SEXTANT_ICP_EXE, SEXTANT_ODOMETRY_EXE, SEXTANT_LOCALIZER_EXE,
        SEXTANT_TRACKER_EXE, SEXTANT_LOG_CONVERT_EXE, SEXTANT_SIM_EXE, SEXTANT_TRAIN_COLOR_EXE})
    ASSERT_TRUE(fs::exists(exe)) << "missing executable " << exe;
  const std::string corrected = kData + "/radish/intel-corrected.log.gz";
  const std::string raw = kData + "/radish/intel.clf.bz2";
  const std::string frames = kData + "/course/w2/training6";
  const std::string regions =
      std::string(SEXTANT_SOURCE_DIR) + "/tools/color_training/labels/w2_training6_regions.csv";
  for (const std::string& f : {corrected, raw, frames + "/frames"})
    if (!fs::exists(f)) {
      if (const char* ci = std::getenv("CI"); ci != nullptr && std::string(ci) == "true")
        FAIL() << "missing " << f << " (CI=true)";
      GTEST_SKIP() << "missing " << f;
    }
  const auto t_begin = std::chrono::steady_clock::now();
  const std::string work = fresh_dir(kOut + "/campaign");
  // Wall time of each daemon's share: its clean run, its trials (mutation, replay, judging) and
  // its file classes; the inputs' conversion is counted apart.
  std::map<std::string, double> wall_by;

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
  // The localizer's and the tracker's inputs are timed with their daemons.
  {
    const Proc p = run({SEXTANT_LOG_CONVERT_EXE, "--odometry-source", "laser", "--channels",
                        "LIDAR_FRONT,ODOMETRY", "--end", "100", raw, work + "/intel_raw_loc.lcm"},
                       work + "/convert3.txt", 120);
    ASSERT_EQ(p.code, 0) << p.err;
    wall_by["localizer"] += p.wall_s;
  }
  {
    const Proc p = run({SEXTANT_LOG_CONVERT_EXE, frames, work + "/training6.lcm"},
                       work + "/convert4.txt", 120);
    ASSERT_EQ(p.code, 0) << p.err;
    // The tracker's colour model, trained as tools/run-main-job and the tracker README train it.
    const Proc q =
        run({SEXTANT_TRAIN_COLOR_EXE, "--regions", regions, "--data-dir", kData, "--recall",
             "0.999", "--color-space", "rgb", "--out", work + "/ball_model.txt"},
            work + "/train.txt", 300);
    ASSERT_EQ(q.code, 0) << q.err;
    wall_by["tracker"] += p.wall_s + q.wall_s;
  }
  ASSERT_EQ(run({SEXTANT_SIM_EXE, "--out", work + "/sim.lcm", "--wheel-ticks", "--gyro",
                 "--duration", "20", "--beams", "8", "--quiet", "--seed", "7"},
                work + "/sim.txt", 120)
                .code,
            0);

  wall_by["(inputs)"] = seconds_since(t_begin) - wall_by["localizer"] - wall_by["tracker"];
  std::vector<Target> targets(5);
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
  mapper.compare = [&mapper](const std::string& dir, const std::vector<Ev>&,
                             const std::vector<std::int64_t>&) -> Target::Verdict {
    std::string err;
    const double a =
        map_agreement(dir + "/snap/map.yaml", mapper.clean_dir + "/snap/map.yaml", err);
    if (!err.empty()) return {"", "final map: " + err};
    if (a < 0.99) return {"", "final map agrees " + std::to_string(a) + " with the clean one"};
    return {};
  };
  Target& icp = targets[1];
  icp.name = "icp-odometry";
  icp.args = {SEXTANT_ICP_EXE};
  icp.clean_in = read_log(work + "/intel_raw.lcm");
  icp.fault_channels = {"LIDAR_FRONT", "ODOMETRY"};
  icp.compare = [&icp](const std::string&, const std::vector<Ev>& out,
                       const std::vector<std::int64_t>&) -> Target::Verdict {
    sextant::pose2d_t a, b;
    if (!last_of(out, "ICP_POSE", a)) return {"", "no ICP_POSE"};
    if (!last_of(icp.clean_out, "ICP_POSE", b)) return {"", "clean run has no ICP_POSE"};
    const double dp = std::hypot(a.x - b.x, a.y - b.y), dt = angle_diff(a.theta, b.theta);
    if (dp > 0.5 || dt > 0.1)
      return {"", "final ICP_POSE " + std::to_string(dp) + " m, " + std::to_string(dt) +
                      " rad from the clean one"};
    return {};
  };
  Target& odom = targets[2];
  odom.name = "odometry";
  odom.args = {SEXTANT_ODOMETRY_EXE};
  odom.clean_in = read_log(work + "/sim.lcm");
  odom.fault_channels = {"WHEEL_TICKS", "IMU"};
  odom.compare = [&odom](const std::string&, const std::vector<Ev>& out,
                         const std::vector<std::int64_t>&) -> Target::Verdict {
    sextant::odometry2d_t a, b;
    if (!last_of(out, "ODOMETRY", a)) return {"", "no ODOMETRY"};
    if (!last_of(odom.clean_out, "ODOMETRY", b)) return {"", "clean run has no ODOMETRY"};
    const double dp = std::hypot(a.x - b.x, a.y - b.y), dt = angle_diff(a.theta, b.theta);
    if (dp > 0.05 || dt > 0.02)
      return {"", "final ODOMETRY " + std::to_string(dp) + " m, " + std::to_string(dt) +
                      " rad from the clean one"};
    return {};
  };
  Target& loc = targets[3];
  loc.name = "localizer";
  loc.clean_in = read_log(work + "/intel_raw_loc.lcm");
  loc.fault_channels = {"LIDAR_FRONT", "ODOMETRY"};
  loc.report_keys = {"drops",
                     "odometry_implausible",
                     "odometry_rebased",
                     "scans_bad_geometry",
                     "estimates_nonfinite",
                     "scans_no_beams"};
  {
    // Start at the first scan of the corrected log, from its pose: that scan is one of the raw
    // log's (identical ranges, MANIFEST.md), and its pose is in the frame of the mapper's map.
    sextant::laser_scan_t first;
    sextant::pose2d_t first_pose;
    bool have_scan = false, have_pose = false;
    for (const Ev& e : mapper.clean_in) {
      if (!have_scan && e.ch == "LIDAR_FRONT") have_scan = decode(e.d, first);
      if (have_scan && !have_pose && e.ch == "POSE_RECORDED" && decode(e.d, first_pose))
        have_pose = first_pose.utime == first.utime;
      if (have_pose) break;
    }
    ASSERT_TRUE(have_pose) << "no pose for the corrected log's first scan";
    std::int64_t start_utime = 0;
    for (const Ev& e : loc.clean_in) {
      sextant::laser_scan_t m;
      if (e.ch == "LIDAR_FRONT" && decode(e.d, m) && m.ranges == first.ranges) {
        start_utime = m.utime;
        break;
      }
    }
    ASSERT_NE(start_utime, 0) << "the corrected log's first scan is not in the raw log's stretch";
    char pose[3][32];
    std::snprintf(pose[0], sizeof pose[0], "%.17g", first_pose.x);
    std::snprintf(pose[1], sizeof pose[1], "%.17g", first_pose.y);
    std::snprintf(pose[2], sizeof pose[2], "%.17g", first_pose.theta);
    loc.args = {SEXTANT_LOCALIZER_EXE,
                "--map",
                work + "/intel_map/map_view.yaml",
                "--start_utime",
                std::to_string(start_utime),
                "--init_x",
                pose[0],
                "--init_y",
                pose[1],
                "--init_theta",
                pose[2],
                "--init_sigma_xy",
                "0.05",
                "--init_sigma_theta",
                "0.035",
                "--max_particles",
                "2000",
                "--min_particles",
                "500"};
    // Odometry before the start is buffered (mutations there count), scans are skipped.
    loc.fault_from_ts = start_utime - 2'000'000;
  }
  loc.compare = [&loc](const std::string&, const std::vector<Ev>& out,
                       const std::vector<std::int64_t>& mutated) -> Target::Verdict {
    std::map<std::int64_t, sextant::pose2d_t> clean;
    for (const Ev& e : loc.clean_out) {
      sextant::pose2d_t m;
      if (e.ch == "POSE_ESTIMATE" && decode(e.d, m)) clean[m.utime] = m;
    }
    if (clean.empty()) return {"", "clean run has no POSE_ESTIMATE"};
    const std::int64_t settle =
        mutated.empty() ? std::numeric_limits<std::int64_t>::min()
                        : *std::max_element(mutated.begin(), mutated.end()) + kLocalizerSettleUs;
    std::size_t clean_after = 0, matched = 0;
    for (const auto& [u, m] : clean) clean_after += u > settle ? 1 : 0;
    for (const Ev& e : out) {
      sextant::pose2d_t m;
      if (e.ch != "POSE_ESTIMATE" || !decode(e.d, m) || m.utime <= settle) continue;
      const auto c = clean.find(m.utime);
      if (c == clean.end()) continue;
      ++matched;
      const double dp = std::hypot(m.x - c->second.x, m.y - c->second.y);
      const double dt = angle_diff(m.theta, c->second.theta);
      if (dp > kLocalizerTolM || dt > kLocalizerTolRad) {
        char b[200];
        std::snprintf(b, sizeof b,
                      "POSE_ESTIMATE at %lld, more than %g s after the last fault, %.3f m / %.3f "
                      "rad from the clean run's",
                      static_cast<long long>(m.utime), kLocalizerSettleUs * 1e-6, dp, dt);
        return {b, ""};
      }
    }
    if (matched * 10 < clean_after * 9)
      return {"", "only " + std::to_string(matched) + " of the clean run's " +
                      std::to_string(clean_after) + " POSE_ESTIMATEs after the settling time"};
    return {};
  };
  Target& trk = targets[4];
  trk.name = "tracker";
  trk.args = {SEXTANT_TRACKER_EXE, "--model", work + "/ball_model.txt"};
  trk.clean_in = read_log(work + "/training6.lcm");
  trk.fault_channels = {"CAMERA"};
  trk.min_fault_events = 80;  // training6 has 91 frames
  trk.report_keys = {"oversize", "decode_failed", "backwards"};
  trk.compare = [&trk](const std::string&, const std::vector<Ev>& out,
                       const std::vector<std::int64_t>& mutated) -> Target::Verdict {
    // Detection is per frame: an unmutated frame gives the clean run's detections, byte for byte.
    std::map<std::int64_t, const Ev*> clean_det;
    std::map<std::int64_t, sextant::track_state_t> clean_trk;  // the last one of each utime
    for (const Ev& e : trk.clean_out) {
      sextant::ball_detections_t d;
      sextant::track_state_t t;
      if (e.ch == "BALL_DETECTIONS" && decode(e.d, d)) clean_det[d.utime] = &e;
      if (e.ch == "BALL_TRACK" && decode(e.d, t)) clean_trk[t.utime] = t;
    }
    const std::set<std::int64_t> mut(mutated.begin(), mutated.end());
    const std::int64_t settle =
        mutated.empty() ? std::numeric_limits<std::int64_t>::min()
                        : *std::max_element(mutated.begin(), mutated.end()) + kTrackerSettleUs;
    std::map<std::int64_t, sextant::track_state_t> tracks;
    for (const Ev& e : out) {
      sextant::ball_detections_t d;
      sextant::track_state_t t;
      if (e.ch == "BALL_DETECTIONS" && decode(e.d, d) && mut.count(d.utime) == 0) {
        const auto c = clean_det.find(d.utime);
        if (c != clean_det.end() && c->second->d != e.d)
          return {"BALL_DETECTIONS of the unmutated frame at " + std::to_string(d.utime) +
                      " differ from the clean run's",
                  ""};
      }
      if (e.ch == "BALL_TRACK" && decode(e.d, t) && t.utime > settle) tracks[t.utime] = t;
    }
    std::size_t clean_after = 0, matched = 0;
    for (const auto& [u, c] : clean_trk) {
      if (u <= settle) continue;
      ++clean_after;
      const auto it = tracks.find(u);
      if (it == tracks.end()) continue;
      ++matched;
      const sextant::track_state_t& t = it->second;
      const bool live = c.status == sextant::track_state_t::STATUS_CONFIRMED ||
                        c.status == sextant::track_state_t::STATUS_COASTING;
      const double dp = std::hypot(t.state[0] - c.state[0], t.state[1] - c.state[1]);
      if (t.status != c.status || (live && dp > kTrackerTolPx)) {
        char b[200];
        std::snprintf(b, sizeof b,
                      "BALL_TRACK at %lld, more than %g s after the last fault: status %d, %.2f "
                      "px from the clean run's (status %d)",
                      static_cast<long long>(u), kTrackerSettleUs * 1e-6, t.status, dp, c.status);
        return {b, ""};
      }
    }
    if (matched * 10 < clean_after * 9)
      return {"", "only " + std::to_string(matched) + " of the clean run's " +
                      std::to_string(clean_after) + " BALL_TRACKs after the settling time"};
    return {};
  };
  for (Target& t : targets) {
    std::size_t n = 0;
    for (const Ev& e : t.clean_in)
      n += std::find(t.fault_channels.begin(), t.fault_channels.end(), e.ch) !=
                   t.fault_channels.end()
               ? 1
               : 0;
    ASSERT_GT(n, t.min_fault_events) << t.name << ": too few events on its fault channels";
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(prepare(t, work + "/" + t.name + "_clean")) << t.name;
    wall_by[t.name] += seconds_since(t0);
    if (&t == &mapper) {
      // The localizer's map: the mapper's clean map for people (trinary, map_saver style).
      fs::create_directories(work + "/intel_map");
      for (const char* f : {"map_view.yaml", "map_view.pgm"})
        fs::copy_file(mapper.clean_dir + "/snap/" + f, work + "/intel_map/" + f,
                      fs::copy_options::overwrite_existing);
    }
    std::printf("%s: clean run %.2f s on %zu input events\n", t.name.c_str(), t.clean_wall_s,
                t.clean_in.size());
  }
  {
    // The clean runs the localizer and tracker trials are judged against must themselves be
    // right, or "back on the clean run" proves nothing. Localizer: its estimates against the
    // corrected log's poses of the same scans (matched by their ranges; the map was built from
    // those poses), and localized at the end. Tracker: w2/training6 has the ball in every frame
    // (daemons/tracker/README.md: 91/91 detected, confirmed from frame 3).
    std::map<std::vector<float>, sextant::pose2d_t> corrected_pose;
    std::map<std::int64_t, std::vector<float>> scan_at;
    for (const Ev& e : mapper.clean_in) {
      sextant::laser_scan_t s;
      sextant::pose2d_t q;
      if (e.ch == "LIDAR_FRONT" && decode(e.d, s)) scan_at[s.utime] = s.ranges;
      if (e.ch == "POSE_RECORDED" && decode(e.d, q))
        if (const auto it = scan_at.find(q.utime); it != scan_at.end())
          corrected_pose[it->second] = q;
    }
    std::map<std::int64_t, sextant::pose2d_t> reference;  // raw scan utime -> corrected pose
    for (const Ev& e : loc.clean_in) {
      sextant::laser_scan_t s;
      if (e.ch == "LIDAR_FRONT" && decode(e.d, s))
        if (const auto it = corrected_pose.find(s.ranges); it != corrected_pose.end())
          reference[s.utime] = it->second;
    }
    double sum2 = 0.0, max_m = 0.0, max_rad = 0.0;
    std::size_t estimates = 0, scored = 0;
    for (const Ev& e : loc.clean_out) {
      sextant::pose2d_t m;
      if (e.ch != "POSE_ESTIMATE" || !decode(e.d, m)) continue;
      ++estimates;
      const auto r = reference.find(m.utime);
      if (r == reference.end()) continue;
      ++scored;
      const double d = std::hypot(m.x - r->second.x, m.y - r->second.y);
      sum2 += d * d;
      max_m = std::max(max_m, d);
      max_rad = std::max(max_rad, angle_diff(m.theta, r->second.theta));
    }
    const double rmse = scored > 0 ? std::sqrt(sum2 / static_cast<double>(scored)) : 0.0;
    std::printf(
        "localizer clean run: %zu estimates, %zu of them at the corrected log's %zu scans "
        "of the stretch: RMSE %.3f m, max %.3f m, max heading error %.3f rad\n",
        estimates, scored, reference.size(), rmse, max_m, max_rad);
    // Bars well inside the campaign's 0.25 m / 0.1 rad tolerance (the localizer README measures
    // 3 cm RMSE on Intel).
    // The corrected log keeps a scan every ~3 s: ~20 of the stretch's; each must have its estimate.
    EXPECT_GE(reference.size(), 15u);
    EXPECT_GE(scored * 10, reference.size() * 9) << "estimates missing for corrected scans";
    EXPECT_GT(estimates, 250u);
    EXPECT_LT(rmse, 0.1);
    EXPECT_LT(max_m, kLocalizerTolM);
    EXPECT_LT(max_rad, kLocalizerTolRad);
    const auto value = [](const Status& st, const std::string& key) {
      const auto it = st.kv.find(key);
      return it == st.kv.end() ? -1.0 : it->second;
    };
    EXPECT_EQ(value(loc.clean_status, "localized"), 1.0) << loc.clean_status.detail;
    const double frames = value(trk.clean_status, "frames");
    std::printf(
        "tracker clean run: %.0f frames, %.0f with a detection, %.0f confirmed, %.0f "
        "tracks\n",
        frames, value(trk.clean_status, "frames_with_detection"),
        value(trk.clean_status, "confirmed_frames"), value(trk.clean_status, "tracks_started"));
    EXPECT_EQ(frames, 91.0);
    EXPECT_GE(value(trk.clean_status, "frames_with_detection"), 0.9 * frames);
    EXPECT_GE(value(trk.clean_status, "confirmed_frames"), 0.9 * frames);
  }

  const int trials = trials_per_class();
  std::vector<Row> rows, by_daemon;
  for (const Fault f :
       {Fault::kBitFlip, Fault::kTruncate, Fault::kLength, Fault::kAbsurd, Fault::kTime}) {
    Row row;
    row.name = fault_name(f);
    for (std::size_t ti = 0; ti < targets.size(); ++ti) {
      const Target& t = targets[ti];
      std::vector<std::size_t> candidates;
      for (std::size_t i = 0; i < t.clean_in.size(); ++i)
        if (std::find(t.fault_channels.begin(), t.fault_channels.end(), t.clean_in[i].ch) !=
                t.fault_channels.end() &&
            t.clean_in[i].ts >= t.fault_from_ts)
          candidates.push_back(i);
      const auto t0 = std::chrono::steady_clock::now();
      Row sub;
      sub.name = row.name + " / " + t.name;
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
        std::vector<std::int64_t> mutated_ts;  // the clean messages' utime
        for (const std::size_t i : chosen) mutated_ts.push_back(get_be64(t.clean_in[i].d, 8));
        // From the last: a duplicate inserted at i does not move the earlier indices.
        for (auto it = chosen.rbegin(); it != chosen.rend(); ++it)
          what += in[*it].ch + "#" + std::to_string(*it) + " " + mutate(f, in, *it, rng) + "; ";
        const std::string dir =
            fresh_dir(work + "/" + t.name + "_" + std::to_string(static_cast<int>(f)) + "_" +
                      std::to_string(k));
        write_log(dir + "/in.lcm", in);
        judge(t, dir, run(t.argv(dir + "/in.lcm", dir), dir + "/err.txt", t.timeout_s()), what,
              mutated_ts, sub);
      }
      row.add(sub);
      by_daemon.push_back(sub);
      wall_by[t.name] += seconds_since(t0);
    }
    rows.push_back(row);
  }

  // Corrupt snapshot files, then a restart on the whole log.
  {
    Row row;
    row.name = "corrupt snapshot / map files (mapper)";
    const auto t0 = std::chrono::steady_clock::now();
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
    wall_by["mapper"] += seconds_since(t0);
    rows.push_back(row);
  }

  // Corrupt map files for the localizer: damaged copies of its map, then a start on them.
  {
    Row row;
    row.name = "corrupt map files (localizer)";
    const auto t0 = std::chrono::steady_clock::now();
    const std::string clean_yaml = work + "/intel_map/map_view.yaml";
    sextant::map_io::GridMap clean_map;
    ASSERT_EQ(sextant::map_io::read_ros_map(clean_yaml, clean_map), "");
    const std::string pgm_bytes = read_all(work + "/intel_map/map_view.pgm");
    // The P5 header: magic, width, height, maxval, each followed by one whitespace byte.
    std::size_t header_len = 0;
    for (int fields = 0; header_len < pgm_bytes.size() && fields < 4; ++header_len)
      if (std::isspace(static_cast<unsigned char>(pgm_bytes[header_len]))) ++fields;
    ASSERT_GT(header_len, 8u);
    ASSERT_LT(header_len, 40u);
    // Invalid YAML field values (each one breaks the map_server format or the localizer's limits).
    const std::vector<std::pair<std::string, std::string>> bad_fields = {
        {"resolution", "0"},
        {"resolution", "-0.1"},
        {"resolution", "nan"},
        {"resolution", "1e-320"},
        {"resolution", "abc"},
        {"origin", "[nan, 0, 0]"},
        {"origin", "[1e308, 0, 0]"},
        {"origin", "[0, 0]"},
        {"origin", "[-55, -55, 0.5]"},
        {"negate", "2"},
        {"occupied_thresh", "1.5"},
        {"free_thresh", "0.9"},
        {"mode", "bogus"},
        {"image", "/dev/zero"},
        {"image", "absent.pgm"},
        {"image", "."}};
    // 12 kinds of file damage, then each bad field value once.
    const int kKinds = 12 + static_cast<int>(bad_fields.size());
    const int n = std::max(kKinds, 2 * trials);
    for (int k = 0; k < n; ++k) {
      Rng rng(kSeed ^ (0x3a9ULL << 40) ^ static_cast<std::uint64_t>(k));
      const std::string dir = fresh_dir(work + "/map_" + std::to_string(k));
      fs::copy(work + "/intel_map", dir + "/map", fs::copy_options::recursive);
      const std::string yaml = dir + "/map/map_view.yaml", pgm = dir + "/map/map_view.pgm";
      const int kind = k % kKinds;
      std::string file = kind < 9 ? pgm : yaml;
      std::string bytes = read_all(file), what;
      int raster_flips = 0;  // damage no reader can see: changed pixel values
      auto flip = [&](std::size_t from, std::size_t to) {
        const int bits = 1 + static_cast<int>(pick(rng, 3));
        for (int b = 0; b < bits; ++b) {
          const std::size_t pos = from * 8 + pick(rng, (to - from) * 8);
          bytes[pos / 8] = static_cast<char>(bytes[pos / 8] ^ (1 << (pos % 8)));
        }
        return bits;
      };
      bool write = true;
      switch (kind) {
        case 0:
          what = std::to_string(flip(0, header_len)) + " bits flipped in the PGM header";
          break;
        case 1:
          raster_flips = flip(header_len, bytes.size());
          what = std::to_string(raster_flips) + " bits flipped in the PGM raster";
          break;
        case 2:
          bytes.resize(pick(rng, bytes.size()));
          what = "PGM truncated to " + std::to_string(bytes.size()) + " bytes";
          break;
        case 3:
          bytes.clear();
          what = "PGM emptied";
          break;
        case 4:
          bytes += "garbage";
          what = "PGM extended";
          break;
        case 5:
          bytes = "P2\n16384 16384\n255\n" + bytes.substr(header_len, 64);
          what = "PGM header replaced: P2 of 16384 x 16384 over 64 bytes";
          break;
        case 6:
          fs::remove(file);
          write = false;
          what = "PGM deleted";
          break;
        case 7:
          fs::remove(file);
          fs::create_symlink("/dev/zero", file);
          write = false;
          what = "PGM replaced by a symlink to /dev/zero";
          break;
        case 8:
          fs::remove(file);
          ASSERT_EQ(::mkfifo(file.c_str(), 0600), 0);
          write = false;
          what = "PGM replaced by a FIFO nobody writes";
          break;
        case 9:
          bytes.resize(pick(rng, bytes.size()));
          what = "YAML truncated to " + std::to_string(bytes.size()) + " bytes";
          break;
        case 10:
          bytes.clear();
          what = "YAML emptied";
          break;
        case 11:
          fs::remove(file);
          write = false;
          what = "YAML deleted";
          break;
        default: {
          const auto& [key, value] = bad_fields[static_cast<std::size_t>(kind - 12)];
          const std::size_t at = bytes.find(key + ":");
          ASSERT_NE(at, std::string::npos) << key;
          const std::size_t eol = bytes.find('\n', at);
          bytes.replace(at, eol - at, key + ": " + value);
          what = "YAML field " + key + ": " + value;
          break;
        }
      }
      if (write) std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
      std::vector<std::string> args = loc.args;
      *(std::find(args.begin(), args.end(), std::string("--map")) + 1) = yaml;
      args.insert(args.end(),
                  {"--replay_in", work + "/intel_raw_loc.lcm", "--replay_out", dir + "/out.lcm"});
      const Proc p = run(args, dir + "/err.txt", loc.timeout_s());
      ++row.trials;
      if (p.kind == Proc::Kind::kHung) {
        ++row.hangs;
        row.notes.push_back("localizer hang (" + what + ")");
        continue;
      }
      // Exit 2 is the daemon's configuration error; anything else non-zero (1: a sanitizer
      // report) or a signal is a crash.
      if (p.kind == Proc::Kind::kSignaled || (p.code != 0 && p.code != 2)) {
        ++row.crashes;
        row.notes.push_back("localizer crash (" + what + "): " + p.err);
        continue;
      }
      std::string wrong;
      if (p.code == 2) {
        if (p.err.find(file) == std::string::npos)
          wrong = "refused without naming " + file + ": " + p.err;
        else
          ++row.reported;
      } else if (int w = 0, h = 0; kind == 0 && is_valid_p5(bytes, w, h)) {
        // The flipped header is another valid PGM header for the same raster (maxval 255 ->
        // 254 rescales every pixel): a different map no reader can tell from a real one. It
        // must be read as such, and the run must stay sound.
        sextant::map_io::GridMap m;
        const std::string e = sextant::map_io::read_ros_map(yaml, m);
        const std::vector<Ev> out = read_log(dir + "/out.lcm");
        if (!e.empty() || m.width != w || m.height != h)
          wrong = "ran, but the valid " + std::to_string(w) + " x " + std::to_string(h) +
                  " PGM header reads as " + std::to_string(m.width) + " x " +
                  std::to_string(m.height) + " " + e;
        else if (const std::string nf = nonfinite_output(out); !nf.empty())
          wrong = nf;
        else if (!final_status(out).present)
          wrong = "no final status";
      } else {
        // It ran: the map it read must be the clean one up to the flipped raster pixels, and
        // its estimates those of the clean run.
        sextant::map_io::GridMap m;
        const std::string e = sextant::map_io::read_ros_map(yaml, m);
        std::size_t differ = 0;
        const bool same_geometry =
            e.empty() && m.width == clean_map.width && m.height == clean_map.height &&
            m.resolution == clean_map.resolution && m.origin_x == clean_map.origin_x &&
            m.origin_y == clean_map.origin_y;
        if (same_geometry)
          for (std::size_t i = 0; i < m.cells.size(); ++i)
            differ += m.cells[i] != clean_map.cells[i] ? 1 : 0;
        const std::vector<Ev> out = read_log(dir + "/out.lcm");
        sextant::pose2d_t a, b;
        if (!same_geometry || differ > static_cast<std::size_t>(raster_flips))
          wrong =
              "ran on a map that is not the clean one (" +
              (same_geometry ? std::to_string(differ) + " cells differ" : "geometry differs " + e) +
              ")";
        else if (const std::string nf = nonfinite_output(out); !nf.empty())
          wrong = nf;
        else if (!last_of(out, "POSE_ESTIMATE", a) || !last_of(loc.clean_out, "POSE_ESTIMATE", b))
          wrong = "no POSE_ESTIMATE";
        else if (std::hypot(a.x - b.x, a.y - b.y) > kLocalizerTolM ||
                 angle_diff(a.theta, b.theta) > kLocalizerTolRad)
          wrong = "final POSE_ESTIMATE off the clean run's";
      }
      if (!wrong.empty()) {
        ++row.silent_wrong;
        row.notes.push_back("localizer silent wrong output (" + what + "): " + wrong);
      }
    }
    wall_by["localizer"] += seconds_since(t0);
    rows.push_back(row);
  }

  // Corrupt colour models for the tracker: damaged copies of its model, then a start on them.
  {
    Row row;
    row.name = "corrupt colour model (tracker)";
    const auto t0 = std::chrono::steady_clock::now();
    const std::string clean_model = read_all(work + "/ball_model.txt");
    constexpr int kKinds = 26;
    const int n = std::max(kKinds, 2 * trials);
    for (int k = 0; k < n; ++k) {
      Rng rng(kSeed ^ (0xc0105ULL << 40) ^ static_cast<std::uint64_t>(k));
      const std::string dir = fresh_dir(work + "/model_" + std::to_string(k));
      const std::string file = dir + "/ball_model.txt";
      std::string bytes = clean_model, what;
      // A numeric token of a "component" line: 1 + field (0 weight, 1-3 mean, 4-9 covariance).
      auto edit_component = [&](int field, const std::string& value) {
        std::istringstream in(bytes);
        std::string out, line;
        bool done = false;
        while (std::getline(in, line)) {
          if (!done && line.rfind("component ", 0) == 0) {
            std::istringstream ws(line);
            std::vector<std::string> w;
            for (std::string t; ws >> t;) w.push_back(t);
            if (w.size() == 11) {
              w[1 + field] = value;
              line.clear();
              for (const auto& t : w) line += (line.empty() ? "" : " ") + t;
              done = true;
            }
          }
          out += line + "\n";
        }
        if (!done) ADD_FAILURE() << "the clean model has no component line";
        bytes = out;
      };
      auto set_line = [&](const std::string& key, const std::string& value) {
        const std::size_t at = bytes.find("\n" + key + " ");
        if (at == std::string::npos) {
          ADD_FAILURE() << "the clean model has no '" << key << "' line";
          return;
        }
        const std::size_t eol = bytes.find('\n', at + 1);
        bytes.replace(at + 1, eol - at - 1, key + " " + value);
      };
      bool write = true;
      // Kinds 0-5: damaged bytes; 6-23: one value the format refuses each; 24-25: not a file.
      const int kind = k % kKinds;
      const char* const thresholds[] = {"nan", "inf", "-inf", "abc", "1e999"};
      const char* const counts[] = {"0", "-1", "1000000", "2147483648", "1.5"};
      const char* const weights[] = {"0", "-0.5", "2", "nan"};
      if (kind <= 1) {
        const int bits = 1 + static_cast<int>(pick(rng, 3));
        for (int b = 0; b < bits; ++b) {
          const std::size_t pos = pick(rng, bytes.size() * 8);
          bytes[pos / 8] = static_cast<char>(bytes[pos / 8] ^ (1 << (pos % 8)));
        }
        what = std::to_string(bits) + " bits flipped";
      } else if (kind == 2) {
        bytes.resize(pick(rng, bytes.size()));
        what = "truncated to " + std::to_string(bytes.size()) + " bytes";
      } else if (kind == 3) {
        bytes.clear();
        what = "emptied";
      } else if (kind == 4) {
        write = false;
        what = "deleted";
      } else if (kind == 5) {
        bytes += "component 1 2 3\n";
        what = "extended";
      } else if (kind < 11) {
        set_line("threshold", thresholds[kind - 6]);
        what = std::string("threshold ") + thresholds[kind - 6];
      } else if (kind < 16) {
        set_line("ball_components", counts[kind - 11]);
        what = std::string("ball_components ") + counts[kind - 11];
      } else if (kind < 20) {
        edit_component(0, weights[kind - 16]);
        what = std::string("a component weight ") + weights[kind - 16];
      } else if (kind == 20) {
        edit_component(4, "-1");  // cov00 < 0: not positive definite
        what = "a covariance diagonal -1";
      } else if (kind == 21) {
        edit_component(5, "1e12");  // cov01 far beyond sqrt(cov00 cov11): not positive definite
        what = "a covariance off-diagonal 1e12";
      } else if (kind == 22) {
        set_line("color_space", "lab");
        what = "color_space lab";
      } else if (kind == 23) {
        const std::size_t at = bytes.find("sextant_color_model 1");
        ASSERT_NE(at, std::string::npos);
        bytes.replace(at, 21, "sextant_color_model 2");
        what = "version 2";
      } else if (kind == 24) {
        fs::create_symlink("/dev/zero", file);
        write = false;
        what = "a symlink to /dev/zero";
      } else {
        ASSERT_EQ(::mkfifo(file.c_str(), 0600), 0);
        write = false;
        what = "a FIFO nobody writes";
      }
      if (write) std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
      std::vector<std::string> args = trk.args;
      *(std::find(args.begin(), args.end(), std::string("--model")) + 1) = file;
      args.insert(args.end(),
                  {"--replay_in", work + "/training6.lcm", "--replay_out", dir + "/out.lcm"});
      const Proc p = run(args, dir + "/err.txt", trk.timeout_s());
      ++row.trials;
      if (p.kind == Proc::Kind::kHung) {
        ++row.hangs;
        row.notes.push_back("tracker hang (" + what + ")");
        continue;
      }
      if (p.kind == Proc::Kind::kSignaled || (p.code != 0 && p.code != 2)) {
        ++row.crashes;
        row.notes.push_back("tracker crash (" + what + "): " + p.err);
        continue;
      }
      std::string wrong;
      const std::string valid = independent_model_check(write ? bytes : "", clean_model);
      if (p.code == 2) {
        // Refusing a changed value the format allows is strict, not wrong.
        if (p.err.find(file) == std::string::npos)
          wrong = "refused without naming " + file + ": " + p.err;
        else
          ++row.reported;
      } else if (!valid.empty()) {
        wrong = "ran on a model that is not valid: " + valid;
      } else {
        // A value changed within the format's bounds: the run must be sound.
        const std::vector<Ev> out = read_log(dir + "/out.lcm");
        if (const std::string nf = nonfinite_output(out); !nf.empty())
          wrong = nf;
        else if (!final_status(out).present)
          wrong = "no final status";
      }
      if (!wrong.empty()) {
        ++row.silent_wrong;
        row.notes.push_back("tracker silent wrong output (" + what + "): " + wrong);
      }
    }
    wall_by["tracker"] += seconds_since(t0);
    rows.push_back(row);
  }

  // kill -9 at seeded points of a replay, then a restart to the end.
  {
    Row row;
    row.name = "kill -9 + restart (mapper)";
    const auto t0 = std::chrono::steady_clock::now();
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
      rusage ru{};
      if (wait4(pid, &status, WNOHANG, &ru) == pid) {
        g_cpu_by_exe["sextant-mapper"] += cpu_seconds(ru);
        scale *= 0.7;  // finished before the kill point: try earlier points
        continue;
      }
      kill(pid, SIGKILL);
      wait4(pid, &status, 0, &ru);
      g_cpu_by_exe["sextant-mapper"] += cpu_seconds(ru);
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
    wall_by["mapper"] += seconds_since(t0);
    rows.push_back(row);
  }

  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  std::printf("\nfault campaign, seed %llu, %d trials per daemon and payload/time class, %.0f s\n",
              static_cast<unsigned long long>(kSeed), trials, total_s);
  std::printf("%-38s %7s %8s %6s %13s %9s\n", "fault class", "trials", "crashes", "hangs",
              "silent wrong", "reported");
  int all_trials = 0;
  for (const Row& r : rows) {
    std::printf("%-38s %7d %8d %6d %13d %9d\n", r.name.c_str(), r.trials, r.crashes, r.hangs,
                r.silent_wrong, r.reported);
    all_trials += r.trials;
  }
  std::printf(
      "(reported: trials where the daemon's status flagged the fault; kill -9: restarts that "
      "restored a committed snapshot)\nby daemon:\n");
  for (const Row& r : by_daemon)
    std::printf("  %-42s %5d %8d %6d %13d %9d\n", r.name.c_str(), r.trials, r.crashes, r.hangs,
                r.silent_wrong, r.reported);
  std::printf("wall time by daemon (clean run, trials, file classes):");
  for (const auto& [name, sec] : wall_by) std::printf(" %s %.1f s", name.c_str(), sec);
  std::printf("\nCPU time by executable (user + system):");
  for (const auto& [name, sec] : g_cpu_by_exe) std::printf(" %s %.1f s", name.c_str(), sec);
  std::printf("\n");
  std::fflush(stdout);
  for (const Row& r : rows) {
    EXPECT_EQ(r.crashes, 0) << r.name;
    EXPECT_EQ(r.hangs, 0) << r.name;
    EXPECT_EQ(r.silent_wrong, 0) << r.name;
    for (const std::string& n : r.notes) ADD_FAILURE() << r.name << ": " << n;
  }
  EXPECT_GT(all_trials, 0);
}
