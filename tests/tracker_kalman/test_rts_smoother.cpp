// RTS smoother against the batch maximum-a-posteriori solution of the same linear-Gaussian model
// (dense normal equations over the whole trajectory): both are the exact posterior mean.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "sextant/kalman/constant_velocity.hpp"
#include "sextant/kalman/kalman_filter.hpp"
#include "sextant/kalman/rts_smoother.hpp"

namespace sk = sextant::kalman;

namespace {

TEST(TrackerRts, EqualsBatchPosteriorMeanAndBeatsFilter) {
  constexpr int T = 40;
  const double q = 0.8, sigma = 0.1;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> udt(0.02, 0.06);
  const sk::CvState m0(0, 0, 1, -1);
  const sk::CvMatrix p0 = sk::CvMatrix::Identity() * 0.5;
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * sigma * sigma;
  const auto h = sk::cv_observation();
  std::vector<double> dts(T);
  std::vector<sk::CvState> truth(T);
  std::vector<Eigen::Vector2d> z(T);
  sk::CvState x =
      m0 + Eigen::LLT<sk::CvMatrix>(p0).matrixL() * sk::CvState(nd(rng), nd(rng), nd(rng), nd(rng));
  for (int k = 0; k < T; ++k) {
    dts[k] = udt(rng);
    if (k > 0) {
      Eigen::LLT<sk::CvMatrix> lq(sk::cv_process_noise(dts[k], q));
      x = sk::cv_transition(dts[k]) * x +
          lq.matrixL() * sk::CvState(nd(rng), nd(rng), nd(rng), nd(rng));
    }
    truth[k] = x;
    z[k] = x.head<2>() + sigma * Eigen::Vector2d(nd(rng), nd(rng));
  }
  // forward pass (x_0 prior = m0, P0; step k>0 predicts with F(dt_k))
  std::vector<sk::RtsStep<4>> steps(T);
  sk::KalmanFilter<4, 2> kf;
  kf.reset(m0, p0);
  for (int k = 0; k < T; ++k) {
    if (k > 0) {
      steps[k].f = sk::cv_transition(dts[k]);
      kf.predict(steps[k].f, sk::cv_process_noise(dts[k], q));
    } else {
      steps[k].f = sk::CvMatrix::Identity();
    }
    steps[k].x_predicted = kf.state();
    steps[k].p_predicted = kf.covariance();
    ASSERT_TRUE(kf.update(z[k], h, r).accepted());
    steps[k].x_filtered = kf.state();
    steps[k].p_filtered = kf.covariance();
  }
  std::vector<sk::CvState> xs(T);
  std::vector<sk::CvMatrix> ps(T);
  ASSERT_TRUE(sk::rts_smooth<4>(steps, xs, ps));
  // batch: minimise |x0-m0|^2_{P0^-1} + sum |x_k - F x_{k-1}|^2_{Q^-1} + sum |z_k - H x_k|^2_{R^-1}
  const int n = 4 * T;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  const sk::CvMatrix p0i = p0.inverse();
  a.block<4, 4>(0, 0) += p0i;
  b.segment<4>(0) += p0i * m0;
  const Eigen::Matrix2d ri = r.inverse();
  for (int k = 0; k < T; ++k) {
    a.block<4, 4>(4 * k, 4 * k) += h.transpose() * ri * h;
    b.segment<4>(4 * k) += h.transpose() * ri * z[k];
    if (k > 0) {
      const sk::CvMatrix f = sk::cv_transition(dts[k]);
      const sk::CvMatrix qi = sk::cv_process_noise(dts[k], q).inverse();
      a.block<4, 4>(4 * k, 4 * k) += qi;
      a.block<4, 4>(4 * (k - 1), 4 * (k - 1)) += f.transpose() * qi * f;
      a.block<4, 4>(4 * k, 4 * (k - 1)) -= qi * f;
      a.block<4, 4>(4 * (k - 1), 4 * k) -= f.transpose() * qi;
    }
  }
  const Eigen::MatrixXd ainv = a.inverse();
  const Eigen::VectorXd batch = ainv * b;
  double err_s = 0, err_f = 0;
  for (int k = 0; k < T; ++k) {
    EXPECT_LT((xs[k] - batch.segment<4>(4 * k)).norm(), 1e-7 * (1 + xs[k].norm())) << k;
    // posterior marginal covariance = diagonal block of the inverse information matrix
    EXPECT_LT((ps[k] - ainv.block<4, 4>(4 * k, 4 * k)).norm(), 1e-7 * (1 + ps[k].norm())) << k;
    err_s += (xs[k] - truth[k]).head<2>().squaredNorm();
    err_f += (steps[k].x_filtered - truth[k]).head<2>().squaredNorm();
  }
  EXPECT_LT(err_s, err_f);
}

TEST(TrackerRts, RejectsMismatchedSizes) {
  std::vector<sk::RtsStep<4>> steps(3);
  std::vector<sk::CvState> xs(2);
  std::vector<sk::CvMatrix> ps(3);
  EXPECT_FALSE(sk::rts_smooth<4>(steps, xs, ps));
}

}  // namespace
