// StatusBoard (tools/monitor) on encoded daemon_status_t payloads: rates against the analytic
// difference quotient on the daemon's clock, restarts, the stale threshold, hostile payloads
// (every truncation, random bytes, a corrupted channel count) and JSON string escaping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sextant/daemon_status_t.hpp>
#include <sstream>
#include <vector>

#include "sextant/monitor/status_board.hpp"

namespace {
using sextant::daemon_status_t;
using sextant::monitor::StatusBoard;

sextant::channel_stats_t channel(const std::string& name, bool in, std::int64_t messages,
                                 std::int64_t dropped = 0, std::int64_t decode_errors = 0,
                                 std::int64_t queue_lost = 0, std::int64_t stamp_gaps = 0) {
  sextant::channel_stats_t c;
  c.channel = name;
  c.subscribed = in;
  c.messages = messages;
  c.dropped = dropped;
  c.decode_errors = decode_errors;
  c.bytes = messages * 100;
  c.queue_lost = queue_lost;
  c.stamp_gaps = stamp_gaps;
  return c;
}

daemon_status_t status(const std::string& name, int pid, double uptime,
                       std::vector<sextant::channel_stats_t> channels) {
  daemon_status_t m;
  m.utime = 1'700'000'000'000'000 + static_cast<std::int64_t>(uptime * 1e6);
  m.name = name;
  m.pid = pid;
  m.uptime = uptime;
  m.state = daemon_status_t::STATE_RUNNING;
  m.channels = std::move(channels);
  m.nchannels = static_cast<std::int32_t>(m.channels.size());
  m.processed = 0;
  m.latency_p50 = 250.0;
  m.latency_p99 = 1250.0;
  m.latency_max = 2000.0;
  m.steady_state_allocations = 0;
  return m;
}

std::vector<std::uint8_t> encode(const daemon_status_t& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

bool feed(StatusBoard& board, const daemon_status_t& m, double now) {
  const auto b = encode(m);
  return board.ingest(b.data(), b.size(), now);
}

TEST(StatusBoard, RatesAreDifferenceQuotientsOnTheDaemonClock) {
  StatusBoard board;
  ASSERT_TRUE(
      feed(board,
           status("mapper", 10, 10.0, {channel("SCAN", true, 100, 2, 1), channel("MAP", false, 5)}),
           0.0));
  auto rows = board.rows(0.0);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_FALSE(rows[0].channels[0].rate.has_value());  // one report: no rate yet
  // Received 3 s later (network delay) but 0.5 s later on the daemon's clock.
  ASSERT_TRUE(
      feed(board,
           status("mapper", 10, 10.5,
                  {channel("SCAN", true, 150, 7, 3, 11, 2), channel("MAP", false, 7, 0, 0, 5, 6)}),
           3.0));
  rows = board.rows(3.0);
  ASSERT_EQ(rows[0].channels.size(), 2u);
  EXPECT_DOUBLE_EQ(*rows[0].channels[0].rate, (150.0 - 100.0) / 0.5);
  EXPECT_DOUBLE_EQ(*rows[0].channels[1].rate, (7.0 - 5.0) / 0.5);
  EXPECT_EQ(rows[0].drops, 7);  // inputs only
  EXPECT_EQ(rows[0].decode_errors, 3);
  EXPECT_EQ(rows[0].lost, 11 + 2);  // inputs only
  EXPECT_EQ(rows[0].channels[0].queue_lost, 11);
  EXPECT_EQ(rows[0].channels[0].stamp_gaps, 2);
  EXPECT_EQ(rows[0].restarts, 0);
  EXPECT_EQ(rows[0].state, "running");
}

TEST(StatusBoard, NewPidOrSmallerUptimeIsARestartAndResetsRates) {
  StatusBoard board;
  ASSERT_TRUE(feed(board, status("localizer", 20, 5.0, {channel("ODOMETRY", true, 50)}), 0.0));
  ASSERT_TRUE(feed(board, status("localizer", 20, 6.0, {channel("ODOMETRY", true, 60)}), 1.0));
  ASSERT_TRUE(feed(board, status("localizer", 21, 0.5, {channel("ODOMETRY", true, 3)}), 2.0));
  auto r = board.rows(2.0)[0];
  EXPECT_EQ(r.restarts, 1);
  EXPECT_EQ(r.last->pid, 21);
  EXPECT_FALSE(r.channels[0].rate.has_value());  // never a rate across two processes
  // Same pid, uptime going back (a pid reused after a restart).
  ASSERT_TRUE(feed(board, status("localizer", 21, 0.2, {channel("ODOMETRY", true, 1)}), 3.0));
  EXPECT_EQ(board.rows(3.0)[0].restarts, 2);
  ASSERT_TRUE(feed(board, status("localizer", 21, 1.2, {channel("ODOMETRY", true, 11)}), 4.0));
  r = board.rows(4.0)[0];
  EXPECT_EQ(r.restarts, 2);
  EXPECT_DOUBLE_EQ(*r.channels[0].rate, 10.0);
}

TEST(StatusBoard, StaleExactlyAfterTheThreshold) {
  StatusBoard board(2.5);
  ASSERT_TRUE(feed(board, status("tracker", 30, 1.0, {}), 100.0));
  auto stopping = status("icp_odometry", 31, 1.0, {});
  stopping.state = daemon_status_t::STATE_STOPPING;
  ASSERT_TRUE(feed(board, stopping, 101.0));
  auto rows = board.rows(102.49);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].name, "icp_odometry");  // sorted by name
  EXPECT_EQ(rows[0].state, "stopping");
  EXPECT_EQ(rows[1].state, "running");
  EXPECT_FALSE(rows[1].stale);
  rows = board.rows(102.51);
  EXPECT_EQ(rows[1].state, "stale");
  EXPECT_TRUE(rows[1].stale);
  EXPECT_DOUBLE_EQ(rows[1].age, 102.51 - 100.0);
  EXPECT_EQ(rows[0].state, "stopping");
  EXPECT_EQ(board.rows(103.51)[0].state, "stale");
  // A new report makes it fresh again.
  ASSERT_TRUE(feed(board, status("tracker", 30, 5.0, {}), 104.0));
  EXPECT_EQ(board.rows(104.0)[1].state, "running");
}

TEST(StatusBoard, HostilePayloadsAreCountedAndChangeNothing) {
  StatusBoard board;
  const auto good =
      encode(status("mapper", 10, 1.0, {channel("SCAN", true, 1), channel("A", false, 1)}));
  for (std::size_t n = 0; n < good.size(); ++n)
    EXPECT_FALSE(board.ingest(good.data(), n, 0.0)) << "prefix of " << n << " bytes";
  EXPECT_EQ(board.bad_messages(), static_cast<std::int64_t>(good.size()));
  std::mt19937 rng(7);
  std::vector<std::uint8_t> junk(300);
  for (int k = 0; k < 200; ++k) {
    for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
    EXPECT_FALSE(board.ingest(junk.data(), junk.size(), 0.0));
  }
  // Trailing bytes after a valid message are not a valid message either.
  auto longer = good;
  longer.push_back(0);
  EXPECT_FALSE(board.ingest(longer.data(), longer.size(), 0.0));
  EXPECT_EQ(board.daemons(), 0u);
  EXPECT_TRUE(board.ingest(good.data(), good.size(), 0.0));
  EXPECT_EQ(board.daemons(), 1u);
  EXPECT_EQ(board.bad_messages(), static_cast<std::int64_t>(good.size()) + 201);
}

TEST(StatusBoard, ChannelCountGuardReadsTheCountOnTheWire) {
  // The count's offset, found without the guard's layout: the first byte where the encodings
  // of one message with 1 and with 2 channels differ is the count's last byte.
  auto one = status("mapper", 10, 1.0, {channel("SCAN", true, 1)});
  auto two = one;
  two.channels.push_back(channel("B", false, 1));
  two.nchannels = 2;
  const auto a = encode(one), b = encode(two);
  std::size_t at = 0;
  while (a[at] == b[at]) ++at;
  ASSERT_GE(at, 3u);
  const std::size_t count_at = at - 3;  // big-endian int32
  EXPECT_TRUE(sextant::monitor::channel_count_fits(a.data(), a.size()));
  EXPECT_TRUE(sextant::monitor::channel_count_fits(b.data(), b.size()));
  for (const std::uint32_t count : {1u << 20, 1u << 30, 0x80000000u, 3u}) {
    auto bad = a;
    for (int k = 0; k < 4; ++k)
      bad[count_at + k] = static_cast<std::uint8_t>(count >> (24 - 8 * k));
    EXPECT_FALSE(sextant::monitor::channel_count_fits(bad.data(), bad.size())) << count;
    StatusBoard board;
    EXPECT_FALSE(board.ingest(bad.data(), bad.size(), 0.0));
    EXPECT_EQ(board.bad_messages(), 1);
  }
}

TEST(StatusBoard, TableAndJsonShowEveryDaemon) {
  StatusBoard board;
  auto m = status("mapper", 4242, 3723.0, {channel("LIDAR_FRONT", true, 10, 4, 0, 31, 7)});
  m.last_error = "scan: time went \"backwards\"\n";
  m.steady_state_allocations = 9;
  ASSERT_TRUE(feed(board, m, 0.0));
  ASSERT_TRUE(feed(board, status("localizer", 4243, 2.0, {}), 0.0));
  const std::string t = board.table(0.0, 0);
  EXPECT_NE(t.find("1:02:03"), std::string::npos) << t;  // 3723 s
  EXPECT_NE(t.find("4242"), std::string::npos);
  EXPECT_NE(t.find("LIDAR_FRONT -"), std::string::npos);  // no rate from one report
  EXPECT_NE(t.find("0.25"), std::string::npos);           // p50 250 us in ms
  EXPECT_NE(t.find("1.25"), std::string::npos);
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 3);  // header + 2 rows; the error's \n removed
  for (std::size_t w : {20u, 60u}) {
    const std::string cut = board.table(0.0, w);
    std::size_t b = 0;
    for (auto e = cut.find('\n'); e != std::string::npos; b = e + 1, e = cut.find('\n', b))
      EXPECT_LE(e - b, w);
  }
  const std::string j = board.json(0.0);
  EXPECT_NE(j.find("{\"name\":\"localizer\",\"pid\":4243,\"state\":\"running\",\"stale\":false"),
            std::string::npos)
      << j;
  EXPECT_NE(j.find("\"last_error\":\"scan: time went \\\"backwards\\\"\\u000a\""),
            std::string::npos)
      << j;
  EXPECT_NE(j.find("\"drops\":4,"), std::string::npos);
  EXPECT_NE(j.find("\"lost\":38,"), std::string::npos) << j;
  EXPECT_NE(j.find("\"queue_lost\":31,\"stamp_gaps\":7,"), std::string::npos) << j;
  EXPECT_NE(t.find(" 38 "), std::string::npos) << t;  // the LOST column
  EXPECT_NE(j.find("\"steady_state_allocations\":9,"), std::string::npos);
  EXPECT_NE(j.find("\"rate_hz\":null"), std::string::npos);
  EXPECT_LT(j.find("localizer"), j.find("mapper"));
}

TEST(StatusBoard, NonFiniteNumbersPrintAsDashAndNull) {
  StatusBoard board;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto m = status("bad", 1, nan, {channel("IN", true, 5)});
  m.latency_p50 = std::numeric_limits<double>::infinity();
  ASSERT_TRUE(feed(board, m, 0.0));
  m.uptime = 1e300;
  ASSERT_TRUE(feed(board, m, 0.5));
  const auto t = board.table(0.5, 0);
  // The row of "bad", column by column (no <regex>: GCC 12 warns inside it under -O1 ASan).
  const auto row_at = t.find("\nbad ");
  ASSERT_NE(row_at, std::string::npos) << t;
  std::istringstream row(t.substr(row_at + 1, t.find('\n', row_at + 1) - row_at - 1));
  std::vector<std::string> cols;
  for (std::string w; row >> w && cols.size() < 9;) cols.push_back(w);
  EXPECT_EQ(cols,
            (std::vector<std::string>{"bad", "1", "running", "-", "inf", "1.25", "0", "0", "0"}))
      << t;
  const auto j = board.json(0.5);
  EXPECT_NE(j.find("\"uptime_s\":1e+300,"), std::string::npos) << j;
  EXPECT_NE(j.find("\"latency_p50_us\":null,"), std::string::npos) << j;
  EXPECT_NE(j.find("\"rate_hz\":null"), std::string::npos) << j;  // no rate across a NaN uptime
}

TEST(StatusBoard, JsonStringsFollowRfc8259) {
  using sextant::monitor::json_string;
  EXPECT_EQ(json_string(""), "\"\"");
  EXPECT_EQ(json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_string(std::string("\x01\t\x1f\x7f", 4)), "\"\\u0001\\u0009\\u001f\\u007f\"");
  EXPECT_EQ(json_string("\xC2\xB5s"), "\"\xC2\xB5s\"");                // valid UTF-8 passes
  EXPECT_EQ(json_string("\xE2\x82\xAC"), "\"\xE2\x82\xAC\"");          // 3 bytes
  EXPECT_EQ(json_string("x\xFFy"), "\"x\xEF\xBF\xBDy\"");              // invalid byte -> U+FFFD
  EXPECT_EQ(json_string("\xE2\x82"), "\"\xEF\xBF\xBD\xEF\xBF\xBD\"");  // truncated sequence
}

}  // namespace

double cpu_of_4242(int pid) { return pid == 4242 ? 1.5 : std::nan(""); }

TEST(StatusBoard, ReportListsEveryChannelAndTheCpuShare) {
  StatusBoard board;
  auto m =
      status("mapper", 4242, 60.0,
             {channel("LIDAR_FRONT", true, 1000, 4, 1, 31, 7), channel("MAP_GRID", false, 12)});
  m.processed = 996;
  ASSERT_TRUE(feed(board, m, 0.0));
  ASSERT_TRUE(feed(board, status("localizer", 77, 2.0, {}), 0.0));
  const std::string r = board.report(0.0, &cpu_of_4242);
  EXPECT_NE(r.find("== mapper  pid 4242  running  uptime 60.0 s  processed 996\n"),
            std::string::npos)
      << r;
  // messages, dropped, decode errors, queue_lost, stamp_gaps in that order.
  EXPECT_NE(r.find("  LIDAR_FRONT          in         1000        4       1       31      7 \n"),
            std::string::npos)
      << r;
  EXPECT_NE(r.find("  MAP_GRID             out          12        0       0        0      0 \n"),
            std::string::npos)
      << r;
  EXPECT_NE(r.find("latency p50 0.250 ms  p99 1.250 ms  max 2.000 ms"), std::string::npos) << r;
  EXPECT_NE(r.find("cpu 1.50 s = 2.50 % of one core"), std::string::npos) << r;  // 1.5 s / 60 s
  // No CPU figure for a process this host cannot see.
  const auto loc = r.find("== localizer"), map = r.find("== mapper");
  ASSERT_LT(loc, map);  // sorted by name
  EXPECT_EQ(r.substr(loc, map - loc).find("cpu"), std::string::npos) << r;
}
