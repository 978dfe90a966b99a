// NEES/NIS consistency of KalmanFilter<4, 2> on simulated constant-velocity data, and an
// overconfident filter failing the NIS test. Process noise is drawn through a Cholesky factor and
// NEES evaluated with an inverse from naive_matrix.hpp (no Eigen decompositions to compile).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <vector>

#include "naive_matrix.hpp"
#include "sextant/kalman/chi_square.hpp"
#include "sextant/kalman/constant_velocity.hpp"
#include "sextant/kalman/kalman_filter.hpp"

namespace sk = sextant::kalman;

namespace {

sk::CvState to_eigen4(const naive::Mat& m) { return {m(0, 0), m(1, 0), m(2, 0), m(3, 0)}; }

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
      const naive::Mat lq = naive::cholesky(naive::from(qd));
      const naive::Mat w = naive::from(sk::CvState(nd(rng), nd(rng), nd(rng), nd(rng)));
      truth = sk::cv_transition(dt) * truth + to_eigen4(lq * w);
      const Eigen::Vector2d z = truth.head<2>() + sigma * Eigen::Vector2d(nd(rng), nd(rng));
      kf.predict(sk::cv_transition(dt), qd);
      const auto res = kf.update(z, sk::cv_observation(), r);
      ASSERT_TRUE(res.accepted());
      nis[k] += res.nis / runs;
      const sk::CvState e = truth - kf.state();
      nees[k] += naive::quadratic_inverse(naive::from(e), naive::from(kf.covariance())) / runs;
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
  const naive::Mat lq = naive::cholesky(naive::from(sk::cv_process_noise(dt, q)));
  double nis_mean = 0;
  const int steps = 500;
  for (int k = 0; k < steps; ++k) {
    truth = sk::cv_transition(dt) * truth +
            to_eigen4(lq * naive::from(sk::CvState(nd(rng), nd(rng), nd(rng), nd(rng))));
    const Eigen::Vector2d z = truth.head<2>() + sigma * Eigen::Vector2d(nd(rng), nd(rng));
    kf.predict(sk::cv_transition(dt), sk::cv_process_noise(dt, q / 100));
    nis_mean +=
        kf.update(z, sk::cv_observation(), Eigen::Matrix2d::Identity() * sigma * sigma / 100).nis /
        steps;
  }
  EXPECT_GT(nis_mean, sk::chi_square_quantile(0.975, 2.0 * steps) / steps);
}

}  // namespace
