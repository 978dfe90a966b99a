// KalmanFilter<4, 2> against cv::KalmanFilter (CV_64F) on a seeded constant-velocity sequence.
// Matrices are copied element by element (no opencv2/core/eigen.hpp: lighter to compile).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <opencv2/video/tracking.hpp>
#include <random>

#include "sextant/kalman/constant_velocity.hpp"
#include "sextant/kalman/kalman_filter.hpp"

namespace sk = sextant::kalman;

namespace {

template <class E>
cv::Mat to_cv(const E& e) {
  cv::Mat m(static_cast<int>(e.rows()), static_cast<int>(e.cols()), CV_64F);
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j) m.at<double>(i, j) = e(i, j);
  return m;
}

template <class E>
void from_cv(const cv::Mat& m, E& e) {
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j) e(i, j) = m.at<double>(i, j);
}

TEST(TrackerKalman, MatchesOpenCvKalmanFilterStates) {
  // cv::KalmanFilter uses the standard (non-Joseph) covariance update; in exact arithmetic the two
  // are equal, so states must agree to round-off.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd;
  const double dt = 1.0 / 30.0;
  const auto f = sk::cv_transition(dt);
  const auto q = sk::cv_process_noise(dt, 2.0);
  const auto h = sk::cv_observation();
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * 4.0;
  sk::CvState x0(10, 20, 0, 0);
  const sk::CvMatrix p0 = sk::CvMatrix::Identity() * 100.0;
  sk::KalmanFilter<4, 2> kf;
  kf.reset(x0, p0);
  cv::KalmanFilter ocv(4, 2, 0, CV_64F);
  to_cv(f).copyTo(ocv.transitionMatrix);
  to_cv(q).copyTo(ocv.processNoiseCov);
  to_cv(h).copyTo(ocv.measurementMatrix);
  to_cv(r).copyTo(ocv.measurementNoiseCov);
  to_cv(x0).copyTo(ocv.statePost);
  to_cv(p0).copyTo(ocv.errorCovPost);
  Eigen::Vector2d truth(10, 20);
  for (int k = 0; k < 300; ++k) {
    truth += Eigen::Vector2d(1.5, -0.7);
    const Eigen::Vector2d z = truth + 2.0 * Eigen::Vector2d(nd(rng), nd(rng));
    kf.predict(f, q);
    ASSERT_TRUE(kf.update(z, h, r).accepted());
    ocv.predict();
    cv::Mat zm = (cv::Mat_<double>(2, 1) << z(0), z(1));
    ocv.correct(zm);
    sk::CvState xo;
    sk::CvMatrix po;
    from_cv(ocv.statePost, xo);
    from_cv(ocv.errorCovPost, po);
    ASSERT_LT((kf.state() - xo).norm(), 1e-9 * (1 + xo.norm())) << k;
    ASSERT_LT((kf.covariance() - po).norm(), 1e-9 * (1 + po.norm())) << k;
  }
}

}  // namespace
