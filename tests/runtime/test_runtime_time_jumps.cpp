// The runtime's time-jump policy (time_guard.hpp) in lockstep replay, through the echo daemon:
// a single absurd stamp (3 h ahead, INT64_MAX, INT64_MIN) is held back and discarded, so it
// never reaches the handler; a real clock step (back or forward) is confirmed by the next
// message, the on_time_jump hooks run once, and no message is lost or reordered; timers keep
// running when the log time itself jumps. Plus TimeGuard against its specification.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <sextant/daemon_status_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <string>
#include <vector>

#include "echo_daemon.hpp"
#include "runtime_test_support.hpp"

namespace rt = sextant::runtime;
using namespace rt::testing;

namespace {

constexpr std::int64_t kT0 = 1'700'000'000'000'000;  // [us]
constexpr std::int64_t kStep = 100'000;              // [us] 10 Hz
constexpr std::int64_t kHours3 = 3LL * 3600 * 1'000'000;
constexpr int kScans = 200;

// kScans scans at 10 Hz; stamp(i) gives message utime, event(i) the event timestamp.
template <class Stamp, class EventTime>
std::string make_log(const std::string& name, Stamp stamp, EventTime event_time) {
  std::vector<LoggedEvent> events;
  for (int i = 0; i < kScans; ++i) {
    LoggedEvent e;
    e.eventnum = i;
    e.timestamp = event_time(i);
    e.channel = "LASER_SCAN";
    e.data = encode(make_scan(30, static_cast<std::uint64_t>(i), stamp(i)));
    events.push_back(std::move(e));
  }
  const std::string path = output_path(name);
  write_log(path, events);
  return path;
}

struct ReplayRun {
  int rc = -1;
  std::vector<std::int64_t> echoed_stamps;     // utime of every echoed scan, in output order
  std::vector<std::int64_t> checkpoint_times;  // event timestamps of the timer's outputs
  std::vector<rt::TimeJump> jumps;             // hook calls (channel copied below)
  std::vector<std::string> jump_channels;
  rt::ChannelCounters scan_counters;
  sextant::daemon_status_t last_status;
};

ReplayRun replay(const std::string& in, const std::string& tag, double window = 5.0) {
  ReplayRun r;
  const std::string out = output_path(tag + "_out.lcm");
  const std::vector<std::string> args = {"echo", "--replay_in=" + in, "--replay_out=" + out,
                                         "--save_period=0.5",
                                         "--time_jump_window=" + std::to_string(window)};
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  EchoDaemon echo;
  if (auto rc = echo.configure(static_cast<int>(argv.size()), argv.data())) {
    r.rc = *rc;
    return r;
  }
  echo.daemon().on_time_jump([&](const rt::TimeJump& j) {
    r.jumps.push_back(j);
    r.jump_channels.emplace_back(j.channel);
  });
  r.rc = echo.daemon().run();
  for (const auto& c : echo.daemon().channels())
    if (c.channel == "LASER_SCAN") r.scan_counters = c;
  for (const LoggedEvent& e : read_log(out)) {
    if (e.channel == "LASER_SCAN_ECHO") {
      sextant::laser_scan_t s;
      EXPECT_GT(s.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
      r.echoed_stamps.push_back(s.utime);
    } else if (e.channel == "ECHO_CHECKPOINT") {
      r.checkpoint_times.push_back(e.timestamp);
    } else if (e.channel == "SEXTANT_STATUS") {
      EXPECT_GT(r.last_status.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
    }
  }
  return r;
}

std::int64_t normal(int i) { return kT0 + i * kStep; }

TEST(RuntimeTimeJumps, SingleAbsurdStampsAreDiscardedAndLaterMessagesFlow) {
  const std::int64_t absurd[] = {kT0 + 50 * kStep + kHours3,
                                 std::numeric_limits<std::int64_t>::max(),
                                 std::numeric_limits<std::int64_t>::min(), 0};
  int n = 0;
  for (const std::int64_t bad : absurd) {
    SCOPED_TRACE("stamp " + std::to_string(bad));
    const std::string log = make_log(
        "absurd" + std::to_string(n) + ".lcm", [&](int i) { return i == 50 ? bad : normal(i); },
        normal);
    const ReplayRun r = replay(log, "absurd" + std::to_string(n++));
    EXPECT_EQ(r.rc, 0);
    std::vector<std::int64_t> expected;
    for (int i = 0; i < kScans; ++i)
      if (i != 50) expected.push_back(normal(i));
    EXPECT_EQ(r.echoed_stamps, expected);  // every other scan, in order, none after it blocked
    EXPECT_EQ(r.scan_counters.messages, kScans);
    EXPECT_EQ(r.scan_counters.dropped, 1);
    EXPECT_EQ(r.scan_counters.time_jumps, 1);
    EXPECT_TRUE(r.jumps.empty());  // nothing to reset: the daemon never saw the stamp
    EXPECT_EQ(r.last_status.detail, "echoed=199 time_jumps=1");
    EXPECT_NE(r.last_status.last_error.find("was a single jump: discarded"), std::string::npos)
        << r.last_status.last_error;
  }
}

TEST(RuntimeTimeJumps, ClockStepsAreConfirmedHookedAndLoseNothing) {
  for (const std::int64_t step : {-kHours3, kHours3, std::int64_t{-10 * 1000000}}) {
    SCOPED_TRACE("step " + std::to_string(step));
    auto stamp = [&](int i) { return normal(i) + (i >= 100 ? step : 0); };
    const std::string log = make_log("step.lcm", stamp, normal);
    const ReplayRun r = replay(log, "step");
    EXPECT_EQ(r.rc, 0);
    std::vector<std::int64_t> expected;
    for (int i = 0; i < kScans; ++i) expected.push_back(stamp(i));
    EXPECT_EQ(r.echoed_stamps, expected);  // the held scan is released before the next one
    EXPECT_EQ(r.scan_counters.dropped, 0);
    EXPECT_EQ(r.scan_counters.time_jumps, 1);
    ASSERT_EQ(r.jumps.size(), 1u);
    EXPECT_EQ(r.jump_channels[0], "LASER_SCAN");
    EXPECT_EQ(r.jumps[0].from_utime, normal(99));
    EXPECT_EQ(r.jumps[0].to_utime, stamp(100));
  }
  // A step within the window is ordinary time: nothing held, nothing reported.
  auto small = [](int i) { return normal(i) - (i >= 100 ? 4'000'000 : 0); };
  const ReplayRun r = replay(make_log("small_step.lcm", small, normal), "small_step");
  EXPECT_EQ(r.scan_counters.time_jumps, 0);
  EXPECT_TRUE(r.jumps.empty());
  EXPECT_EQ(r.echoed_stamps.size(), static_cast<std::size_t>(kScans));
}

// A quiet channel is not a jump: messages 60 s apart (twice the window), each received 60 s
// after the last (an operator request, odometry sent only while moving), all pass at once.
// The same stamps with the log time advancing normally are jumps (control).
TEST(RuntimeTimeJumps, AQuietChannelIsNotAJump) {
  constexpr std::int64_t kQuiet = 60 * 1000000;
  auto sparse = [](int i) { return kT0 + i * kQuiet; };
  const ReplayRun quiet = replay(make_log("quiet.lcm", sparse, sparse), "quiet");
  EXPECT_EQ(quiet.rc, 0);
  std::vector<std::int64_t> expected;
  for (int i = 0; i < kScans; ++i) expected.push_back(sparse(i));
  EXPECT_EQ(quiet.echoed_stamps, expected);
  EXPECT_EQ(quiet.scan_counters.time_jumps, 0);
  EXPECT_EQ(quiet.scan_counters.dropped, 0);
  EXPECT_TRUE(quiet.jumps.empty());

  const ReplayRun stamped = replay(make_log("quiet_stamps.lcm", sparse, normal), "quiet_stamps");
  EXPECT_GT(stamped.scan_counters.time_jumps, 0);
}

TEST(RuntimeTimeJumps, WindowZeroPassesEverything) {
  const std::string log = make_log(
      "off.lcm",
      [](int i) { return i == 50 ? std::numeric_limits<std::int64_t>::max() : normal(i); }, normal);
  const ReplayRun r = replay(log, "off", 0.0);
  EXPECT_EQ(r.echoed_stamps.size(), static_cast<std::size_t>(kScans));
  EXPECT_EQ(r.scan_counters.time_jumps, 0);
}

TEST(RuntimeTimeJumps, TimersKeepRunningWhenTheLogTimeJumps) {
  // Event 50 is stamped INT64_MAX (the log time itself), then 3 h back for 50 events, then the
  // normal time again.
  auto event_time = [](int i) {
    if (i == 50) return std::numeric_limits<std::int64_t>::max();
    return normal(i) - (i > 100 && i <= 150 ? kHours3 : 0);
  };
  const ReplayRun r = replay(make_log("log_time.lcm", normal, event_time), "log_time");
  EXPECT_EQ(r.rc, 0);
  EXPECT_EQ(r.echoed_stamps.size(), static_cast<std::size_t>(kScans));
  // Checkpoints every 0.5 s of log time in each of the three stretches (5 s each at least):
  // count those within each stretch.
  auto count_in = [&](std::int64_t a, std::int64_t b) {
    int n = 0;
    for (std::int64_t t : r.checkpoint_times) n += t >= a && t <= b;
    return n;
  };
  EXPECT_GE(count_in(normal(51), normal(100)), 8);                       // after INT64_MAX
  EXPECT_GE(count_in(normal(101) - kHours3, normal(150) - kHours3), 8);  // 3 h back
  EXPECT_GE(count_in(normal(151), normal(199)), 8);                      // forward again
  EXPECT_EQ(r.last_status.utime, normal(199));
}

TEST(RuntimeTimeGuard, VerdictsFollowTheSpecification) {
  using V = rt::TimeGuard::Verdict;
  constexpr std::int64_t w = 1000;
  rt::TimeGuard g;
  EXPECT_EQ(g.admit(5'000, w), V::kPass);  // the first stamp is the base
  EXPECT_EQ(g.admit(5'900, w), V::kPass);  // within the window
  EXPECT_EQ(g.admit(5'000, w), V::kPass);  // back, within the window
  EXPECT_EQ(g.admit(9'000, w), V::kHold);  // 4000 ahead
  EXPECT_EQ(g.held_utime(), 9'000);
  EXPECT_EQ(g.admit(20'000, w), V::kHold);  // neither: replaces the held one
  EXPECT_EQ(g.admit(5'500, w), V::kOutlier);
  EXPECT_FALSE(g.holding());
  EXPECT_EQ(g.base(), 5'500);
  EXPECT_EQ(g.admit(-1'000'000, w), V::kHold);
  EXPECT_EQ(g.admit(-999'500, w), V::kConfirmed);
  EXPECT_EQ(g.previous_base(), 5'500);
  EXPECT_EQ(g.base(), -999'500);
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  constexpr auto kMin = std::numeric_limits<std::int64_t>::min();
  EXPECT_EQ(rt::TimeGuard::distance(kMax, kMin), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(rt::TimeGuard::distance(kMin, kMax), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(rt::TimeGuard::distance(-3, 4), 7u);
  EXPECT_EQ(g.admit(kMax, w), V::kHold);
  EXPECT_EQ(g.admit(kMin, w), V::kHold);
  EXPECT_EQ(g.admit(kMin + 1, w), V::kConfirmed);
  // Against a direct model on seeded random streams (mostly continuous, some jumps).
  std::mt19937_64 rng(5);
  rt::TimeGuard h;
  bool has = false, holding = false;
  std::int64_t base = 0, held = 0, t = 0;
  for (int i = 0; i < 100000; ++i) {
    const auto r = rng() % 100;
    t = r < 90   ? t + static_cast<std::int64_t>(rng() % 700)
        : r < 95 ? t + static_cast<std::int64_t>(rng() % 100000) - 50000
                 : static_cast<std::int64_t>(rng());
    const auto near = [&](std::int64_t a, std::int64_t b) {
      return (a > b ? static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b)
                    : static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a)) <= 1000u;
    };
    V want;
    if (!has) {
      has = true, base = t, want = V::kPass;
    } else if (holding && near(t, held)) {
      holding = false, base = t, want = V::kConfirmed;
    } else if (holding && near(t, base)) {
      holding = false, base = t, want = V::kOutlier;
    } else if (holding) {
      held = t, want = V::kHold;
    } else if (near(t, base)) {
      base = t, want = V::kPass;
    } else {
      holding = true, held = t, want = V::kHold;
    }
    ASSERT_EQ(h.admit(t, 1000), want) << "i=" << i;
    if (want == V::kConfirmed || want == V::kOutlier) t = base;
  }
}

}  // namespace
