// KalmanFilter<N, M> against a dense textbook filter and cv::KalmanFilter; chi-square quantiles;
// NEES/NIS consistency on simulated constant-velocity data; zero allocations.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/core/eigen.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/kalman/chi_square.hpp"
#include "sextant/kalman/constant_velocity.hpp"
#include "sextant/kalman/kalman_filter.hpp"

namespace sk = sextant::kalman;

namespace {

// Textbook dense filter: dynamic matrices, explicit inverse of S, Joseph form.
struct DenseKf {
  Eigen::VectorXd x;
  Eigen::MatrixXd p;
  void predict(const Eigen::MatrixXd& f, const Eigen::MatrixXd& q) {
    x = f * x;
    p = f * p * f.transpose() + q;
  }
  double update(const Eigen::VectorXd& z, const Eigen::MatrixXd& h, const Eigen::MatrixXd& r) {
    const Eigen::MatrixXd s = h * p * h.transpose() + r;
    const Eigen::MatrixXd si = s.inverse();
    const Eigen::MatrixXd k = p * h.transpose() * si;
    const Eigen::VectorXd y = z - h * x;
    x = x + k * y;
    const Eigen::MatrixXd ikh = Eigen::MatrixXd::Identity(x.size(), x.size()) - k * h;
    p = ikh * p * ikh.transpose() + k * r * k.transpose();
    return y.dot(si * y);
  }
};

template <int N>
Eigen::Matrix<double, N, N> random_spd(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> nd;
  Eigen::Matrix<double, N, N> a;
  for (int i = 0; i < N * N; ++i) a(i) = nd(rng);
  return scale * (a * a.transpose() / N + 0.1 * Eigen::Matrix<double, N, N>::Identity());
}

template <int N, int M>
void compare_with_dense(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  Eigen::Matrix<double, N, N> f;
  for (int i = 0; i < N * N; ++i) f(i) = 0.1 * nd(rng);  // near-identity, mildly (un)stable
  f += Eigen::Matrix<double, N, N>::Identity();
  // Keep the system stable (spectral radius <= 1) so P stays bounded and 1e-9 is a round-off
  // bound, not a statement about an exponentially growing unobservable mode. The induced
  // infinity norm bounds the spectral radius and, unlike an eigen-solver, costs nothing to compile.
  const double bound = f.cwiseAbs().rowwise().sum().maxCoeff();
  if (bound > 1.0) f /= bound;
  Eigen::Matrix<double, M, N> h;
  for (int i = 0; i < M * N; ++i) h(i) = nd(rng);
  const auto q = random_spd<N>(rng, 0.1);
  const auto r = random_spd<M>(rng, 0.5);
  sk::KalmanFilter<N, M> kf;
  Eigen::Matrix<double, N, 1> x0;
  for (int i = 0; i < N; ++i) x0(i) = nd(rng);
  const auto p0 = random_spd<N>(rng, 2.0);
  kf.reset(x0, p0);
  DenseKf ref{x0, p0};
  for (int step = 0; step < 100; ++step) {
    kf.predict(f, q);
    ref.predict(f, q);
    Eigen::Matrix<double, M, 1> z;
    for (int i = 0; i < M; ++i) z(i) = 3.0 * nd(rng);
    const auto res = kf.update(z, h, r);
    const double nis = ref.update(z, h, r);
    ASSERT_TRUE(res.accepted());
    const double xs = 1.0 + ref.x.norm(), ps = 1.0 + ref.p.norm();
    ASSERT_LT((kf.state() - ref.x).norm(), 1e-9 * xs) << "seed " << seed << " step " << step;
    ASSERT_LT((kf.covariance() - ref.p).norm(), 1e-9 * ps) << "seed " << seed << " step " << step;
    ASSERT_NEAR(res.nis, nis, 1e-9 * (1 + nis));
  }
}

TEST(TrackerKalman, MatchesDenseTextbookFilter) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    compare_with_dense<4, 2>(seed);
    compare_with_dense<6, 3>(seed + 100);
    compare_with_dense<2, 1>(seed + 200);
  }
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
  cv::eigen2cv(f, ocv.transitionMatrix);
  cv::eigen2cv(q, ocv.processNoiseCov);
  cv::eigen2cv(h, ocv.measurementMatrix);
  cv::Mat rm;
  cv::eigen2cv(r, rm);
  rm.copyTo(ocv.measurementNoiseCov);
  cv::eigen2cv(x0, ocv.statePost);
  cv::eigen2cv(p0, ocv.errorCovPost);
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
    cv::cv2eigen(ocv.statePost, xo);
    cv::cv2eigen(ocv.errorCovPost, po);
    ASSERT_LT((kf.state() - xo).norm(), 1e-9 * (1 + xo.norm())) << k;
    ASSERT_LT((kf.covariance() - po).norm(), 1e-9 * (1 + po.norm())) << k;
  }
}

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
  const auto singular = kf.update(Eigen::Vector2d(0, 0), sk::cv_observation(), -Eigen::Matrix2d::Identity());
  EXPECT_EQ(singular.status, sk::UpdateStatus::kInvalid);
  EXPECT_EQ(kf.state(), before);
  EXPECT_TRUE(kf.update(Eigen::Vector2d(0.05, 0.0), sk::cv_observation(), r, gate).accepted());
}

TEST(TrackerKalman, NeesAndNisAreChiSquareConsistent) {
  // Monte Carlo on the true model (CV, white-noise acceleration, variable dt): the mean NEES over
  // runs at each step ~ chi2(4 R)/R and the mean NIS ~ chi2(2 R)/R (Bar-Shalom et al. 5.4.2).
  constexpr int runs = 50, steps = 120;
  const double q = 0.5, sigma = 0.05;
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * sigma * sigma;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> udt(0.02, 0.05);
  std::vector<double> nees(steps, 0.0), nis(steps, 0.0);
  for (int run = 0; run < runs; ++run) {
    sk::CvState truth(0, 0, 1, 0.5);
    const sk::CvMatrix p0 = sk::CvMatrix::Identity();
    sk::CvState x0 = truth;
    for (int i = 0; i < 4; ++i) x0(i) += nd(rng);  // initial error drawn from P0
    sk::KalmanFilter<4, 2> kf;
    kf.reset(x0, p0);
    for (int k = 0; k < steps; ++k) {
      const double dt = udt(rng);
      const sk::CvMatrix qd = sk::cv_process_noise(dt, q);
      Eigen::LLT<sk::CvMatrix> lq(qd);
      sk::CvState w(nd(rng), nd(rng), nd(rng), nd(rng));
      truth = sk::cv_transition(dt) * truth + lq.matrixL() * w;
      const Eigen::Vector2d z = truth.head<2>() + sigma * Eigen::Vector2d(nd(rng), nd(rng));
      kf.predict(sk::cv_transition(dt), qd);
      const auto res = kf.update(z, sk::cv_observation(), r);
      ASSERT_TRUE(res.accepted());
      nis[k] += res.nis / runs;
      const sk::CvState e = truth - kf.state();
      nees[k] += e.dot(kf.covariance().ldlt().solve(e)) / runs;
    }
  }
  const double nees_lo = sk::chi_square_quantile(0.025, 4.0 * runs) / runs;
  const double nees_hi = sk::chi_square_quantile(0.975, 4.0 * runs) / runs;
  const double nis_lo = sk::chi_square_quantile(0.025, 2.0 * runs) / runs;
  const double nis_hi = sk::chi_square_quantile(0.975, 2.0 * runs) / runs;
  int nees_in = 0, nis_in = 0;
  double nees_mean = 0, nis_mean = 0;
  for (int k = 0; k < steps; ++k) {
    nees_in += nees[k] >= nees_lo && nees[k] <= nees_hi;
    nis_in += nis[k] >= nis_lo && nis[k] <= nis_hi;
    nees_mean += nees[k] / steps;
    nis_mean += nis[k] / steps;
  }
  // 95% intervals: expect ~95% of steps inside; 85% leaves room for sampling at 120 steps.
  EXPECT_GE(nees_in, 0.85 * steps) << "NEES interval [" << nees_lo << ", " << nees_hi << "]";
  EXPECT_GE(nis_in, 0.85 * steps);
  EXPECT_NEAR(nees_mean, 4.0, 0.25);
  EXPECT_NEAR(nis_mean, 2.0, 0.15);
}

TEST(TrackerKalman, OverconfidentFilterFailsNisTest) {
  const double q = 0.5, sigma = 0.05;
  std::mt19937_64 rng(43);
  std::normal_distribution<double> nd;
  sk::CvState truth(0, 0, 1, 0.5);
  sk::KalmanFilter<4, 2> kf;
  kf.reset(truth, sk::CvMatrix::Identity() * 1e-4);
  const double dt = 0.033;
  Eigen::LLT<sk::CvMatrix> lq(sk::cv_process_noise(dt, q));
  double nis_mean = 0;
  const int steps = 500;
  for (int k = 0; k < steps; ++k) {
    truth = sk::cv_transition(dt) * truth + lq.matrixL() * sk::CvState(nd(rng), nd(rng), nd(rng), nd(rng));
    const Eigen::Vector2d z = truth.head<2>() + sigma * Eigen::Vector2d(nd(rng), nd(rng));
    kf.predict(sk::cv_transition(dt), sk::cv_process_noise(dt, q / 100));
    nis_mean += kf.update(z, sk::cv_observation(), Eigen::Matrix2d::Identity() * sigma * sigma / 100).nis / steps;
  }
  EXPECT_GT(nis_mean, sk::chi_square_quantile(0.975, 2.0 * steps) / steps);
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
