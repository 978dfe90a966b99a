// localizer daemon live, between processes: sextant-logplayer -> udpm -> localizer -> udpm ->
// lcm-logger, inside a private network namespace (`unshare -n`, loopback only), so no traffic
// leaves the host. Skipped where unshare is not permitted.
#include <gtest/gtest.h>

#include "localizer_test_support.hpp"

using namespace loctest;

TEST(LocalizerLive, LogPlayerToLocalizerToLoggerInAPrivateNetworkNamespace) {
  if (!std::filesystem::exists(kLocalizer) || !std::filesystem::exists(kSim) ||
      !std::filesystem::exists(kPlayer))
    GTEST_SKIP() << "missing " << kLocalizer << ", " << kSim << " or " << kPlayer;
  if (std::system("unshare -n true >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "unshare -n not permitted here";
  if (std::system("command -v lcm-logger >/dev/null") != 0) GTEST_SKIP() << "missing lcm-logger";
  const std::string sim = path("sim.lcm"), map = path("map.yaml"), rec = path("rec.lcm"),
                    script = path("run.sh"), err = path("localizer.stderr"), rc_file = path("rc");
  ASSERT_TRUE(make_sim(sim, map, 12.0)) << read_file(sim + ".txt");
  const auto in = read_log(sim);
  for (const auto& f : {rec, rc_file}) std::filesystem::remove(f);
  std::ofstream(script)
      << "set -u\n"
         "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo || "
         "exit 90\n"
         "export LCM_DEFAULT_URL='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'\n"
         "lcm-logger -q -f '"
      << rec
      << "' & L=$!\n"
         "'"
      << kLocalizer << "' --map '" << map << "' --status_period 0.2 --queue_capacity 100000 "
      << kFilterArgs << init_args(in) << " 2>'" << err
      << "' & D=$!\n"
         // Play once the logger has recorded the daemon's first status: both are up.
         "for i in $(seq 400); do [ -s '"
      << rec
      << "' ] && break; sleep 0.05; done\n"
         "'"
      << kPlayer << "' --speed 2 --no-keyboard --quiet '" << sim
      << "'\n"
         "sleep 1\n"
         "kill -TERM $D; wait $D; echo $? > '"
      << rc_file
      << "'\n"
         "sleep 0.3; kill -INT $L; wait $L\n"
         "exit 0\n";
  ASSERT_EQ(std::system(("unshare -n sh '" + script + "'").c_str()), 0) << read_file(err);
  EXPECT_EQ(read_file(rc_file), "0\n") << read_file(err);
  const auto recorded = read_log(rec);
  std::size_t scans = 0;
  for (const Event& e : in) scans += e.channel == "LIDAR_FRONT";
  // UDP on loopback at 20 scans/s: usually nothing is lost, but this is a live run on a shared
  // machine (LCM drops silently when a receiver falls behind, lcm-logger beyond 30 queued
  // messages), so the count bound is loose; the estimates that arrive must follow the truth.
  const TrackError e = track_error(in, recorded);
  std::printf("live: %zu of %zu scans gave an estimate; RMSE %.4f m, max %.4f m\n", e.matched,
              scans, e.rmse, e.max);
  EXPECT_GE(e.matched, scans / 2);
  EXPECT_LT(e.rmse, 0.15);
  sextant::daemon_status_t st;
  ASSERT_TRUE(last_status(recorded, st));
  EXPECT_EQ(st.steady_state_allocations, 0) << st.detail;
  EXPECT_GT(detail_value(st.detail, "updates"), 30) << st.detail;
}
