// The runtime as a user sees it: the runtime_echo_daemon process's exit codes and messages
// for --help, bad configuration and signals, LCM's live file:// provider, and udpm between
// processes (player -> daemon -> logger) in a private network namespace.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sextant/daemon_status_t.hpp>

#include "../common/live_netns_script.hpp"
#include "echo_daemon.hpp"
#include "runtime_test_support.hpp"
#include "sextant/io/params.hpp"

namespace rt = sextant::runtime;
using namespace rt::testing;

TEST(RuntimeProcess, HelpListsEveryParameterAndExitsZero) {
  const auto r = run_child(echo_daemon_path(), {"--help"}, "help");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The table as the daemon builds it, in-process, is the oracle for the help text.
  EchoDaemon echo;
  const char* argv[] = {"echo", "--lcm_url=memq://"};
  ASSERT_EQ(echo.configure(2, argv), std::nullopt);
  EXPECT_NE(r.out.find("Usage: echo"), std::string::npos);
  EXPECT_NE(r.out.find("Test daemon: republishes laser scans"), std::string::npos);
  EXPECT_NE(r.out.find("--config FILE"), std::string::npos);
  for (const char* name : {"lcm_url", "status_channel", "status_period", "replay_in", "replay_out",
                           "replay_passthrough", "alloc_warmup", "queue_capacity", "scan_in",
                           "scan_out", "checkpoint_channel", "scale", "save_period", "max_beams",
                           "shutdown_marker", "throw_on_empty"})
    EXPECT_NE(r.out.find(sextant::io::flag_name(name) + "=<"), std::string::npos) << name;
  EXPECT_NE(r.out.find("factor applied to finite ranges\n      default: 2, range [0, 100]"),
            std::string::npos)
      << r.out;
}

TEST(RuntimeProcess, BadConfigurationExitsTwoNamingFileLineAndField) {
  const std::string conf = output_path("bad.conf");
  std::ofstream(conf) << "# echo daemon\nscale = 3\nsacle = 4\n";
  auto r = run_child(echo_daemon_path(), {"--config", conf}, "badconf");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(conf + ":3: unknown parameter 'sacle'"), std::string::npos) << r.err;

  r = run_child(echo_daemon_path(), {"--scale=500"}, "badrange");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("command line: --scale = 500 is outside [0, 100]"), std::string::npos)
      << r.err;

  r = run_child(echo_daemon_path(), {"--scan_out=LASER_SCAN"}, "badvalidate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("invalid configuration: scan_out: must differ from scan_in"),
            std::string::npos)
      << r.err;

  r = run_child(echo_daemon_path(), {"--lcm_url=bogus://nothing"}, "badurl");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("parameter 'lcm_url': cannot create LCM for 'bogus://nothing'"),
            std::string::npos)
      << r.err;
}

TEST(RuntimeProcess, PrintConfigReadsBackAndEffectiveConfigIsPrinted) {
  const auto printed =
      run_child(echo_daemon_path(), {"--print-config", "--scale=3.5", "--scan_in=A"}, "print");
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  EXPECT_NE(printed.out.find("scale = 3.5\n"), std::string::npos) << printed.out;
  const std::string conf = output_path("printed.conf");
  std::ofstream(conf) << printed.out;
  // Reading it back gives the same effective configuration (checked on the start-up line).
  const std::string marker = output_path("print_marker");
  const auto r = run_child(echo_daemon_path(),
                           {"--config=" + conf, "--lcm_url=memq://", "--shutdown_marker=" + marker},
                           "print_run", 100);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("effective config: lcm_url=memq:// "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" scan_in=A "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" scale=3.5 "), std::string::npos) << r.err;
}

TEST(RuntimeProcess, SignalsGiveExitZeroAndRunTheShutdownHook) {
  for (int signo : {SIGTERM, SIGINT}) {
    const std::string marker = output_path("proc_marker_" + std::to_string(signo));
    std::filesystem::remove(marker);
    const auto r =
        run_child(echo_daemon_path(), {"--lcm_url=memq://", "--shutdown_marker=" + marker},
                  "signal_" + std::to_string(signo), 200, signo);
    EXPECT_EQ(r.exit_code, 0) << "signal " << signo << ": " << r.err;
    EXPECT_EQ(read_bytes(marker), "echoed=0\n");
  }
}

TEST(RuntimeProcess, LiveFileProviderDeliversTheLog) {
  // LCM's own file:// provider (live semantics, speed=0 = as fast as possible) on a log of
  // valid scans; the shutdown marker reports how many the daemon echoed.
  const std::string log = output_path("fileprov.lcm");
  std::vector<LoggedEvent> events;
  for (int i = 0; i < 50; ++i) {
    LoggedEvent e;
    e.timestamp = 1'000'000 + i * 10'000;
    e.channel = "LASER_SCAN";
    e.data = encode(make_scan(180, static_cast<std::uint64_t>(i), e.timestamp));
    events.push_back(std::move(e));
  }
  write_log(log, events);
  const std::string marker = output_path("fileprov_marker");
  std::filesystem::remove(marker);
  const auto r = run_child(echo_daemon_path(),
                           {"--lcm_url=file://" + log + "?speed=0", "--shutdown_marker=" + marker},
                           "fileprov", 1500);
  EXPECT_EQ(r.exit_code, 0) << r.err;  // the end of the log is an orderly stop
  EXPECT_NE(r.err.find("end of the file:// log"), std::string::npos) << r.err;
  EXPECT_EQ(read_bytes(marker), "echoed=50\n") << r.err;
}

TEST(RuntimeProcess, LiveUdpmBetweenProcessesInAPrivateNetworkNamespace) {
  // The real transport: lcm-logplayer -> udpm -> echo daemon -> udpm -> lcm-logger, inside
  // `unshare -n` (loopback only, multicast routed on lo) so no traffic leaves the host.
  if (std::system("unshare -n true >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "unshare -n not permitted here";
  if (std::system("command -v lcm-logger >/dev/null && command -v lcm-logplayer >/dev/null") != 0)
    GTEST_SKIP() << "missing lcm-logger / lcm-logplayer";
  const std::string in = output_path("udpm_in.lcm"), rec = output_path("udpm_rec.lcm"),
                    marker = output_path("udpm_marker"), rc_file = output_path("udpm_rc"),
                    script = output_path("udpm.sh"), err = output_path("udpm_daemon.stderr");
  std::vector<LoggedEvent> events;
  for (int i = 0; i < 50; ++i) {
    LoggedEvent e;
    e.timestamp = 1'000'000 + i * 10'000;  // 100 Hz
    e.channel = "LASER_SCAN";
    e.data = encode(make_scan(361, static_cast<std::uint64_t>(i), e.timestamp));
    events.push_back(std::move(e));
  }
  write_log(in, events);
  for (const auto& f : {rec, marker, rc_file}) std::filesystem::remove(f);
  sextant::testing::LiveNetnsRun run_spec;
  // All three on LCM's default URL (the daemon's lcm_url = "" path); Debian's lcm-logger 1.3.1
  // rejects its documented -l option.
  run_spec.recording = rec;
  run_spec.daemon = "'" + echo_daemon_path() + "' --status_period=0.1 --shutdown_marker='" +
                    marker + "' 2>'" + err + "'";
  run_spec.player = "lcm-logplayer '" + in + "'";
  run_spec.rc_file = rc_file;
  std::ofstream(script) << sextant::testing::live_netns_script(run_spec);
  ASSERT_EQ(std::system(("unshare -n sh '" + script + "'").c_str()), 0) << read_bytes(err);
  EXPECT_EQ(read_bytes(rc_file), "0\n") << read_bytes(err);
  EXPECT_EQ(read_bytes(marker), "echoed=50\n") << read_bytes(err);

  std::vector<const LoggedEvent*> scans, echoes, statuses;
  const auto recorded = read_log(rec);
  for (const auto& e : recorded) {
    if (e.channel == "LASER_SCAN") scans.push_back(&e);
    if (e.channel == "LASER_SCAN_ECHO") echoes.push_back(&e);
    if (e.channel == "SEXTANT_STATUS") statuses.push_back(&e);
  }
  ASSERT_EQ(scans.size(), events.size());
  ASSERT_EQ(echoes.size(), events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(scans[i]->data, events[i].data);  // the player's payloads, unchanged
    sextant::laser_scan_t src, out;
    ASSERT_GT(src.decode(events[i].data.data(), 0, static_cast<int>(events[i].data.size())), 0);
    ASSERT_GT(out.decode(echoes[i]->data.data(), 0, static_cast<int>(echoes[i]->data.size())), 0);
    ASSERT_EQ(out.ranges.size(), src.ranges.size());
    for (std::size_t j = 0; j < src.ranges.size(); ++j)
      ASSERT_EQ(out.ranges[j], src.ranges[j] * 2.0f);
  }
  ASSERT_FALSE(statuses.empty());
  sextant::daemon_status_t last;
  ASSERT_GT(
      last.decode(statuses.back()->data.data(), 0, static_cast<int>(statuses.back()->data.size())),
      0);
  EXPECT_EQ(last.state, sextant::daemon_status_t::STATE_STOPPING);
  EXPECT_GT(last.pid, 0);
  EXPECT_EQ(last.processed, 50);
  EXPECT_EQ(last.channels[0].channel, "LASER_SCAN");
  EXPECT_EQ(last.channels[0].messages, 50);
  EXPECT_EQ(last.channels[0].dropped, 0);
  EXPECT_GT(last.latency_max, 0.0);
  EXPECT_EQ(last.steady_state_allocations, 0);
  // Reported, not asserted (timing never decides pass/fail): receipt-to-handler-end latency.
  std::printf("udpm echo latency over 50 scans: p50 %.0f us, p99 %.0f us, max %.0f us\n",
              last.latency_p50, last.latency_p99, last.latency_max);
}

// The last status a daemon published on `channel`, from a recorded log.
sextant::daemon_status_t last_status(const std::vector<LoggedEvent>& log,
                                     const std::string& channel) {
  sextant::daemon_status_t s{};
  for (const auto& e : log)
    if (e.channel == channel) {
      EXPECT_GT(s.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
    }
  return s;
}

TEST(RuntimeProcess, LossBeforeTheHandlerIsCountedInAPrivateNetworkNamespace) {
  // Two live runs over udpm inside `unshare -n`. Flood: 400 scans at 1 kHz into a daemon that
  // needs 5 ms per scan with a queue of 5, so LCM must discard most of them; every one it
  // discards is counted as queue_lost: sent = processed + queue_lost. Gaps: a 100 Hz stream
  // with every tenth scan left out of the log, so 11 scans never reach the process at all; LCM
  // sees nothing of them, the stamp-gap count does.
  if (std::system("unshare -n true >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "unshare -n not permitted here";
  if (std::system("command -v lcm-logger >/dev/null && command -v lcm-logplayer >/dev/null") != 0)
    GTEST_SKIP() << "missing lcm-logger / lcm-logplayer";
  const std::string flood = output_path("loss_flood.lcm"), gaps = output_path("loss_gaps.lcm"),
                    rec = output_path("loss_rec.lcm"), script = output_path("loss.sh"),
                    err = output_path("loss_daemon.stderr");
  constexpr int kFlood = 400, kGapScans = 109;
  std::vector<LoggedEvent> flood_events, gap_events;
  for (int i = 0; i < kFlood; ++i) {
    LoggedEvent e;
    e.timestamp = 1'000'000 + i * 1'000;  // 1 kHz
    e.channel = "LASER_SCAN";
    e.data = encode(make_scan(32, static_cast<std::uint64_t>(i), e.timestamp));
    flood_events.push_back(std::move(e));
  }
  for (int i = 0; i < kGapScans; ++i) {
    if (i % 10 == 5) continue;
    LoggedEvent e;
    e.timestamp = 1'000'000 + i * 10'000;  // 100 Hz
    e.channel = "LASER_SCAN";
    e.data = encode(make_scan(32, static_cast<std::uint64_t>(i), e.timestamp));
    gap_events.push_back(std::move(e));
  }
  write_log(flood, flood_events);
  write_log(gaps, gap_events);
  std::filesystem::remove(rec);
  const std::string daemon = "'" + echo_daemon_path() + "' --status_period=0.1 ";
  std::ofstream(script) << "set -u\n"
                           "ip link set lo up && ip link set lo multicast on && ip route add "
                           "224.0.0.0/4 dev lo || exit 90\n"
                           "export LCM_DEFAULT_URL='udpm://239.255.76.67:7667?ttl=0'\n"
                           "lcm-logger -q -f -c '.*_STATUS' '"
                        << rec
                        << "' & L=$!\n"
                           "run() {  # status channel, log, daemon options\n"
                           "  "
                        << daemon << "--status_channel=$1 $3 2>>'" << err
                        << "' & D=$!\n"
                           "  for i in $(seq 200); do [ -s '"
                        << rec
                        << "' ] && break; sleep 0.05; done\n"
                           "  sleep 0.3\n"
                           "  lcm-logplayer \"$2\"\n"
                           "  sleep 0.5\n"
                           "  kill -TERM $D; wait $D || exit 91\n"
                           "}\n"
                           "run FLOOD_STATUS '"
                        << flood
                        << "' '--queue_capacity=5 --work_us=5000'\n"
                           "run GAP_STATUS '"
                        << gaps
                        << "' ''\n"
                           "sleep 0.3; kill -INT $L; wait $L\n"
                           "exit 0\n";
  ASSERT_EQ(std::system(("unshare -n sh '" + script + "'").c_str()), 0) << read_bytes(err);
  const auto recorded = read_log(rec);

  const auto f = last_status(recorded, "FLOOD_STATUS");
  ASSERT_EQ(f.state, sextant::daemon_status_t::STATE_STOPPING) << read_bytes(err);
  ASSERT_FALSE(f.channels.empty());
  const auto& fc = f.channels[0];
  EXPECT_EQ(fc.channel, "LASER_SCAN");
  EXPECT_EQ(fc.messages, f.processed);   // every scan the handler got was processed
  EXPECT_GT(fc.queue_lost, kFlood / 4);  // the flood really overflowed the queue
  EXPECT_EQ(fc.queue_lost, kFlood - f.processed);
  EXPECT_EQ(fc.stamp_gaps, 0);  // every scan reached LCM
  EXPECT_EQ(fc.dropped, 0);     // `dropped` is content/decode only
  std::printf("flood: sent %d, processed %lld, queue_lost %lld\n", kFlood,
              static_cast<long long>(f.processed), static_cast<long long>(fc.queue_lost));

  const auto g = last_status(recorded, "GAP_STATUS");
  ASSERT_EQ(g.state, sextant::daemon_status_t::STATE_STOPPING) << read_bytes(err);
  ASSERT_FALSE(g.channels.empty());
  EXPECT_EQ(g.channels[0].messages, static_cast<std::int64_t>(gap_events.size()));
  EXPECT_EQ(g.channels[0].queue_lost, 0);
  EXPECT_EQ(g.channels[0].stamp_gaps, kGapScans - static_cast<std::int64_t>(gap_events.size()));
  // The status channel itself is an output: nothing counted there.
  for (const auto& c : g.channels)
    if (!c.subscribed) {
      EXPECT_EQ(c.queue_lost + c.stamp_gaps, 0) << c.channel;
    }
}

TEST(RuntimeProcess, ReadmeExampleDaemonRuns) {
  auto r = run_child(RUNTIME_README_EXAMPLE, {"--help"}, "readme_help");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"scan_in", "scan_out", "scale", "max_beams", "lcm_url"})
    EXPECT_NE(r.out.find(sextant::io::flag_name(name) + "=<"), std::string::npos) << name;
  const std::string in = output_path("readme_in.lcm"), out = output_path("readme_out.lcm");
  std::vector<LoggedEvent> events;
  for (int i = 0; i < 20; ++i) {
    LoggedEvent e;
    e.timestamp = 5'000'000 + i * 25'000;
    e.channel = "LASER_SCAN";
    e.data = encode(make_scan(181, static_cast<std::uint64_t>(i), e.timestamp));
    events.push_back(std::move(e));
  }
  write_log(in, events);
  r = run_child(RUNTIME_README_EXAMPLE, {"--replay_in", in, "--replay_out", out, "--scale", "3"},
                "readme_run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::size_t k = 0;
  for (const auto& e : read_log(out)) {
    if (e.channel != "LASER_SCAN_SCALED") continue;
    ASSERT_LT(k, events.size());
    sextant::laser_scan_t src, got;
    ASSERT_GT(src.decode(events[k].data.data(), 0, static_cast<int>(events[k].data.size())), 0);
    ASSERT_GT(got.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
    for (std::size_t j = 0; j < src.ranges.size(); ++j)
      ASSERT_EQ(got.ranges[j], src.ranges[j] * 3.0f);
    ++k;
  }
  EXPECT_EQ(k, events.size());
}
