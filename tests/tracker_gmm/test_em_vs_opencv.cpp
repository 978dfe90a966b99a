// EmTrainer against OpenCV's cv::ml::EM (an independent implementation: eigen-decomposed
// covariances, its own E/M code) from the same start for the same number of iterations.
// cv::ml::EM::trainE with maxCount = T runs T E steps and T - 1 M steps (it would stop earlier if
// the log-likelihood ever decreased; the log-likelihood check below catches that).
// The course comparison runs 100 iterations (30 under sanitizers), the count of
// BM_EmRatioCourse: over iterations 30..100 the smallest course component shrinks from weight
// 0.24 to 0.12, so the late, slow phase of EM is compared too. Measured agreement (every T
// = 1..100): at most 6.7e-13 relative (covariances, T = 74, while the components
// reorganise), 6.1e-14 at T = 100; the tolerance is 1e-5.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core/eigen.hpp>
#include <opencv2/ml.hpp>
#include <vector>

#include "course_pixels.hpp"
#include "sextant/gmm/em_trainer.hpp"
#include "synthetic_mixture.hpp"

namespace sm = sextant::gmm;

namespace {

double rel(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

void compare(const Eigen::Matrix<double, 3, Eigen::Dynamic>& x, int iterations) {
  const int n = static_cast<int>(x.cols());
  // start: three spread samples, the global covariance, equal weights
  Eigen::Vector3d gm = x.rowwise().mean();
  Eigen::Matrix3d gc = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) gc += (x.col(i) - gm) * (x.col(i) - gm).transpose();
  gc /= n;
  std::array<double, 3> w{1.0 / 3, 1.0 / 3, 1.0 / 3};
  std::array<Eigen::Vector3d, 3> mu{x.col(0), x.col(n / 3), x.col(2 * n / 3)};
  std::array<Eigen::Matrix3d, 3> cov{gc, gc, gc};

  sm::EmConfig cfg;
  cfg.max_samples = x.cols();
  cfg.regularization = 0.0;  // OpenCV adds none (it only clamps eigenvalues at DBL_EPSILON)
  sm::EmTrainer<3> em(cfg);
  ASSERT_TRUE(em.set_parameters(3, w, mu, cov));
  double ll = em.e_step(x);
  for (int it = 1; it < iterations; ++it) {
    em.m_step(x);
    ll = em.e_step(x);
  }
  ASSERT_EQ(em.degenerate_updates(), 0);

  cv::Mat samples;
  const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> xt = x.transpose();
  cv::eigen2cv(xt, samples);
  cv::Mat means0(3, 3, CV_64F), weights0(1, 3, CV_64F);
  std::vector<cv::Mat> covs0(3);
  for (int k = 0; k < 3; ++k) {
    for (int d = 0; d < 3; ++d) means0.at<double>(k, d) = mu[k](d);
    weights0.at<double>(0, k) = w[k];
    cv::eigen2cv(cov[k], covs0[k]);
  }
  auto ocv = cv::ml::EM::create();
  ocv->setClustersNumber(3);
  ocv->setCovarianceMatrixType(cv::ml::EM::COV_MAT_GENERIC);
  ocv->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT, iterations, 0.0));
  cv::Mat ocv_ll;  // per-sample log-likelihoods of OpenCV's last E step
  ASSERT_TRUE(ocv->trainE(samples, means0, covs0, weights0, ocv_ll));
  // Same total log-likelihood of the final parameters: also proves OpenCV ran every iteration.
  EXPECT_LT(std::abs(ll - cv::sum(ocv_ll)[0]) / std::abs(ll), 1e-9);
  const cv::Mat om = ocv->getMeans(), ow = ocv->getWeights();
  std::vector<cv::Mat> oc;
  ocv->getCovs(oc);
  for (int k = 0; k < 3; ++k) {
    // weights lie in (0, 1): relative to the weight itself, not to max(1, |w|)
    EXPECT_LT(std::abs(em.weight(k) - ow.at<double>(0, k)) / ow.at<double>(0, k), 1e-5) << k;
    for (int d = 0; d < 3; ++d) EXPECT_LT(rel(em.mean(k)(d), om.at<double>(k, d)), 1e-5) << k;
    Eigen::Matrix3d c;
    cv::cv2eigen(oc[k], c);
    EXPECT_LT((em.covariance(k) - c).norm() / c.norm(), 1e-5) << k;
  }
}

TEST(TrackerGmmVsOpenCv, SameStartSameIterationsSyntheticAgreeTo1e5) {
  compare(tracker_test::sample_mixture(tracker_test::KnownMixture{}, 4000, 77), 30);
}

TEST(TrackerGmmVsOpenCv, SameStartHundredIterationsCoursePixelsAgreeTo1e5) {
  if (!std::filesystem::exists(tracker_test::course_pixels_path()))
    GTEST_SKIP() << "missing " << tracker_test::course_pixels_path();
  const auto x = tracker_test::load_course_pixels();
  ASSERT_EQ(x.cols(), 4868);
  // Under ASan every one of OpenCV's many small cv::Mat allocations goes through the sanitizer's
  // allocator: 100 iterations take ~39 s there (vs ~3 s in Release), so the sanitizer build runs
  // the first 30 (same code paths of ours; the 100-iteration agreement is asserted in Release).
#if defined(SEXTANT_SANITIZE)
  constexpr int kIterations = 30;
#else
  constexpr int kIterations = 100;  // = BM_EmRatioCourse
#endif
  compare(x, kIterations);
}

}  // namespace
