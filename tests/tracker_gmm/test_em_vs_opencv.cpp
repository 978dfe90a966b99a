// EmTrainer against OpenCV's cv::ml::EM (an independent implementation: eigen-decomposed
// covariances, its own E/M code) from the same start for the same number of iterations.
// cv::ml::EM::trainE with maxCount = T runs T E steps and T - 1 M steps.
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
  (void)em.e_step(x);
  for (int it = 1; it < iterations; ++it) {
    em.m_step(x);
    (void)em.e_step(x);
  }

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
  ASSERT_TRUE(ocv->trainE(samples, means0, covs0, weights0));
  const cv::Mat om = ocv->getMeans(), ow = ocv->getWeights();
  std::vector<cv::Mat> oc;
  ocv->getCovs(oc);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(rel(em.weight(k), ow.at<double>(0, k)), 1e-5) << k;
    for (int d = 0; d < 3; ++d) EXPECT_LT(rel(em.mean(k)(d), om.at<double>(k, d)), 1e-5) << k;
    Eigen::Matrix3d c;
    cv::cv2eigen(oc[k], c);
    EXPECT_LT((em.covariance(k) - c).norm() / c.norm(), 1e-5) << k;
  }
}

TEST(TrackerGmmVsOpenCv, SameStartSameIterationsSyntheticAgreeTo1e5) {
  compare(tracker_test::sample_mixture(tracker_test::KnownMixture{}, 4000, 77), 30);
}

TEST(TrackerGmmVsOpenCv, SameStartSameIterationsCoursePixelsAgreeTo1e5) {
  if (!std::filesystem::exists(tracker_test::course_pixels_path()))
    GTEST_SKIP() << "missing " << tracker_test::course_pixels_path();
  const auto x = tracker_test::load_course_pixels();
  ASSERT_EQ(x.cols(), 4868);
  compare(x, 30);
}

}  // namespace
