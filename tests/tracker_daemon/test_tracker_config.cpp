// The daemon's pixel-space tracker defaults (TrackerConfig) on a synthetic kick: a ball rolling
// at 3 px/frame is kicked to 30 px/frame (900 px/s at 30 Hz, w2/training5 frames 4-7) and later
// stopped. The IMM's manoeuvre mode must take the kick: every detection stays on the one track,
// the manoeuvre probability jumps above 0.9 on the kick frame, and the quiet mode is back within a
// few frames. The same stream through the quiet mode alone (IMM off) loses the track: the bar
// can fail.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "sextant/tracker/tracker_config.hpp"

namespace sk = sextant::kalman;

namespace {

struct KickRun {
  int started = 0, lost = 0, updates = 0;
  double mu_at_kick = 0, mu_after = 1, max_err_after_kick = 0;
};

// Frames 0-19 at (3, 1) px/frame, 20-29 at (30, -10), 30-59 at (0, 0) (the ball stops), 30 Hz,
// Gaussian detection noise of 1 px (seeded).
KickRun run(const sk::BallTrackerConfig& c) {
  sk::BallTracker tr(c);
  tr.set_region({-1000, -1000}, {2000, 2000});
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::Vector2d p(20, 60);
  KickRun out;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector2d v = k < 20   ? Eigen::Vector2d(3, 1)
                              : k < 30 ? Eigen::Vector2d(30, -10)
                                       : Eigen::Vector2d(0, 0);
    if (k > 0) p += v;
    std::array<Eigen::Vector2d, 1> z{p + Eigen::Vector2d(noise(rng), noise(rng))};
    const auto r = tr.step(1'000'000 + 33'333 * k, z);
    out.started += r.started;
    out.lost += r.lost;
    out.updates += !r.started && r.used_detection >= 0;
    if (k == 20) out.mu_at_kick = tr.manoeuvre_probability();
    if (k == 27) out.mu_after = tr.manoeuvre_probability();
    if (k >= 20 && tr.status() != sk::TrackStatus::kNone)
      out.max_err_after_kick =
          std::max(out.max_err_after_kick, (tr.filter().state().head<2>() - p).norm());
  }
  return out;
}

TEST(TrackerConfigDefaults, ManoeuvreModeTakesAThirtyPixelPerFrameKick) {
  const sextant::tracker::TrackerConfig cfg;
  ASSERT_EQ(cfg.validate().find("tracker"), std::string::npos) << cfg.validate();
  ASSERT_TRUE(cfg.tracker.imm());
  const KickRun imm = run(cfg.tracker);
  EXPECT_EQ(imm.started, 1);
  EXPECT_EQ(imm.lost, 0);
  EXPECT_EQ(imm.updates, 59);  // every frame after the first
  EXPECT_GT(imm.mu_at_kick, 0.9);
  EXPECT_LT(imm.mu_after, 0.5);  // steady 30 px/frame is constant velocity again: quiet mode
  EXPECT_LT(imm.max_err_after_kick, 5.0);

  std::printf("IMM: mu at kick %.3f, 7 frames later %.3f, max error after the kick %.2f px\n",
              imm.mu_at_kick, imm.mu_after, imm.max_err_after_kick);
  sk::BallTrackerConfig quiet = cfg.tracker;
  quiet.manoeuvre_process_noise = 0;
  quiet.manoeuvre_position_psd = 0;
  const KickRun q = run(quiet);
  EXPECT_GT(q.started, 1) << "the quiet filter alone should lose the kicked ball";
  EXPECT_LT(q.updates, 59);
  std::printf("quiet mode alone: %d tracks, %d updates\n", q.started, q.updates);
}

TEST(TrackerConfigDefaults, ValidatesAndNamesTheField) {
  sextant::tracker::TrackerConfig cfg;
  cfg.camera_in = "";
  EXPECT_NE(cfg.validate().find("camera_in"), std::string::npos);
  cfg = {};
  cfg.model = "m.txt";
  EXPECT_EQ(cfg.validate(), "");
  cfg.tracker.manoeuvre_end_rate = 0;
  EXPECT_NE(cfg.validate().find("tracker: manoeuvre_end_rate"), std::string::npos)
      << cfg.validate();
}

}  // namespace
