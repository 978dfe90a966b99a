#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "sextant/logplayer/player_options.hpp"
#include "sextant/logplayer/reorder_buffer.hpp"
#include "sextant/logplayer/replay_clock.hpp"

namespace lp = sextant::logplayer;

// Oracle: with events displaced by less than the window, the buffer's output equals a stable
// sort by utime; displaced further, everything still comes out and lateness is counted.
TEST(LogplayerReorder, MatchesStableSortWithinWindow) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::int64_t> t;
    std::int64_t base = 0;
    for (int i = 0; i < 500; ++i) {
      base += static_cast<std::int64_t>(rng() % 1000);
      t.push_back(base - static_cast<std::int64_t>(rng() % 5000));  // jitter < window
    }
    lp::ReorderBuffer buf(5000);
    std::vector<std::int64_t> out;
    lp::Event ev;
    for (std::size_t i = 0; i < t.size(); ++i) {
      lp::Event in;
      in.utime = t[i];
      in.data = {static_cast<std::uint8_t>(i & 0xff), static_cast<std::uint8_t>(i >> 8)};
      buf.push(std::move(in));
      while (buf.pop(ev, false)) out.push_back(ev.data[0] | (ev.data[1] << 8));
    }
    while (buf.pop(ev, true)) out.push_back(ev.data[0] | (ev.data[1] << 8));
    std::vector<std::int64_t> idx(t.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::int64_t>(i);
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::int64_t a, std::int64_t b) { return t[a] < t[b]; });
    ASSERT_EQ(out, idx);
    EXPECT_EQ(buf.out_of_order(), 0u);
  }
  lp::ReorderBuffer small(10);
  lp::Event e;
  for (std::int64_t u : {100, 200, 50}) {
    lp::Event in;
    in.utime = u;
    small.push(std::move(in));
    while (small.pop(e, false)) {
    }
  }
  while (small.pop(e, true)) {
  }
  EXPECT_EQ(small.out_of_order(), 1u);  // 50 arrived after 100 and 200 were due
}

TEST(LogplayerClock, DeadlinesFollowSpeed) {
  lp::ReplayClock c(2.0);
  c.anchor(1'000'000, 5'000'000'000);
  EXPECT_EQ(c.deadline_ns(1'000'000), 5'000'000'000);
  EXPECT_EQ(c.deadline_ns(3'000'000), 6'000'000'000);  // 2 s of log at speed 2 = 1 s
  lp::ReplayClock fast(0.0);
  fast.anchor(0, 42);
  EXPECT_EQ(fast.deadline_ns(123456789), 42);
  std::atomic<bool> stop{false};
  const std::int64_t t0 = lp::monotonic_now_ns();
  ASSERT_TRUE(lp::sleep_until(t0 + 2'000'000, 200'000, stop));
  EXPECT_GE(lp::monotonic_now_ns(), t0 + 2'000'000);  // never early (lateness is not asserted)
  stop = true;
  EXPECT_FALSE(lp::sleep_until(t0 + 10'000'000'000, 200'000, stop));
}

namespace {
std::string parse(std::vector<const char*> args, lp::PlayerOptions& o, bool converter = false) {
  return lp::parse_player_options(static_cast<int>(args.size()), args.data(), converter, o);
}
}  // namespace

TEST(LogplayerOptions, ParsesAndRejects) {
  lp::PlayerOptions o;
  ASSERT_EQ(parse({"--speed", "0", "--start", "1.5", "--end", "20", "--loop", "--channels", "A,B",
                   "--rename", "A=C", "--lenient", "--lcm-url", "udpm://239.255.76.67:7667?ttl=0",
                   "in.clf"},
                  o),
            "");
  EXPECT_EQ(o.speed, 0.0);
  EXPECT_EQ(o.start_s, 1.5);
  EXPECT_EQ(o.end_s, 20.0);
  EXPECT_TRUE(o.loop);
  EXPECT_EQ(o.channels.size(), 2u);
  EXPECT_EQ(o.rename.at("A"), "C");
  EXPECT_EQ(o.source.policy, sextant::datasets::ReadPolicy::kLenient);
  EXPECT_EQ(o.input, "in.clf");
  lp::PlayerOptions p;
  EXPECT_EQ(parse({"--speed", "-1", "x"}, p), "--speed: '-1' is not a number >= 0");
  lp::PlayerOptions q;
  EXPECT_EQ(parse({"--rename", "AB", "x"}, q), "--rename: expected FROM=TO, got 'AB'");
  lp::PlayerOptions r;
  EXPECT_EQ(parse({"--bogus", "x"}, r), "unknown option '--bogus' (see --help)");
  lp::PlayerOptions s;
  EXPECT_EQ(parse({"--start", "5", "--end", "2", "x"}, s), "--end must be greater than --start");
  lp::PlayerOptions t;
  EXPECT_EQ(parse({"in", "out"}, t, true), "");
  EXPECT_EQ(t.write_path, "out");
  EXPECT_EQ(t.speed, 0.0);
  lp::PlayerOptions u;
  EXPECT_EQ(parse({"--loop", "in", "out"}, u, true), "unknown option '--loop' (see --help)");
  lp::PlayerOptions v;
  EXPECT_EQ(parse({}, v), "expected one INPUT (see --help)");
  lp::PlayerOptions w;
  EXPECT_EQ(w.source.carmen.odometry_source, lp::OdometrySource::kOdomRecords);
  EXPECT_EQ(parse({"--odometry-source", "laser", "in", "out"}, w, true), "");
  EXPECT_EQ(w.source.carmen.odometry_source, lp::OdometrySource::kScans);
  lp::PlayerOptions x;
  EXPECT_EQ(parse({"--odometry-source", "wheels", "in"}, x),
            "--odometry-source: expected odom, laser or both, got 'wheels'");
  lp::PlayerOptions y;
  EXPECT_EQ(parse({"--scan-odometry", "in"}, y), "");
  EXPECT_EQ(y.source.carmen.odometry_source, lp::OdometrySource::kBoth);
}
