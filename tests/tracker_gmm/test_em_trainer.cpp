// EM trainer: recovery of known mixtures, brute-force oracle for one E and one M step, monotone
// likelihood, BIC model choice, determinism, bad input, zero allocations.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/gmm/em_trainer.hpp"
#include "synthetic_mixture.hpp"

namespace sm = sextant::gmm;

namespace {

sm::EmConfig small_config(std::size_t n) {
  sm::EmConfig c;
  c.max_samples = n;
  c.max_components = 6;
  c.components = 3;
  return c;
}

// Matches fitted components to the known ones by nearest mean.
int nearest(const sm::GaussianMixture<3>& g, const Eigen::Vector3d& mu) {
  int best = 0;
  for (int k = 1; k < g.components(); ++k)
    if ((g.component(k).mean() - mu).norm() < (g.component(best).mean() - mu).norm()) best = k;
  return best;
}

TEST(TrackerGmm, RecoversKnownMixtureFullAndDiagonal) {
  const tracker_test::KnownMixture truth;
  const auto x = tracker_test::sample_mixture(truth, 30000, 17);
  for (auto type : {sm::CovarianceType::kFull, sm::CovarianceType::kDiagonal}) {
    auto cfg = small_config(30000);
    cfg.covariance = type;
    sm::EmTrainer<3> em(cfg);
    const auto fit = em.fit(x);
    ASSERT_TRUE(fit.ok());
    EXPECT_TRUE(fit.converged);
    for (int j = 0; j < 3; ++j) {
      const int k = nearest(fit.model, truth.mu[j]);
      const auto& c = fit.model.component(k);
      EXPECT_NEAR(fit.model.weight(k), truth.w[j], 0.015);
      EXPECT_LT((c.mean() - truth.mu[j]).norm(), 0.06);
      Eigen::Matrix3d expect = truth.cov[j];
      if (type == sm::CovarianceType::kDiagonal)
        expect = Eigen::Matrix3d(expect.diagonal().asDiagonal());
      EXPECT_LT((c.covariance() - expect).norm() / expect.norm(), 0.06);
      if (type == sm::CovarianceType::kDiagonal) {
        EXPECT_EQ(c.covariance()(0, 1), 0.0);
      }
    }
  }
}

TEST(TrackerGmm, OneIterationMatchesBruteForceOracle) {
  const tracker_test::KnownMixture truth;
  const int n = 500;
  const auto x = tracker_test::sample_mixture(truth, n, 5);
  auto cfg = small_config(n);
  cfg.regularization = 0.0;
  sm::EmTrainer<3> em(cfg);
  std::array<double, 3> w{0.2, 0.3, 0.5};
  std::array<Eigen::Vector3d, 3> mu{Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(8, 0, 0),
                                    Eigen::Vector3d(-4, 6, 2)};
  std::array<Eigen::Matrix3d, 3> cov{Eigen::Matrix3d::Identity() * 4,
                                     Eigen::Matrix3d::Identity() * 3,
                                     Eigen::Matrix3d::Identity() * 2};
  cov[0](0, 1) = cov[0](1, 0) = 1.0;
  ASSERT_TRUE(em.set_parameters(3, w, mu, cov));
  const double ll = em.e_step(x);
  // oracle: explicit inverse/determinant densities, plain sums
  Eigen::MatrixXd r(n, 3);
  double ll_ref = 0.0;
  for (int i = 0; i < n; ++i) {
    double tot = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d d = x.col(i) - mu[k];
      const double p = w[k] * std::exp(-0.5 * d.dot(cov[k].inverse() * d)) /
                       std::sqrt(std::pow(2 * std::numbers::pi, 3) * cov[k].determinant());
      r(i, k) = p;
      tot += p;
    }
    r.row(i) /= tot;
    ll_ref += std::log(tot);
  }
  EXPECT_NEAR(ll, ll_ref, 1e-9 * std::abs(ll_ref));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(em.responsibility(i, k), r(i, k), 1e-12);
  em.m_step(x);
  for (int k = 0; k < 3; ++k) {
    const double nk = r.col(k).sum();
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) m += r(i, k) * x.col(i);
    m /= nk;
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i) c += r(i, k) * (x.col(i) - m) * (x.col(i) - m).transpose();
    c /= nk;
    EXPECT_NEAR(em.weight(k), nk / n, 1e-12);
    EXPECT_LT((em.mean(k) - m).norm(), 1e-10 * m.norm() + 1e-12);
    EXPECT_LT((em.covariance(k) - c).norm(), 1e-10 * c.norm());
  }
}

TEST(TrackerGmm, LikelihoodNeverDecreases) {
  const auto x = tracker_test::sample_mixture(tracker_test::KnownMixture{}, 3000, 8);
  auto cfg = small_config(3000);
  cfg.regularization = 0.0;
  sm::EmTrainer<3> em(cfg);
  std::array<double, 3> w{1.0 / 3, 1.0 / 3, 1.0 / 3};
  std::array<Eigen::Vector3d, 3> mu{Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0),
                                    Eigen::Vector3d(0, 0, 1)};
  std::array<Eigen::Matrix3d, 3> cov;
  cov.fill(Eigen::Matrix3d::Identity() * 30);
  ASSERT_TRUE(em.set_parameters(3, w, mu, cov));
  double prev = em.e_step(x);
  for (int it = 0; it < 60; ++it) {
    em.m_step(x);
    const double ll = em.e_step(x);
    ASSERT_GE(ll, prev - 1e-9 * std::abs(prev)) << it;
    prev = ll;
  }
}

TEST(TrackerGmm, BicChoosesTheTrueComponentCount) {
  const auto x = tracker_test::sample_mixture(tracker_test::KnownMixture{}, 6000, 21);
  sm::EmTrainer<3> em(small_config(6000));
  int best_k = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 5; ++k) {
    const auto f = em.fit(x, k);
    ASSERT_TRUE(f.ok()) << k;
    if (f.bic < best) {
      best = f.bic;
      best_k = k;
    }
  }
  EXPECT_EQ(best_k, 3);
}

TEST(TrackerGmm, DeterministicForASeed) {
  const auto x = tracker_test::sample_mixture(tracker_test::KnownMixture{}, 2000, 2);
  sm::EmTrainer<3> a(small_config(2000)), b(small_config(2000));
  const auto fa = a.fit(x), fb = b.fit(x), fa2 = a.fit(x);
  ASSERT_TRUE(fa.ok());
  EXPECT_EQ(fa.log_likelihood, fb.log_likelihood);
  EXPECT_EQ(fa.log_likelihood, fa2.log_likelihood);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(fa.model.component(k).mean(), fb.model.component(k).mean());
}

TEST(TrackerGmm, RejectsBadInput) {
  sm::EmTrainer<3> em(small_config(100));
  Eigen::Matrix<double, 3, Eigen::Dynamic> x =
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Random(3, 50);
  x(1, 7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(em.fit(x).status, sm::FitStatus::kNonFiniteSample);
  const Eigen::Matrix<double, 3, Eigen::Dynamic> big =
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 101);
  EXPECT_EQ(em.fit(big).status, sm::FitStatus::kTooManySamples);
  const Eigen::Matrix<double, 3, Eigen::Dynamic> two =
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 2);
  EXPECT_EQ(em.fit(two).status, sm::FitStatus::kTooFewSamples);
  sm::EmConfig c;
  c.components = 0;
  EXPECT_NE(c.validate().find("components"), std::string::npos);
  c = {};
  c.max_components = 99;
  EXPECT_NE(c.validate().find("max_components"), std::string::npos);
  c = {};
  c.regularization = std::nan("");
  EXPECT_NE(c.validate().find("regularization"), std::string::npos);
  sm::GaussianMixture<3> g;
  std::array<double, 2> w{0.5, 0.6};
  std::array<Eigen::Vector3d, 2> mu{Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()};
  std::array<Eigen::Matrix3d, 2> cov{Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()};
  EXPECT_FALSE(g.set(2, w, mu, cov));  // weights sum to 1.1
  w[1] = 0.5;
  cov[1](2, 2) = std::nan("");
  EXPECT_FALSE(g.set(2, w, mu, cov));
  cov[1](2, 2) = 1.0;
  EXPECT_TRUE(g.set(2, w, mu, cov));
}

TEST(TrackerGmm, EmStepsAndFitAllocateNothing) {
  const auto x = tracker_test::sample_mixture(tracker_test::KnownMixture{}, 5000, 4);
  for (auto type : {sm::CovarianceType::kFull, sm::CovarianceType::kDiagonal}) {
    auto cfg = small_config(5000);
    cfg.covariance = type;
    sm::EmTrainer<3> em(cfg);
    sextant::AllocationScope scope;
    const auto f = em.fit(x);
    for (int it = 0; it < 5; ++it) {
      (void)em.e_step(x);
      em.m_step(x);
    }
    EXPECT_EQ(scope.count(), 0u);
    EXPECT_TRUE(f.ok());
  }
}

}  // namespace
