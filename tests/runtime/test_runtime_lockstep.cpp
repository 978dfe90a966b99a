// Lockstep replay: the echo daemon over one input log, in separate processes and in-process,
// gives byte-identical output logs whose contents match the input (scaled scans with the input
// timestamps, timers on log time, status counters equal to what the log holds).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sextant/daemon_status_t.hpp>
#include <sextant/pose2d_t.hpp>

#include "echo_daemon.hpp"
#include "runtime_test_support.hpp"

namespace rt = sextant::runtime;
using namespace rt::testing;

namespace {

constexpr std::int64_t kT0 = 1'700'000'000'000'000;  // [us] log start
constexpr std::int64_t kStep = 100'000;              // [us] 10 Hz

struct InputLog {
  std::string path;
  std::vector<LoggedEvent> events;
  std::vector<sextant::laser_scan_t> valid;  // scans the echo daemon must republish
  std::vector<std::int64_t> valid_times;     // their event timestamps
  int scan_events = 0, bad_decode = 0, nan_drops = 0;
};

// 300 events over 29.9 s of log time: scans, garbled scans, a foreign type on the scan
// channel, NaN scans, and traffic on an unrelated channel.
InputLog make_input(const std::string& name) {
  InputLog in;
  in.path = output_path(name);
  std::mt19937_64 rng(99);
  for (int i = 0; i < 300; ++i) {
    LoggedEvent e;
    e.eventnum = i;
    e.timestamp = kT0 + i * kStep;
    e.channel = "LASER_SCAN";
    auto scan = make_scan(90 + static_cast<int>(rng() % 271), rng(), e.timestamp, i % 3 == 0);
    e.data = encode(scan);
    if (i % 17 == 5) {
      e.data.resize(e.data.size() / 2);  // truncated
      ++in.bad_decode;
    } else if (i % 19 == 7) {
      sextant::pose2d_t pose;
      pose.utime = e.timestamp;
      e.data = encode(pose);  // wrong fingerprint
      ++in.bad_decode;
    } else if (i % 23 == 11) {
      scan.ranges[0] = std::numeric_limits<float>::quiet_NaN();
      e.data = encode(scan);
      ++in.nan_drops;
    } else if (i % 13 == 3) {
      e.channel = "OTHER";  // not subscribed: ignored, not counted
    } else {
      in.valid.push_back(scan);
      in.valid_times.push_back(e.timestamp);
    }
    if (e.channel == "LASER_SCAN") ++in.scan_events;
    in.events.push_back(std::move(e));
  }
  write_log(in.path, in.events);
  return in;
}

std::vector<std::string> replay_args(const InputLog& in, const std::string& out,
                                     double scale = 2.0) {
  return {"--replay_in=" + in.path, "--replay_out=" + out, "--status_period=1", "--save_period=0.5",
          "--scale=" + std::to_string(scale)};
}

int run_in_process(const std::vector<std::string>& args) {
  std::vector<std::string> all = {"echo"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<const char*> argv;
  for (const auto& a : all) argv.push_back(a.c_str());
  return echo_daemon_main(static_cast<int>(argv.size()), argv.data());
}

}  // namespace

TEST(RuntimeLockstep, TwoProcessesAndInProcessGiveByteIdenticalLogs) {
  const InputLog in = make_input("lockstep_in.lcm");
  const std::string a = output_path("lockstep_a.lcm"), b = output_path("lockstep_b.lcm"),
                    c = output_path("lockstep_c.lcm"), d = output_path("lockstep_scale3.lcm");
  const auto ra = run_child(echo_daemon_path(), replay_args(in, a), "lockstep_a");
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  const auto rb = run_child(echo_daemon_path(), replay_args(in, b), "lockstep_b");
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  ASSERT_EQ(run_in_process(replay_args(in, c)), 0);
  const std::string bytes_a = read_bytes(a);
  ASSERT_GT(bytes_a.size(), 10000u);
  EXPECT_TRUE(bytes_a == read_bytes(b)) << "two processes differ";
  EXPECT_TRUE(bytes_a == read_bytes(c)) << "in-process run differs from the processes";
  // The comparison can fail: another scale gives another log.
  ASSERT_EQ(run_in_process(replay_args(in, d, 3.0)), 0);
  EXPECT_FALSE(bytes_a == read_bytes(d));
}

TEST(RuntimeLockstep, OutputsMatchInputsTimersAndCounters) {
  const InputLog in = make_input("lockstep_in2.lcm");
  const std::string out = output_path("lockstep_check.lcm");
  ASSERT_EQ(run_in_process(replay_args(in, out)), 0);
  const auto events = read_log(out);
  ASSERT_FALSE(events.empty());

  std::vector<const LoggedEvent*> scans, checkpoints, statuses;
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].eventnum, static_cast<std::int64_t>(i));
    if (events[i].channel == "LASER_SCAN_ECHO")
      scans.push_back(&events[i]);
    else if (events[i].channel == "ECHO_CHECKPOINT")
      checkpoints.push_back(&events[i]);
    else if (events[i].channel == "SEXTANT_STATUS")
      statuses.push_back(&events[i]);
    else
      ADD_FAILURE() << "unexpected channel " << events[i].channel;
  }

  // Every valid scan, in order, stamped with the time of the input event that produced it.
  ASSERT_EQ(scans.size(), in.valid.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    EXPECT_EQ(scans[i]->timestamp, in.valid_times[i]);
    sextant::laser_scan_t s;
    ASSERT_EQ(s.decode(scans[i]->data.data(), 0, static_cast<int>(scans[i]->data.size())),
              static_cast<int>(scans[i]->data.size()));
    ASSERT_EQ(s.nranges, in.valid[i].nranges);
    for (std::size_t j = 0; j < s.ranges.size(); ++j)
      ASSERT_EQ(s.ranges[j], in.valid[i].ranges[j] * 2.0f);
  }

  // Timers on log time, by an independent simulation of "fire before the first event at or
  // past the due time, then the next grid point": events every 0.1 s, period 0.5 s.
  auto expected_fires = [&](std::int64_t period) {
    std::vector<std::int64_t> t;
    std::int64_t due = kT0 + period;
    for (const auto& e : in.events)
      if (e.timestamp >= due) {
        t.push_back(e.timestamp);
        while (due <= e.timestamp) due += period;
      }
    return t;
  };
  const auto cp = expected_fires(500'000);
  ASSERT_EQ(checkpoints.size(), cp.size());
  for (std::size_t i = 0; i < cp.size(); ++i) {
    EXPECT_EQ(checkpoints[i]->timestamp, cp[i]);
    sextant::pose2d_t p;
    ASSERT_GT(
        p.decode(checkpoints[i]->data.data(), 0, static_cast<int>(checkpoints[i]->data.size())), 0);
    EXPECT_EQ(p.utime, cp[i]);  // now_utime() is log time in lockstep
  }
  const auto st = expected_fires(1'000'000);
  ASSERT_EQ(statuses.size(), st.size() + 1);  // + the final one at exit
  sextant::daemon_status_t last;
  ASSERT_GT(
      last.decode(statuses.back()->data.data(), 0, static_cast<int>(statuses.back()->data.size())),
      0);
  const std::int64_t t_end = in.events.back().timestamp;
  EXPECT_EQ(statuses.back()->timestamp, t_end);
  EXPECT_EQ(last.utime, t_end);
  EXPECT_EQ(last.pid, 0);
  EXPECT_DOUBLE_EQ(last.uptime, static_cast<double>(t_end - kT0) * 1e-6);
  EXPECT_EQ(last.state, sextant::daemon_status_t::STATE_STOPPING);
  EXPECT_EQ(last.latency_p50, 0.0);
  EXPECT_EQ(last.latency_p99, 0.0);
  EXPECT_EQ(last.latency_max, 0.0);
  EXPECT_EQ(last.processed, static_cast<std::int64_t>(in.valid.size()));
  EXPECT_EQ(last.steady_state_allocations, 0);
  ASSERT_EQ(last.nchannels, 4);
  EXPECT_EQ(last.channels[0].channel, "LASER_SCAN");
  EXPECT_EQ(last.channels[0].messages, in.scan_events);
  EXPECT_EQ(last.channels[0].decode_errors, in.bad_decode);
  EXPECT_EQ(last.channels[0].dropped, in.bad_decode + in.nan_drops);
  EXPECT_EQ(last.channels[1].messages, static_cast<std::int64_t>(st.size()));  // earlier statuses
  EXPECT_EQ(last.channels[2].messages, static_cast<std::int64_t>(in.valid.size()));
  EXPECT_EQ(last.channels[3].messages, static_cast<std::int64_t>(cp.size()));
  EXPECT_EQ(last.detail, "echoed=" + std::to_string(in.valid.size()));
  // The first status came one period after the log start, still RUNNING.
  sextant::daemon_status_t first;
  ASSERT_GT(first.decode(statuses.front()->data.data(), 0,
                         static_cast<int>(statuses.front()->data.size())),
            0);
  EXPECT_EQ(first.state, sextant::daemon_status_t::STATE_RUNNING);
  EXPECT_EQ(first.utime, kT0 + 1'000'000);
}

TEST(RuntimeLockstep, TruncatedInputProcessesCompleteEventsThenExitsOne) {
  const InputLog in = make_input("lockstep_full.lcm");
  std::string bytes = read_bytes(in.path);
  const std::string cut = output_path("lockstep_cut.lcm");
  std::ofstream(cut, std::ios::binary)
      << bytes.substr(0, bytes.size() - 7);  // cut into the last event
  const std::string out = output_path("lockstep_cut_out.lcm");
  const auto r =
      run_child(echo_daemon_path(), {"--replay_in=" + cut, "--replay_out=" + out, "--scale=2"},
                "lockstep_cut");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("truncated or corrupt event"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(cut), std::string::npos) << r.err;
  // Everything before the damaged event was processed (the last input event is a valid scan).
  ASSERT_EQ(in.valid_times.back(), in.events.back().timestamp);
  int echoed = 0;
  for (const auto& e : read_log(out)) echoed += e.channel == "LASER_SCAN_ECHO";
  EXPECT_EQ(echoed, static_cast<int>(in.valid.size()) - 1);
}

TEST(RuntimeLockstep, BadReplayParametersExitTwoNamingTheField) {
  auto r = run_child(echo_daemon_path(), {"--replay_in=/nonexistent/in.lcm"}, "lockstep_missing");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("parameter 'replay_in': cannot open LCM log '/nonexistent/in.lcm'"),
            std::string::npos)
      << r.err;
  r = run_child(echo_daemon_path(), {"--replay_out=/tmp/x.lcm"}, "lockstep_noin");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'replay_out' needs 'replay_in'"), std::string::npos) << r.err;
  const InputLog in = make_input("lockstep_in3.lcm");
  r = run_child(echo_daemon_path(),
                {"--replay_in=" + in.path, "--replay_out=/nonexistent/dir/out.lcm"},
                "lockstep_badout");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("parameter 'replay_out': cannot create LCM log"), std::string::npos)
      << r.err;
}

TEST(RuntimeLockstep, EmptyInputLogEndsCleanly) {
  const std::string empty = output_path("lockstep_empty.lcm");
  std::ofstream(empty, std::ios::binary).flush();
  const std::string out = output_path("lockstep_empty_out.lcm");
  ASSERT_EQ(run_in_process({"--replay_in=" + empty, "--replay_out=" + out}), 0);
  const auto events = read_log(out);
  ASSERT_EQ(events.size(), 1u);  // only the final status
  EXPECT_EQ(events[0].channel, "SEXTANT_STATUS");
}

TEST(RuntimeLockstep, PassthroughChainsTwoDaemons) {
  const InputLog in = make_input("chain_in.lcm");
  const std::string first = output_path("chain_1.lcm"), second = output_path("chain_2.lcm");
  ASSERT_EQ(
      run_in_process({"--replay_in=" + in.path, "--replay_out=" + first, "--replay_passthrough"}),
      0);
  const auto one = read_log(first);
  // The input events, unchanged and in order; each echo right after the scan it came from.
  std::size_t next_input = 0, echoes = 0;
  for (std::size_t i = 0; i < one.size(); ++i) {
    const auto& e = one[i];
    if (e.channel == "LASER_SCAN" || e.channel == "OTHER") {
      ASSERT_LT(next_input, in.events.size());
      EXPECT_EQ(e.timestamp, in.events[next_input].timestamp);
      EXPECT_EQ(e.channel, in.events[next_input].channel);
      EXPECT_EQ(e.data, in.events[next_input].data);
      ++next_input;
    } else if (e.channel == "LASER_SCAN_ECHO") {
      ASSERT_GT(i, 0u);
      EXPECT_EQ(one[i - 1].channel, "LASER_SCAN");
      EXPECT_EQ(one[i - 1].timestamp, e.timestamp);
      ++echoes;
    }
  }
  EXPECT_EQ(next_input, in.events.size());
  EXPECT_EQ(echoes, in.valid.size());

  // A second daemon on the first one's output: ranges scaled twice.
  ASSERT_EQ(run_in_process({"--replay_in=" + first, "--replay_out=" + second,
                            "--scan_in=LASER_SCAN_ECHO", "--scan_out=LASER_SCAN_ECHO2",
                            "--status_channel=STATUS2", "--checkpoint_channel=CP2"}),
            0);
  std::size_t k = 0;
  for (const auto& e : read_log(second)) {
    if (e.channel != "LASER_SCAN_ECHO2") continue;
    ASSERT_LT(k, in.valid.size());
    EXPECT_EQ(e.timestamp, in.valid_times[k]);
    sextant::laser_scan_t s;
    ASSERT_GT(s.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
    for (std::size_t j = 0; j < s.ranges.size(); ++j)
      ASSERT_EQ(s.ranges[j], in.valid[k].ranges[j] * 4.0f);
    ++k;
  }
  EXPECT_EQ(k, in.valid.size());
}
