// BallTracker lifecycle: start, confirmation, gating, coasting, loss, time handling, allocations.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "pixel_tracker_config.hpp"
#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/kalman/ball_tracker.hpp"

namespace sk = sextant::kalman;

namespace {

TEST(TrackerBallTracker, ConfigValidationNamesTheField) {
  sk::BallTrackerConfig c;
  EXPECT_EQ(c.validate(), "");
  c.process_noise = -1;
  EXPECT_NE(c.validate().find("process_noise"), std::string::npos);
  c = {};
  c.gate_probability = 1.0;
  EXPECT_NE(c.validate().find("gate_probability"), std::string::npos);
  c = {};
  c.confirm_hits = 0;
  EXPECT_NE(c.validate().find("confirm_hits"), std::string::npos);
}

TEST(TrackerBallTracker, StartConfirmCoastLose) {
  sk::BallTracker tr(tracker_test::pixel_tracker_config());
  std::int64_t t = 1'000'000;
  const std::int64_t dt = 33'333;
  Eigen::Vector2d pos(100, 50);
  const Eigen::Vector2d vel(60, -30);  // px/s
  std::array<Eigen::Vector2d, 1> det{pos};
  auto r = tr.step(t, det);
  EXPECT_TRUE(r.started);
  EXPECT_EQ(r.status, sk::TrackStatus::kTentative);
  for (int k = 1; k < 3; ++k) {
    t += dt;
    pos += vel * 1e-6 * dt;
    det[0] = pos;
    r = tr.step(t, det);
    EXPECT_EQ(r.used_detection, 0);
  }
  EXPECT_EQ(r.status, sk::TrackStatus::kConfirmed);
  for (int k = 0; k < 30; ++k) {
    t += dt;
    pos += vel * 1e-6 * dt;
    det[0] = pos;
    r = tr.step(t, det);
    ASSERT_EQ(r.status, sk::TrackStatus::kConfirmed);
  }
  EXPECT_NEAR(tr.filter().state()(2), vel(0), 3.0);
  EXPECT_NEAR(tr.filter().state()(3), vel(1), 3.0);
  // Coast: no detections. Covariance grows, the prediction keeps moving.
  double last_var = tr.filter().covariance()(0, 0);
  int coasted = 0;
  while (true) {
    t += dt;
    r = tr.step(t, {});
    if (r.lost) break;
    ASSERT_EQ(r.status, sk::TrackStatus::kCoasting);
    ++coasted;
    EXPECT_GT(tr.filter().covariance()(0, 0), last_var);
    last_var = tr.filter().covariance()(0, 0);
    ASSERT_LT(coasted, 100);
  }
  // max_coast_s = 0.35 s at 30 Hz: lost on the 11th missed frame.
  EXPECT_EQ(coasted, 10);
  EXPECT_EQ(r.loss_reason, sk::LossReason::kCoastTime);
  EXPECT_EQ(tr.status(), sk::TrackStatus::kNone);
  // Reported once: the next empty frame is no loss.
  r = tr.step(t += dt, {});
  EXPECT_FALSE(r.lost);
  EXPECT_EQ(r.loss_reason, sk::LossReason::kNone);
}

TEST(TrackerBallTracker, GateRejectsOutlierAndPicksBestDetection) {
  sk::BallTracker tr(tracker_test::pixel_tracker_config());
  std::int64_t t = 0;
  for (int k = 0; k < 10; ++k) {
    std::array<Eigen::Vector2d, 1> det{Eigen::Vector2d(50.0 + k, 50.0)};
    (void)tr.step(t, det);
    t += 33'333;
  }
  ASSERT_EQ(tr.status(), sk::TrackStatus::kConfirmed);
  // A far clutter blob first, the true ball second: the tracker must use index 1.
  std::array<Eigen::Vector2d, 2> two{Eigen::Vector2d(140.0, 10.0), Eigen::Vector2d(60.0, 50.0)};
  auto r = tr.step(t, two);
  EXPECT_EQ(r.used_detection, 1);
  EXPECT_LT(r.nis, tr.gate());
  t += 33'333;
  std::array<Eigen::Vector2d, 1> far{Eigen::Vector2d(140.0, 10.0)};
  r = tr.step(t, far);
  EXPECT_EQ(r.used_detection, -1);  // gated, the confirmed track coasts
  EXPECT_EQ(r.status, sk::TrackStatus::kCoasting);
}

TEST(TrackerBallTracker, NonIncreasingTimeIsSkippedAndCounted) {
  sk::BallTracker tr(tracker_test::pixel_tracker_config());
  std::array<Eigen::Vector2d, 1> det{Eigen::Vector2d(1, 1)};
  (void)tr.step(100, det);
  const auto x = tr.filter().state();
  (void)tr.step(100, det);
  (void)tr.step(50, det);
  EXPECT_EQ(tr.skipped_steps(), 2);
  EXPECT_EQ(tr.filter().state(), x);
  std::array<Eigen::Vector2d, 1> nan{Eigen::Vector2d(std::nan(""), 1)};
  sk::BallTracker fresh(tracker_test::pixel_tracker_config());
  EXPECT_FALSE(fresh.step(10, nan).started);
}

// A confirmed track on a ball at constant velocity (px, px/s, 30 Hz); returns the next time.
std::int64_t confirm_on_line(sk::BallTracker& tr, Eigen::Vector2d& pos, const Eigen::Vector2d& vel,
                             int frames) {
  std::int64_t t = 1'000'000;
  for (int k = 0; k < frames; ++k, t += 33'333, pos += vel * 0.033333) {
    std::array<Eigen::Vector2d, 1> det{pos};
    (void)tr.step(t, det);
  }
  return t;
}

// After a clock step back (restart_time, called by the daemon on a confirmed time jump) the
// next, older frame starts a new track at its detection instead of being skipped.
TEST(TrackerBallTracker, RestartTimeAcceptsAnOlderFrameAsANewTrack) {
  sk::BallTracker tr(tracker_test::pixel_tracker_config());
  Eigen::Vector2d pos(20, 30);
  const std::int64_t t = confirm_on_line(tr, pos, Eigen::Vector2d(60, 0), 10);
  ASSERT_EQ(tr.status(), sk::TrackStatus::kConfirmed);
  const std::array<Eigen::Vector2d, 1> det{Eigen::Vector2d(100, 80)};
  (void)tr.step(t - 500'000, det);  // older than the last frame: skipped
  EXPECT_EQ(tr.skipped_steps(), 1);
  EXPECT_EQ(tr.status(), sk::TrackStatus::kConfirmed);
  tr.restart_time();
  const auto r = tr.step(t - 500'000, det);
  EXPECT_EQ(tr.skipped_steps(), 1);
  EXPECT_TRUE(r.started);
  EXPECT_EQ(r.status, sk::TrackStatus::kTentative);
  EXPECT_NEAR(tr.filter().state()(0), 100.0, 1e-9);
  EXPECT_NEAR(tr.filter().state()(1), 80.0, 1e-9);
}

TEST(TrackerBallTracker, CoastingTrackReacquiresAConsistentDetection) {
  sk::BallTracker tr(tracker_test::pixel_tracker_config());
  Eigen::Vector2d pos(20, 60);
  const Eigen::Vector2d vel(90, 0);  // 3 px/frame
  std::int64_t t = confirm_on_line(tr, pos, vel, 20);
  ASSERT_EQ(tr.status(), sk::TrackStatus::kConfirmed);
  // 6 frames without a detection: coasting, the gate (S) grows every frame.
  double last_s = 0.0;
  for (int k = 0; k < 6; ++k, t += 33'333, pos += vel * 0.033333) {
    const double s = tr.predict_measurement(t).cov(0, 0);
    EXPECT_GT(s, last_s);
    last_s = s;
    const auto r = tr.step(t, {});
    ASSERT_FALSE(r.lost);
    EXPECT_EQ(r.status, sk::TrackStatus::kCoasting);
  }
  // The ball reappears where it went, 2 px off the coasted line: the same track takes it.
  std::array<Eigen::Vector2d, 1> det{pos + Eigen::Vector2d(0, 2)};
  const auto r = tr.step(t, det);
  EXPECT_FALSE(r.started);
  EXPECT_TRUE(r.reacquired);
  EXPECT_EQ(r.used_detection, 0);
  EXPECT_EQ(r.status, sk::TrackStatus::kConfirmed);
}

TEST(TrackerBallTracker, CoastingOutOfTheRegionIsLostOnceWithTheReason) {
  sk::BallTracker tr(tracker_test::pixel_tracker_config());
  tr.set_region({0, 0}, {160, 120});
  Eigen::Vector2d pos(100, 60);
  const Eigen::Vector2d vel(300, 0);  // 10 px/frame to the right edge at x = 160
  std::int64_t t = confirm_on_line(tr, pos, vel, 5);
  ASSERT_EQ(tr.status(), sk::TrackStatus::kConfirmed);
  int lost = 0, coasted = 0;
  sk::TrackStepResult r;
  for (int k = 0; k < 20; ++k, t += 33'333) {
    r = tr.step(t, {});
    if (r.lost) {
      ++lost;
      EXPECT_EQ(r.loss_reason, sk::LossReason::kLeftRegion);
      EXPECT_STREQ(sk::loss_reason_name(r.loss_reason), "left_region");
      EXPECT_GT(tr.filter().state()(0), 160.0);  // the last coasted position is outside
    } else if (r.status == sk::TrackStatus::kCoasting) {
      ++coasted;
      EXPECT_LE(tr.filter().state()(0), 160.0);
    }
  }
  EXPECT_EQ(lost, 1);
  // The last detection is at x = 140: the coast passes x = 150 and leaves on the next frame.
  EXPECT_GE(coasted, 1);
  EXPECT_LE(coasted, 2);
  // Without the region the same coast ends later, on time.
  sk::BallTracker free(tracker_test::pixel_tracker_config());
  pos = {100, 60};
  t = confirm_on_line(free, pos, vel, 5);
  r = {};
  int free_coasted = 0;
  for (; free_coasted < 20; ++free_coasted, t += 33'333)
    if ((r = free.step(t, {})).lost) break;
  EXPECT_EQ(r.loss_reason, sk::LossReason::kCoastTime);
  EXPECT_EQ(free_coasted, 10);
}

TEST(TrackerBallTracker, CoastingPastTheCovarianceLimitIsLostWithTheReason) {
  sk::BallTrackerConfig c = tracker_test::pixel_tracker_config();
  c.max_position_sigma = 3.0;  // px: reached a few frames into the coast, before max_coast_s
  sk::BallTracker tr(c);
  Eigen::Vector2d pos(50, 50);
  std::int64_t t = confirm_on_line(tr, pos, {30, 0}, 10);
  sk::TrackStepResult r;
  int frames = 0;
  for (; frames < 20; ++frames, t += 33'333)
    if ((r = tr.step(t, {})).lost) break;
  EXPECT_TRUE(r.lost);
  EXPECT_EQ(r.loss_reason, sk::LossReason::kCovariance);
  EXPECT_LT(33'333 * (frames + 1), static_cast<int>(c.max_coast_s * 1e6));
  EXPECT_GT(std::sqrt(tr.filter().covariance()(0, 0)), 3.0);
}

TEST(TrackerBallTracker, TentativeTrackWithoutADetectionIsUnconfirmed) {
  sk::BallTracker tr(tracker_test::pixel_tracker_config());
  std::array<Eigen::Vector2d, 1> det{Eigen::Vector2d(10, 10)};
  ASSERT_TRUE(tr.step(0, det).started);
  const auto r = tr.step(33'333, {});
  EXPECT_TRUE(r.lost);
  EXPECT_EQ(r.loss_reason, sk::LossReason::kUnconfirmed);
}

TEST(TrackerBallTracker, MissingDuplicatedOrOutOfOrderFramesKeepOneTrack) {
  // A 3 px/frame ball; the stream drops frame 10, repeats frame 15, and delivers frame 20
  // after frame 21 (then 20 arrives late, is skipped and counted).
  sk::BallTracker tr(tracker_test::pixel_tracker_config());
  std::vector<int> order;
  for (int k = 0; k < 40; ++k) {
    if (k == 10) continue;
    if (k == 20) continue;
    order.push_back(k);
    if (k == 15) order.push_back(15);
    if (k == 21) order.push_back(20);
  }
  int started = 0, lost = 0, updates = 0;
  for (int k : order) {
    std::array<Eigen::Vector2d, 1> det{Eigen::Vector2d(10 + 3.0 * k, 40 + 1.0 * k)};
    const auto r = tr.step(1'000'000 + 33'333 * k, det);
    started += r.started;
    lost += r.lost;
    updates += !r.started && r.used_detection >= 0;
  }
  EXPECT_EQ(started, 1);
  EXPECT_EQ(lost, 0);
  EXPECT_EQ(tr.skipped_steps(), 2);  // the repeat of 15 and the late 20
  EXPECT_EQ(updates, 37);            // 38 distinct frames in time order, the first starts
  EXPECT_EQ(tr.status(), sk::TrackStatus::kConfirmed);
  EXPECT_NEAR(tr.filter().state()(0), 10 + 3.0 * 39, 0.5);
}

TEST(TrackerBallTracker, StepAllocatesNothing) {
  sk::BallTracker tr(tracker_test::pixel_tracker_config());
  std::mt19937_64 rng(1);
  std::normal_distribution<double> nd;
  std::array<Eigen::Vector2d, 3> det;
  sextant::AllocationScope scope;
  for (int k = 0; k < 2000; ++k) {
    det[0] = Eigen::Vector2d(10 + k * 0.5 + nd(rng), 20 + nd(rng));
    det[1] = Eigen::Vector2d(100 * nd(rng), 100 * nd(rng));
    det[2] = det[0] + Eigen::Vector2d(3, 3);
    const std::size_t n = (k % 7 == 0) ? 0 : 3;
    (void)tr.step(k * 33'333, std::span<const Eigen::Vector2d>(det.data(), n));
    sk::CvState x;
    sk::CvMatrix p;
    tr.predict_ahead(0.1, x, p);
  }
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
