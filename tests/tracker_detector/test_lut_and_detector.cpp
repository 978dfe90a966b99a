// LUT vs direct GMM evaluation (bin-level oracle), detection on synthetic frames with known
// disks, malformed images, zero allocations.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/ball_detector/color_training.hpp"

namespace sb = sextant::ball_detector;

namespace {

// A 2-component model of orange-ish colours, trained on seeded samples.
sb::ColorModel orange_model(sb::ColorSpace space) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd;
  Eigen::Matrix<double, 3, Eigen::Dynamic> px(3, 2000);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d base =
        i % 2 ? Eigen::Vector3d(230, 120, 40) : Eigen::Vector3d(200, 90, 30);
    px.col(i) = (base + Eigen::Vector3d(8 * nd(rng), 8 * nd(rng), 6 * nd(rng)))
                    .cwiseMax(0)
                    .cwiseMin(255)
                    .array()
                    .round();
  }
  sextant::gmm::EmConfig em;
  em.max_samples = 2000;
  em.components = 2;
  const auto t = sb::train_color_model(px, space, em, 0.99);
  EXPECT_TRUE(t.fit.ok());
  return t.model;
}

TEST(TrackerLut, EveryBinEqualsDirectGmmAtTheBinCentre) {
  for (auto space : {sb::ColorSpace::kRgb, sb::ColorSpace::kYCrCb, sb::ColorSpace::kHsv}) {
    const sb::ColorModel model = orange_model(space);
    for (int bits : {4, 6}) {
      const sb::ColorLut lut(model, bits);
      const int n = 1 << bits;
      int mismatches = 0;
      for (int r = 0; r < n; ++r)
        for (int g = 0; g < n; ++g)
          for (int b = 0; b < n; ++b) {
            const double c = model.log_likelihood_rgb(sb::ColorLut::bin_centre(r, bits),
                                                      sb::ColorLut::bin_centre(g, bits),
                                                      sb::ColorLut::bin_centre(b, bits));
            mismatches += lut.at_bin(r, g, b) != static_cast<float>(c);
          }
      EXPECT_EQ(mismatches, 0) << sb::color_space_name(space) << " bits " << bits;
      // a pixel value maps to its bin
      EXPECT_EQ(lut.log_likelihood(230, 120, 40),
                lut.at_bin(230 >> (8 - bits), 120 >> (8 - bits), 40 >> (8 - bits)));
    }
  }
}

struct Frame {
  int w, h;
  std::vector<std::uint8_t> rgb;
  sb::ImageView view() const { return {rgb.data(), w, h, 3 * w, sb::PixelOrder::kRgb}; }
};

// Green noisy background with filled disks of ball colour.
Frame synthetic_frame(int w, int h, const std::vector<Eigen::Vector3d>& disks, std::uint64_t seed) {
  Frame f{w, h, std::vector<std::uint8_t>(3 * w * h)};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Eigen::Vector3d c(40, 140, 50);
      for (const auto& d : disks)
        if (std::pow(x + 0.5 - d(0), 2) + std::pow(y + 0.5 - d(1), 2) <= d(2) * d(2))
          c = Eigen::Vector3d(215, 105, 35);
      for (int k = 0; k < 3; ++k)
        f.rgb[3 * (y * w + x) + k] =
            static_cast<std::uint8_t>(std::clamp(c(k) + 4 * nd(rng), 0.0, 255.0));
    }
  return f;
}

TEST(TrackerDetector, FindsKnownDisksLargestFirst) {
  const sb::ColorModel model = orange_model(sb::ColorSpace::kRgb);
  sb::BallDetectorConfig cfg;
  sb::BallDetector det(cfg, model);
  const std::vector<Eigen::Vector3d> disks{
      {100.3, 60.7, 6.0}, {300.0, 200.0, 15.0}, {500.5, 400.2, 10.0}};
  const Frame f = synthetic_frame(640, 480, disks, 1);
  std::array<sb::Detection, 4> out;
  const auto r = det.detect(f.view(), out);
  ASSERT_EQ(r.status, sb::DetectStatus::kOk);
  ASSERT_EQ(r.count, 3);
  const int order[3] = {1, 2, 0};
  for (int i = 0; i < 3; ++i) {
    const auto& d = disks[order[i]];
    EXPECT_NEAR(out[i].u, d(0), 0.15) << i;
    EXPECT_NEAR(out[i].v, d(1), 0.15) << i;
    EXPECT_NEAR(out[i].radius, d(2), 0.3) << i;
    EXPECT_GT(out[i].score, model.threshold);
  }
  // bounded output: only the largest when one slot is given
  std::array<sb::Detection, 1> one;
  ASSERT_EQ(det.detect(f.view(), one).count, 1);
  EXPECT_NEAR(one[0].u, 300.0, 0.15);
  // the direct path finds the same blobs
  std::array<sb::Detection, 4> direct;
  ASSERT_EQ(det.detect_direct(f.view(), direct).count, 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(direct[i].u, out[i].u, 0.05);
    EXPECT_NEAR(direct[i].v, out[i].v, 0.05);
  }
}

TEST(TrackerDetector, BgrOrderAndStrideAreHonoured) {
  const sb::ColorModel model = orange_model(sb::ColorSpace::kRgb);
  sb::BallDetector det(sb::BallDetectorConfig{}, model);
  const Frame f = synthetic_frame(200, 100, {{50, 50, 8}}, 2);
  const int stride = 3 * 200 + 16;
  std::vector<std::uint8_t> bgr(static_cast<std::size_t>(stride) * 100, 0);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 200; ++x)
      for (int k = 0; k < 3; ++k) bgr[y * stride + 3 * x + k] = f.rgb[3 * (y * 200 + x) + 2 - k];
  std::array<sb::Detection, 2> out;
  const auto r = det.detect({bgr.data(), 200, 100, stride, sb::PixelOrder::kBgr}, out);
  ASSERT_EQ(r.count, 1);
  EXPECT_NEAR(out[0].u, 50, 0.15);
  // the same bytes read as RGB are blue-ish: no ball
  EXPECT_EQ(det.detect({bgr.data(), 200, 100, stride, sb::PixelOrder::kRgb}, out).count, 0);
}

TEST(TrackerDetector, MalformedImagesAreRejectedWithAStatus) {
  sb::BallDetectorConfig cfg;
  cfg.max_width = 160;
  cfg.max_height = 120;
  sb::BallDetector det(cfg, orange_model(sb::ColorSpace::kRgb));
  std::vector<std::uint8_t> buf(3 * 200 * 200, 0);
  std::array<sb::Detection, 2> out;
  EXPECT_EQ(det.detect({nullptr, 10, 10, 30}, out).status, sb::DetectStatus::kNullData);
  EXPECT_EQ(det.detect({buf.data(), 0, 10, 30}, out).status, sb::DetectStatus::kEmptyImage);
  EXPECT_EQ(det.detect({buf.data(), 200, 100, 600}, out).status, sb::DetectStatus::kTooLarge);
  EXPECT_EQ(det.detect({buf.data(), 100, 100, 299}, out).status, sb::DetectStatus::kBadStride);
  EXPECT_EQ(det.detect({buf.data(), 100, 100, 300}, out).status, sb::DetectStatus::kOk);
  EXPECT_STREQ(sb::detect_status_name(sb::DetectStatus::kBadStride), "row_stride < 3 * width");
  EXPECT_NE(cfg.validate(), "x");
  cfg.lut_bits = 9;
  EXPECT_NE(cfg.validate().find("lut_bits"), std::string::npos);
}

TEST(TrackerDetector, DetectAllocatesNothing) {
  sb::BallDetector det(sb::BallDetectorConfig{}, orange_model(sb::ColorSpace::kHsv));
  const Frame f = synthetic_frame(640, 480, {{100, 100, 10}, {400, 300, 20}}, 3);
  std::array<sb::Detection, 4> out;
  sextant::AllocationScope scope;
  int found = 0;
  for (int i = 0; i < 5; ++i) found += det.detect(f.view(), out).count;
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(found, 10);
}

}  // namespace
