// BallTracker lifecycle: start, confirmation, gating, coasting, loss, time handling, allocations.
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/kalman/ball_tracker.hpp"
#include "pixel_tracker_config.hpp"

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
    ++coasted;
    EXPECT_GT(tr.filter().covariance()(0, 0), last_var);
    last_var = tr.filter().covariance()(0, 0);
    ASSERT_LT(coasted, 100);
  }
  // max_coast_s = 0.35 s at 30 Hz: lost on the 11th missed frame.
  EXPECT_EQ(coasted, 10);
  EXPECT_EQ(tr.status(), sk::TrackStatus::kNone);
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
  EXPECT_EQ(r.status, sk::TrackStatus::kConfirmed);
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
