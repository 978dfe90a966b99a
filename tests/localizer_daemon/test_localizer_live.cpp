// localizer daemon live, between processes: sextant-logplayer -> udpm -> localizer -> udpm ->
// lcm-logger, inside a private network namespace (`unshare -n`, loopback only), so no traffic
// leaves the host. Skipped where unshare is not permitted.
#include <gtest/gtest.h>

#include "../common/live_netns_script.hpp"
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
  sextant::testing::LiveNetnsRun run_spec;
  run_spec.lcm_url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  run_spec.recording = rec;
  run_spec.daemon = "'" + kLocalizer + "' --map '" + map +
                    "' --status_period 0.2 --queue_capacity 100000 " + kFilterArgs + init_args(in) +
                    " 2>'" + err + "'";
  run_spec.player = "'" + kPlayer + "' --speed 2 --no-keyboard --quiet '" + sim + "'";
  run_spec.rc_file = rc_file;
  run_spec.start_polls = 400;
  run_spec.settle_s = 1.0;
  std::ofstream(script) << sextant::testing::live_netns_script(run_spec);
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
