// Real frames: a two-class model trained from the course's 4,868 labelled ball pixels (w1) against
// the frames' own pixels (background samples, every 3rd pixel; the same recipe as
// `sextant-train-color --pixels ... --background-frames ...`) must find exactly one ball of at
// least 100 px in each of the 19 w1/train frames, a compact blob whose centroid lies on the ball
// mask; the 6-bit LUT and direct evaluation agree on every frame. (Frames 006 and 010 also show a
// second ball cut by the bottom edge, 41-51 px: min_area 100 leaves those out.)
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/ball_detector/color_training.hpp"

namespace sb = sextant::ball_detector;

namespace {

const std::string kData = SEXTANT_SHARED_DATA_DIR;

Eigen::Matrix<double, 3, Eigen::Dynamic> load_pixels(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::vector<double> v;
  int r, g, b;
  char c;
  while (f >> r >> c >> g >> c >> b) v.insert(v.end(), {double(r), double(g), double(b)});
  return Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>>(
      v.data(), 3, static_cast<Eigen::Index>(v.size() / 3));
}

TEST(TrackerCourseW1, ExactlyOneBallPerFrameCentroidOnTheBall) {
  const std::string csv = kData + "/course/w1/ball_pixels_rgb.csv";
  if (!std::filesystem::exists(csv)) GTEST_SKIP() << "missing " << csv;
  const auto px = load_pixels(csv);
  ASSERT_EQ(px.cols(), 4868);
  std::vector<double> bg;
  for (int i = 1; i <= 19; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/course/w1/train/%03d.png", i);
    const cv::Mat im = cv::imread(kData + name, cv::IMREAD_COLOR);
    ASSERT_FALSE(im.empty()) << name;
    for (int y = 0; y < im.rows; y += 3)
      for (int x = 0; x < im.cols; x += 3) {
        const auto p = im.at<cv::Vec3b>(y, x);
        bg.insert(bg.end(), {double(p[2]), double(p[1]), double(p[0])});
      }
  }
  const Eigen::Matrix<double, 3, Eigen::Dynamic> bgm =
      Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>>(
          bg.data(), 3, static_cast<Eigen::Index>(bg.size() / 3));
  sextant::gmm::EmConfig em;
  em.max_samples = std::max<std::size_t>(px.cols(), bgm.cols());
  em.components = 3;
  const auto t = sb::train_two_class_model(px, bgm, sb::ColorSpace::kRgb, em, 3, 0.95);
  ASSERT_TRUE(t.fit.ok());
  ASSERT_TRUE(t.background_fit.ok());
  sb::BallDetectorConfig cfg;
  cfg.max_width = 160;
  cfg.max_height = 120;
  cfg.min_area = 100;
  sb::BallDetector det(cfg, t.model);
  int frames = 0;
  for (int i = 1; i <= 19; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/course/w1/train/%03d.png", i);
    const cv::Mat bgr = cv::imread(kData + name, cv::IMREAD_COLOR);
    ASSERT_FALSE(bgr.empty()) << name;
    const sb::ImageView view{bgr.data, bgr.cols, bgr.rows, static_cast<int>(bgr.step[0]),
                             sb::PixelOrder::kBgr};
    std::array<sb::Detection, 4> out;
    const auto r = det.detect(view, out);
    ASSERT_EQ(r.status, sb::DetectStatus::kOk);
    EXPECT_EQ(r.count, 1) << name << " blobs " << r.blobs;
    if (r.count < 1) continue;
    const auto& d = out[0];
    const int cu = static_cast<int>(d.u), cv_ = static_cast<int>(d.v);
    EXPECT_NE(det.mask()[cv_ * bgr.cols + cu], 0) << name << " centroid off the mask";
    const double box = (d.max_x - d.min_x + 1.0) * (d.max_y - d.min_y + 1.0);
    EXPECT_GT(d.area / box, 0.6) << name << " not a compact blob (disk: pi/4)";
    EXPECT_GT(d.area, 100) << name;
    std::array<sb::Detection, 4> direct;
    ASSERT_GE(det.detect_direct(view, direct).count, 1);
    EXPECT_NEAR(direct[0].u, d.u, 0.5) << name;
    EXPECT_NEAR(direct[0].v, d.v, 0.5) << name;
    ++frames;
  }
  EXPECT_EQ(frames, 19);
}

}  // namespace
