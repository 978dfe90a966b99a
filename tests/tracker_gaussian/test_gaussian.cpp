// Gaussian MLE and densities against closed forms and explicit-inverse formulas.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/gaussian/gaussian.hpp"
#include "sextant/gaussian/gaussian1d.hpp"
#include "sextant/gaussian/log_sum_exp.hpp"

namespace sg = sextant::gaussian;

namespace {

TEST(TrackerGaussian1D, MleMatchesClosedForm) {
  const std::vector<double> x{1.0, 2.0, 4.0, 7.0};
  const auto f = sg::fit_gaussian_1d(x);
  ASSERT_TRUE(f.ok);
  EXPECT_DOUBLE_EQ(f.model.mean, 3.5);
  // (6.25 + 2.25 + 0.25 + 12.25) / 4
  EXPECT_DOUBLE_EQ(f.model.variance, 21.0 / 4.0);
  const double x0 = 0.3;
  const double expect =
      std::exp(-(x0 - 3.5) * (x0 - 3.5) / (2 * 5.25)) / std::sqrt(2 * std::numbers::pi * 5.25);
  EXPECT_NEAR(f.model.pdf(x0), expect, 1e-15);
}

TEST(TrackerGaussian1D, RejectsDegenerateInput) {
  EXPECT_FALSE(sg::fit_gaussian_1d({}).ok);
  const std::vector<double> same{2.0, 2.0, 2.0};
  EXPECT_FALSE(sg::fit_gaussian_1d(same).ok);
  const std::vector<double> nan{1.0, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_FALSE(sg::fit_gaussian_1d(nan).ok);
}

TEST(TrackerGaussian1D, RecoversParametersFromSamples) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd(-2.0, 3.0);
  std::vector<double> x(200000);
  for (double& v : x) v = nd(rng);
  const auto f = sg::fit_gaussian_1d(x);
  ASSERT_TRUE(f.ok);
  // standard errors: 3/sqrt(N) = 0.0067 for the mean, 9*sqrt(2/N) = 0.028 for the variance
  EXPECT_NEAR(f.model.mean, -2.0, 5 * 0.0067);
  EXPECT_NEAR(f.model.variance, 9.0, 5 * 0.028);
}

TEST(TrackerGaussian, LogPdfAndMahalanobisMatchExplicitInverse) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix3d a;
    for (int i = 0; i < 9; ++i) a(i) = u(rng);
    const Eigen::Matrix3d cov = a * a.transpose() + 0.1 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d mu(u(rng), u(rng), u(rng));
    sg::Gaussian<3> g;
    ASSERT_TRUE(g.set(mu, cov));
    const Eigen::Vector3d x(u(rng) * 3, u(rng) * 3, u(rng) * 3);
    const double maha = (x - mu).dot(cov.inverse() * (x - mu));
    const double lp =
        -0.5 * maha - 0.5 * std::log(std::pow(2 * std::numbers::pi, 3) * cov.determinant());
    EXPECT_NEAR(g.mahalanobis_squared(x), maha, 1e-9 * (1 + maha));
    EXPECT_NEAR(g.log_pdf(x), lp, 1e-9 * (1 + std::abs(lp)));
    EXPECT_NEAR(g.log_det(), std::log(cov.determinant()), 1e-10);
  }
}

TEST(TrackerGaussian, RejectsNonSpdOrNaN) {
  sg::Gaussian<2> g;
  Eigen::Matrix2d bad;
  bad << 1, 2, 2, 1;  // eigenvalues 3, -1
  EXPECT_FALSE(g.set(Eigen::Vector2d::Zero(), bad));
  EXPECT_FALSE(g.set(Eigen::Vector2d(std::nan(""), 0), Eigen::Matrix2d::Identity()));
  EXPECT_DOUBLE_EQ(g.covariance()(0, 1), 0.0);  // unchanged
}

TEST(TrackerGaussian, MleMatchesBruteForceAndRecoversTruth) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd;
  Eigen::Matrix3d l;
  l << 2, 0, 0, 0.5, 1, 0, -0.3, 0.2, 0.5;
  const Eigen::Vector3d mu(10, -5, 2);
  const int n = 100000;
  Eigen::Matrix<double, 3, Eigen::Dynamic> x(3, n);
  for (int i = 0; i < n; ++i) x.col(i) = mu + l * Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
  const auto f = sg::fit_gaussian<3>(x);
  ASSERT_TRUE(f.ok);
  // brute force: one-pass raw moments E[x x^T] - mu mu^T
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    s += x.col(i);
    ss += x.col(i) * x.col(i).transpose();
  }
  const Eigen::Vector3d m = s / n;
  const Eigen::Matrix3d c = ss / n - m * m.transpose();
  EXPECT_LT((f.mean - m).norm(), 1e-9);
  EXPECT_LT((f.covariance - c).norm(), 1e-7);
  const Eigen::Matrix3d truth = l * l.transpose();
  EXPECT_LT((f.mean - mu).norm(), 0.05);
  EXPECT_LT((f.covariance - truth).norm() / truth.norm(), 0.02);
}

TEST(TrackerGaussian, EvaluationAllocatesNothing) {
  sg::Gaussian<3> g;
  ASSERT_TRUE(g.set(Eigen::Vector3d(1, 2, 3), 2.0 * Eigen::Matrix3d::Identity()));
  sextant::AllocationScope scope;
  double acc = 0;
  for (int i = 0; i < 100; ++i) acc += g.log_pdf(Eigen::Vector3d(i, 0, 1));
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(std::isfinite(acc));
}

TEST(TrackerLogSumExp, StableForLargeMagnitudes) {
  const std::vector<double> a{1000.0, 1000.0};
  EXPECT_NEAR(sg::log_sum_exp(a), 1000.0 + std::log(2.0), 1e-12);
  const std::vector<double> b{-1000.0, -1001.0};
  EXPECT_NEAR(sg::log_sum_exp(b), -1000.0 + std::log1p(std::exp(-1.0)), 1e-12);
  const std::vector<double> c{std::log(0.2), std::log(0.3)};
  EXPECT_NEAR(sg::log_sum_exp(c), std::log(0.5), 1e-15);
  EXPECT_EQ(sg::log_sum_exp({}), -std::numeric_limits<double>::infinity());
}

}  // namespace
