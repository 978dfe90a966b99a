// KF step (predict + gated Joseph update, 4 states, 2 measurements, CV model) vs
// cv::KalmanFilter (CV_64F, predict + correct) on the same measurement sequence.
// BM_KalmanRatio runs all in one loop and reports the speed-ups and the largest state differences:
//   general:    predict(F, Q) + update(z, H, R, gate) with dense F and H (Joseph form, NIS gate);
//   structured: predict_constant_velocity(dt, Q) + update_leading(z, R, gate): the same Joseph form
//               and gate exploiting F = [I dt I; 0 I] and H = [I 0] (kalman_filter.hpp).
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <opencv2/core/eigen.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>
#include <vector>

#include "sextant/kalman/chi_square.hpp"
#include "sextant/kalman/constant_velocity.hpp"
#include "sextant/kalman/kalman_filter.hpp"
#include "thread_cpu_time.hpp"

namespace sk = sextant::kalman;

namespace {

constexpr double kDt = 1.0 / 30.0;

std::vector<Eigen::Vector2d> measurements(int n) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> nd;
  std::vector<Eigen::Vector2d> z(n);
  Eigen::Vector2d p(100, 100), v(30, -10);
  for (int i = 0; i < n; ++i) {
    p += v * kDt;
    z[i] = p + Eigen::Vector2d(nd(rng), nd(rng));
  }
  return z;
}

struct Setup {
  sk::CvMatrix f = sk::cv_transition(kDt), q = sk::cv_process_noise(kDt, 100.0);
  sk::CvObs h = sk::cv_observation();
  Eigen::Matrix2d r = Eigen::Matrix2d::Identity();
  sk::CvState x0 = sk::CvState(100, 100, 0, 0);
  sk::CvMatrix p0 = sk::CvMatrix::Identity() * 100.0;
  double gate = sk::chi_square_quantile(0.9997, 2.0);
};

cv::KalmanFilter make_cv(const Setup& s) {
  cv::KalmanFilter k(4, 2, 0, CV_64F);
  cv::eigen2cv(s.f, k.transitionMatrix);
  cv::eigen2cv(s.q, k.processNoiseCov);
  cv::eigen2cv(s.h, k.measurementMatrix);
  cv::Mat r;
  cv::eigen2cv(s.r, r);
  r.copyTo(k.measurementNoiseCov);
  cv::eigen2cv(s.x0, k.statePost);
  cv::eigen2cv(s.p0, k.errorCovPost);
  return k;
}

const std::vector<Eigen::Vector2d>& data() {
  static const auto z = measurements(4096);
  return z;
}

void BM_SextantKalmanStep(benchmark::State& state) {
  const Setup s;
  sk::KalmanFilter<4, 2> kf;
  kf.reset(s.x0, s.p0);
  const auto& z = data();
  std::size_t i = 0;
  for (auto _ : state) {
    kf.predict(s.f, s.q);
    auto r = kf.update(z[i++ & 4095], s.h, s.r, s.gate);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(kf.state().data());
  }
}
BENCHMARK(BM_SextantKalmanStep);

void BM_SextantKalmanStepStructured(benchmark::State& state) {
  const Setup s;
  sk::KalmanFilter<4, 2> kf;
  kf.reset(s.x0, s.p0);
  const auto& z = data();
  std::size_t i = 0;
  for (auto _ : state) {
    kf.predict_constant_velocity(kDt, s.q);
    auto r = kf.update_leading(z[i++ & 4095], s.r, s.gate);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(kf.state().data());
  }
}
BENCHMARK(BM_SextantKalmanStepStructured);

void BM_OpenCvKalmanStep(benchmark::State& state) {
  const Setup s;
  cv::KalmanFilter k = make_cv(s);
  const auto& z = data();
  cv::Mat zm(2, 1, CV_64F);
  std::size_t i = 0;
  for (auto _ : state) {
    k.predict();
    zm.at<double>(0) = z[i & 4095](0);
    zm.at<double>(1) = z[i++ & 4095](1);
    benchmark::DoNotOptimize(k.correct(zm).data);
  }
}
BENCHMARK(BM_OpenCvKalmanStep);

// Both filters over the same 4096 measurements per iteration; states compared after each step.
void BM_KalmanRatio(benchmark::State& state) {
  const Setup s;
  const auto& z = data();
  double ours = 0, structured = 0, theirs = 0, max_diff = 0, max_diff_structured = 0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    sk::KalmanFilter<4, 2> kf;
    kf.reset(s.x0, s.p0);
    cv::KalmanFilter k = make_cv(s);
    std::vector<sk::CvState> xs(z.size());
    auto t0 = tracker_bench::thread_cpu_seconds();
    for (std::size_t i = 0; i < z.size(); ++i) {
      kf.predict(s.f, s.q);
      (void)kf.update(z[i], s.h, s.r, s.gate);
      xs[i] = kf.state();
    }
    auto t1 = tracker_bench::thread_cpu_seconds();
    sk::KalmanFilter<4, 2> kfs;
    kfs.reset(s.x0, s.p0);
    std::vector<sk::CvState> xst(z.size());
    auto t4 = tracker_bench::thread_cpu_seconds();
    for (std::size_t i = 0; i < z.size(); ++i) {
      kfs.predict_constant_velocity(kDt, s.q);
      (void)kfs.update_leading(z[i], s.r, s.gate);
      xst[i] = kfs.state();
    }
    auto t5 = tracker_bench::thread_cpu_seconds();
    structured += (t5 - t4);
    cv::Mat zm(2, 1, CV_64F);
    std::vector<sk::CvState> xo(z.size());
    auto t2 = tracker_bench::thread_cpu_seconds();
    for (std::size_t i = 0; i < z.size(); ++i) {
      k.predict();
      zm.at<double>(0) = z[i](0);
      zm.at<double>(1) = z[i](1);
      const cv::Mat& post = k.correct(zm);
      for (int j = 0; j < 4; ++j) xo[i](j) = post.at<double>(j);
    }
    auto t3 = tracker_bench::thread_cpu_seconds();
    ours += (t1 - t0);
    theirs += (t3 - t2);
    for (std::size_t i = 0; i < z.size(); ++i) {
      max_diff = std::max(max_diff, (xs[i] - xo[i]).norm() / (1.0 + xo[i].norm()));
      max_diff_structured =
          std::max(max_diff_structured, (xst[i] - xo[i]).norm() / (1.0 + xo[i].norm()));
    }
    steps += static_cast<std::int64_t>(z.size());
  }
  state.counters["sextant_ns_per_step"] = 1e9 * ours / static_cast<double>(steps);
  state.counters["opencv_ns_per_step"] = 1e9 * theirs / static_cast<double>(steps);
  state.counters["speedup"] = theirs / ours;
  state.counters["max_rel_state_diff"] = max_diff;
  state.counters["structured_ns_per_step"] = 1e9 * structured / static_cast<double>(steps);
  state.counters["speedup_structured"] = theirs / structured;
  state.counters["max_rel_state_diff_structured"] = max_diff_structured;
  if (max_diff > 1e-9 || max_diff_structured > 1e-9)
    state.SkipWithError("states differ from cv::KalmanFilter by more than 1e-9");
}
BENCHMARK(BM_KalmanRatio)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
