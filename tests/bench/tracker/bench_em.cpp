// EM iterations: EmTrainer vs cv::ml::EM::trainE from the same start (weights, means,
// covariances) for the same number of iterations, K = 3, full covariances, on the course's 4,868
// ball pixels and on 10^6 synthetic 3D samples. trainE with maxCount = T runs T E steps and T - 1
// M steps; ours runs the same. Reports ms per iteration for each, the speed-up and the largest
// relative difference per parameter kind (weights, means, covariances), also as a plain-text
// summary line because Google Benchmark shows tiny counters with SI prefixes (f = 1e-15).
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <opencv2/core/eigen.hpp>
#include <opencv2/ml.hpp>
#include <random>
#include <string>
#include <vector>

#include "sextant/gmm/em_trainer.hpp"
#include "thread_cpu_time.hpp"

namespace sm = sextant::gmm;
using Samples = Eigen::Matrix<double, 3, Eigen::Dynamic>;

namespace {

Samples course_pixels() {
  std::ifstream f(std::string(SEXTANT_SHARED_DATA_DIR) + "/course/w1/ball_pixels_rgb.csv");
  std::string line;
  std::getline(f, line);
  std::vector<double> v;
  int r, g, b;
  char c;
  while (f >> r >> c >> g >> c >> b) v.insert(v.end(), {double(r), double(g), double(b)});
  return Eigen::Map<Samples>(v.data(), 3, static_cast<Eigen::Index>(v.size() / 3));
}

Samples synthetic(int n) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd;
  std::discrete_distribution<int> comp({0.5, 0.3, 0.2});
  const Eigen::Vector3d mu[3] = {{0, 0, 0}, {6, 1, -2}, {-4, 5, 3}};
  Samples x(3, n);
  for (int i = 0; i < n; ++i) {
    const int k = comp(rng);
    x.col(i) = mu[k] + Eigen::Vector3d(nd(rng), (1.0 + 0.5 * k) * nd(rng), nd(rng));
  }
  return x;
}

struct Start {
  std::array<double, 3> w{1.0 / 3, 1.0 / 3, 1.0 / 3};
  std::array<Eigen::Vector3d, 3> mu;
  std::array<Eigen::Matrix3d, 3> cov;
};

Start start_for(const Samples& x) {
  Start s;
  const Eigen::Vector3d m = x.rowwise().mean();
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < x.cols(); ++i) c += (x.col(i) - m) * (x.col(i) - m).transpose();
  c /= static_cast<double>(x.cols());
  const Eigen::Index n = x.cols();
  s.mu = {x.col(0), x.col(n / 3), x.col(2 * n / 3)};
  s.cov = {c, c, c};
  return s;
}

void run_ratio(benchmark::State& state, const char* label, const Samples& x, int iterations) {
  if (x.cols() == 0) {
    state.SkipWithError("missing data");
    return;
  }
  const Start s = start_for(x);
  sm::EmConfig cfg;
  cfg.max_samples = static_cast<std::size_t>(x.cols());
  cfg.regularization = 0.0;
  sm::EmTrainer<3> em(cfg);
  cv::Mat samples;
  const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> xt = x.transpose();
  cv::eigen2cv(xt, samples);
  cv::Mat means0(3, 3, CV_64F), weights0(1, 3, CV_64F);
  std::vector<cv::Mat> covs0(3);
  for (int k = 0; k < 3; ++k) {
    for (int d = 0; d < 3; ++d) means0.at<double>(k, d) = s.mu[k](d);
    weights0.at<double>(0, k) = s.w[k];
    cv::eigen2cv(s.cov[k], covs0[k]);
  }
  double ours = 0, theirs = 0;
  // Largest relative difference per parameter kind over components (and runs): weights relative
  // to OpenCV's weight, means per coordinate relative to max(1, |mean|), covariances as
  // ||C - C_ocv||_F / ||C_ocv||_F.
  double rel_w = 0, rel_mu = 0, rel_cov = 0;
  int runs = 0;
  for (auto _ : state) {
    auto t0 = tracker_bench::thread_cpu_seconds();
    if (!em.set_parameters(3, s.w, s.mu, s.cov)) state.SkipWithError("bad start");
    (void)em.e_step(x);
    for (int it = 1; it < iterations; ++it) {
      em.m_step(x);
      (void)em.e_step(x);
    }
    auto t1 = tracker_bench::thread_cpu_seconds();
    auto ocv = cv::ml::EM::create();
    ocv->setClustersNumber(3);
    ocv->setCovarianceMatrixType(cv::ml::EM::COV_MAT_GENERIC);
    ocv->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT, iterations, 0.0));
    auto t2 = tracker_bench::thread_cpu_seconds();
    ocv->trainE(samples, means0, covs0, weights0);
    auto t3 = tracker_bench::thread_cpu_seconds();
    ours += (t1 - t0);
    theirs += (t3 - t2);
    ++runs;
    const cv::Mat om = ocv->getMeans(), ow = ocv->getWeights();
    std::vector<cv::Mat> oc;
    ocv->getCovs(oc);
    for (int k = 0; k < 3; ++k) {
      rel_w = std::max(rel_w, std::abs(em.weight(k) - ow.at<double>(0, k)) / ow.at<double>(0, k));
      for (int d = 0; d < 3; ++d)
        rel_mu = std::max(rel_mu, std::abs(em.mean(k)(d) - om.at<double>(k, d)) /
                                      std::max(1.0, std::abs(om.at<double>(k, d))));
      Eigen::Matrix3d c;
      cv::cv2eigen(oc[k], c);
      rel_cov = std::max(rel_cov, (em.covariance(k) - c).norm() / c.norm());
    }
  }
  const double per = static_cast<double>(runs) * iterations;
  const double max_rel = std::max({rel_w, rel_mu, rel_cov});
  state.counters["samples"] = static_cast<double>(x.cols());
  state.counters["iterations"] = iterations;
  state.counters["sextant_ms_per_iter"] = 1e3 * ours / per;
  state.counters["opencv_ms_per_iter"] = 1e3 * theirs / per;
  state.counters["speedup"] = theirs / ours;
  // Google Benchmark prints counters with SI prefixes: "60.6f" is 60.6e-15, not 60.6. The summary
  // line below prints the same figures in plain scientific notation.
  state.counters["max_rel_param_diff"] = max_rel;
  state.counters["max_rel_weight_diff"] = rel_w;
  state.counters["max_rel_mean_diff"] = rel_mu;
  state.counters["max_rel_cov_diff"] = rel_cov;
  std::printf(
      "%s: %lld samples, %d iterations: sextant %.4f ms/iter, opencv %.4f ms/iter, "
      "speedup %.1fx; max relative diff: weights %.3e, means %.3e, covariances %.3e (all %.3e)\n",
      label, static_cast<long long>(x.cols()), iterations, 1e3 * ours / per, 1e3 * theirs / per,
      theirs / ours, rel_w, rel_mu, rel_cov, max_rel);
}

void BM_EmRatioCourse(benchmark::State& state) {
  static const Samples x = course_pixels();
  run_ratio(state, "BM_EmRatioCourse", x, 100);
}
BENCHMARK(BM_EmRatioCourse)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_EmRatioSynthetic1M(benchmark::State& state) {
  static const Samples x = synthetic(1'000'000);
  run_ratio(state, "BM_EmRatioSynthetic1M", x, 3);
}
BENCHMARK(BM_EmRatioSynthetic1M)->Unit(benchmark::kMillisecond)->Iterations(1);

// Our EM iteration alone (E + M) for Google Benchmark's own statistics.
void BM_SextantEmIterationCourse(benchmark::State& state) {
  static const Samples x = course_pixels();
  const Start s = start_for(x);
  sm::EmConfig cfg;
  cfg.max_samples = static_cast<std::size_t>(x.cols());
  sm::EmTrainer<3> em(cfg);
  if (!em.set_parameters(3, s.w, s.mu, s.cov)) state.SkipWithError("bad start");
  (void)em.e_step(x);
  for (auto _ : state) {
    em.m_step(x);
    benchmark::DoNotOptimize(em.e_step(x));
  }
}
BENCHMARK(BM_SextantEmIterationCourse)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
