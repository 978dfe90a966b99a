// Detection of one 640x480 frame (w1/train/001.png resized) with the w1 two-class colour model
// (ball GMM K = 3 from the 4,868 course pixels, background GMM K = 3 from every 3rd pixel of the 19
// w1 frames, RGB; the recipe of tests/tracker_detector): the LUT detector vs the same pipeline
// with direct per-pixel evaluation of both GMMs vs cv::ml::EM::predict2 per pixel on two EM
// objects holding the same mixtures (classification only, i.e. a lower bound on an OpenCV-based
// detector). BM_DetectRatio times all three on the same frame in one run (thread CPU time) and
// reports frames per second and the speed-ups.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>
#include <string>
#include <vector>

#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/ball_detector/color_training.hpp"
#include "thread_cpu_time.hpp"

namespace sb = sextant::ball_detector;
using Samples = Eigen::Matrix<double, 3, Eigen::Dynamic>;

namespace {

const std::string kData = SEXTANT_SHARED_DATA_DIR;

struct Fixture {
  bool ok = false;
  cv::Mat frame;  // 640x480 BGR
  sb::ColorModel model;
  cv::Ptr<cv::ml::EM> ocv, ocv_bg;
  Fixture() {
    std::ifstream f(kData + "/course/w1/ball_pixels_rgb.csv");
    const cv::Mat img = cv::imread(kData + "/course/w1/train/001.png", cv::IMREAD_COLOR);
    if (!f || img.empty()) return;
    std::string line;
    std::getline(f, line);
    std::vector<double> v;
    int r, g, b;
    char c;
    while (f >> r >> c >> g >> c >> b) v.insert(v.end(), {double(r), double(g), double(b)});
    const Samples px = Eigen::Map<Samples>(v.data(), 3, static_cast<Eigen::Index>(v.size() / 3));
    std::vector<double> bgv;
    for (int i = 1; i <= 19; ++i) {
      char name[64];
      std::snprintf(name, sizeof name, "/course/w1/train/%03d.png", i);
      const cv::Mat im = cv::imread(kData + name, cv::IMREAD_COLOR);
      if (im.empty()) return;
      for (int y = 0; y < im.rows; y += 3)
        for (int x = 0; x < im.cols; x += 3) {
          const auto p = im.at<cv::Vec3b>(y, x);
          bgv.insert(bgv.end(), {double(p[2]), double(p[1]), double(p[0])});
        }
    }
    const Samples bg =
        Eigen::Map<Samples>(bgv.data(), 3, static_cast<Eigen::Index>(bgv.size() / 3));
    sextant::gmm::EmConfig em;
    em.max_samples = static_cast<std::size_t>(std::max(px.cols(), bg.cols()));
    const auto t = sb::train_two_class_model(px, bg, sb::ColorSpace::kRgb, em, 3, 0.95);
    if (!t.fit.ok() || !t.background_fit.ok()) return;
    model = t.model;
    cv::resize(img, frame, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
    ocv = opencv_em(px, model.mixture);
    ocv_bg = opencv_em(px, model.background);
    ok = ocv && ocv_bg;
  }
  // OpenCV EM holding exactly `mix`: trainE with maxCount = 1 runs one E step and no M step.
  static cv::Ptr<cv::ml::EM> opencv_em(const Samples& px,
                                       const sextant::gmm::GaussianMixture<3>& mix) {
    cv::Mat samples;
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> xt = px.transpose();
    cv::eigen2cv(xt, samples);
    const int k = mix.components();
    cv::Mat means0(k, 3, CV_64F), weights0(1, k, CV_64F);
    std::vector<cv::Mat> covs0(k);
    for (int j = 0; j < k; ++j) {
      const auto& comp = mix.component(j);
      for (int d = 0; d < 3; ++d) means0.at<double>(j, d) = comp.mean()(d);
      weights0.at<double>(0, j) = mix.weight(j);
      cv::eigen2cv(comp.covariance(), covs0[j]);
    }
    auto e = cv::ml::EM::create();
    e->setClustersNumber(k);
    e->setCovarianceMatrixType(cv::ml::EM::COV_MAT_GENERIC);
    e->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT, 1, 0.0));
    if (!e->trainE(samples, means0, covs0, weights0)) return nullptr;
    return e;
  }
  [[nodiscard]] sb::ImageView view() const {
    return {frame.data, frame.cols, frame.rows, static_cast<int>(frame.step[0]),
            sb::PixelOrder::kBgr};
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// predict2 on every pixel, thresholded like the detector (mask only).
int predict2_mask(const Fixture& fx, std::vector<std::uint8_t>& mask) {
  cv::Mat sample(1, 3, CV_64F);
  int fg = 0;
  for (int y = 0; y < fx.frame.rows; ++y) {
    const auto* row = fx.frame.ptr<cv::Vec3b>(y);
    for (int x = 0; x < fx.frame.cols; ++x) {
      sample.at<double>(0) = row[x][2];
      sample.at<double>(1) = row[x][1];
      sample.at<double>(2) = row[x][0];
      const double score = fx.ocv->predict2(sample, cv::noArray())[0] -
                           fx.ocv_bg->predict2(sample, cv::noArray())[0];
      const std::uint8_t on = score >= fx.model.threshold ? 1 : 0;
      mask[static_cast<std::size_t>(y) * fx.frame.cols + x] = on;
      fg += on;
    }
  }
  return fg;
}

void BM_DetectLut(benchmark::State& state) {
  const Fixture& fx = fixture();
  if (!fx.ok) return state.SkipWithError("missing course data");
  sb::BallDetector det(sb::BallDetectorConfig{}, fx.model);
  std::array<sb::Detection, 4> out;
  for (auto _ : state) benchmark::DoNotOptimize(det.detect(fx.view(), out));
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DetectLut)->Unit(benchmark::kMillisecond);

void BM_DetectDirectGmm(benchmark::State& state) {
  const Fixture& fx = fixture();
  if (!fx.ok) return state.SkipWithError("missing course data");
  sb::BallDetector det(sb::BallDetectorConfig{}, fx.model);
  std::array<sb::Detection, 4> out;
  for (auto _ : state) benchmark::DoNotOptimize(det.detect_direct(fx.view(), out));
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DetectDirectGmm)->Unit(benchmark::kMillisecond);

void BM_DetectRatio(benchmark::State& state) {
  const Fixture& fx = fixture();
  if (!fx.ok) return state.SkipWithError("missing course data");
  sb::BallDetector det(sb::BallDetectorConfig{}, fx.model);
  std::array<sb::Detection, 4> out;
  std::vector<std::uint8_t> mask(640 * 480);
  double lut = 0, direct = 0, p2 = 0;
  int fg_lut = 0, fg_direct = 0, fg_p2 = 0;
  constexpr int kLutFrames = 200, kDirectFrames = 5;
  for (auto _ : state) {
    auto t0 = tracker_bench::thread_cpu_seconds();
    for (int i = 0; i < kLutFrames; ++i) fg_lut = det.detect(fx.view(), out).foreground_pixels;
    auto t1 = tracker_bench::thread_cpu_seconds();
    for (int i = 0; i < kDirectFrames; ++i)
      fg_direct = det.detect_direct(fx.view(), out).foreground_pixels;
    auto t2 = tracker_bench::thread_cpu_seconds();
    fg_p2 = predict2_mask(fx, mask);
    auto t3 = tracker_bench::thread_cpu_seconds();
    lut += (t1 - t0) / kLutFrames;
    direct += (t2 - t1) / kDirectFrames;
    p2 += (t3 - t2);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["lut_fps"] = n / lut;
  state.counters["direct_fps"] = n / direct;
  state.counters["predict2_fps"] = n / p2;
  state.counters["speedup_vs_direct"] = direct / lut;
  state.counters["speedup_vs_predict2"] = p2 / lut;
  // foreground pixel counts of the three classifiers on the frame (LUT differs by quantisation)
  state.counters["fg_lut"] = fg_lut;
  state.counters["fg_direct"] = fg_direct;
  state.counters["fg_predict2"] = fg_p2;
}
BENCHMARK(BM_DetectRatio)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
