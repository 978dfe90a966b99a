// KalmanFilter<N, M> basics: chi-square quantiles, gating and bad data, zero allocations.
// (The oracle comparisons live in test_kalman_dense_oracle.cpp, test_kalman_opencv.cpp and
// test_kalman_consistency.cpp: split so that each translation unit stays light to compile.)
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/kalman/chi_square.hpp"
#include "sextant/kalman/constant_velocity.hpp"
#include "sextant/kalman/kalman_filter.hpp"

namespace sk = sextant::kalman;

namespace {

TEST(TrackerKalman, ChiSquareQuantilesMatchReferenceValues) {
  // dof 2 has a closed form: F(x) = 1 - exp(-x/2)
  for (double p : {0.5, 0.9, 0.95, 0.99, 0.9997}) {
    EXPECT_NEAR(sk::chi_square_quantile(p, 2.0), -2.0 * std::log(1.0 - p), 1e-9);
  }
  // tabulated values (Abramowitz & Stegun table 26.8)
  EXPECT_NEAR(sk::chi_square_quantile(0.95, 1.0), 3.841458820694124, 1e-8);
  EXPECT_NEAR(sk::chi_square_quantile(0.975, 10.0), 20.48317735080739, 1e-8);
  EXPECT_NEAR(sk::chi_square_quantile(0.025, 10.0), 3.246972780236841, 1e-8);
  EXPECT_NEAR(sk::chi_square_quantile(0.05, 100.0), 77.92946516501508, 1e-7);
  EXPECT_TRUE(std::isnan(sk::chi_square_quantile(1.0, 2.0)));
}

TEST(TrackerKalman, GatingRejectsOutlierAndLeavesStateUntouched) {
  sk::KalmanFilter<4, 2> kf;
  kf.reset(sk::CvState(0, 0, 1, 0), sk::CvMatrix::Identity() * 0.01);
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * 0.01;
  const double gate = sk::chi_square_quantile(0.999, 2.0);
  const auto before = kf.state();
  const auto res = kf.update(Eigen::Vector2d(5.0, 0.0), sk::cv_observation(), r, gate);
  EXPECT_EQ(res.status, sk::UpdateStatus::kGated);
  EXPECT_NEAR(res.nis, 25.0 / 0.02, 1e-9);
  EXPECT_EQ(kf.state(), before);
  const auto bad = kf.update(Eigen::Vector2d(std::nan(""), 0.0), sk::cv_observation(), r, gate);
  EXPECT_EQ(bad.status, sk::UpdateStatus::kInvalid);
  const auto singular =
      kf.update(Eigen::Vector2d(0, 0), sk::cv_observation(), -Eigen::Matrix2d::Identity());
  EXPECT_EQ(singular.status, sk::UpdateStatus::kInvalid);
  EXPECT_EQ(kf.state(), before);
  EXPECT_TRUE(kf.update(Eigen::Vector2d(0.05, 0.0), sk::cv_observation(), r, gate).accepted());
}

TEST(TrackerKalman, PredictAndUpdateAllocateNothing) {
  sk::KalmanFilter<4, 2> kf;
  const auto f = sk::cv_transition(0.033);
  const auto q = sk::cv_process_noise(0.033, 1.0);
  const auto h = sk::cv_observation();
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity();
  sextant::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) {
    kf.predict(f, q);
    (void)kf.update(Eigen::Vector2d(k, 0.5 * k), h, r, 16.0);
  }
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
