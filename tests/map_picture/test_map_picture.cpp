// Map pictures: the scale bar is the largest 1/2/5 x 10^k metres within a fifth of the width and
// is drawn that many pixels long; the legend and scale bar stay in their corners; the trajectory
// picture is cropped to the mapped area and both trajectories plus 1 m.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sextant/map_picture/map_picture.hpp"
#include "sextant/trajectory_eval/trajectory_png.hpp"

namespace mp = sextant::map_picture;

TEST(MapPicture, ScaleBarIsTheLargestRoundLengthWithinTheLimit) {
  EXPECT_DOUBLE_EQ(mp::scale_bar_metres(6.4), 5.0);
  EXPECT_DOUBLE_EQ(mp::scale_bar_metres(5.0), 5.0);
  EXPECT_DOUBLE_EQ(mp::scale_bar_metres(4.99), 2.0);
  EXPECT_DOUBLE_EQ(mp::scale_bar_metres(19.0), 10.0);
  EXPECT_DOUBLE_EQ(mp::scale_bar_metres(21.0), 20.0);
  EXPECT_DOUBLE_EQ(mp::scale_bar_metres(0.33), 0.2);
  EXPECT_DOUBLE_EQ(mp::scale_bar_metres(0.0), 0.0);
}

TEST(MapPicture, ScaleBarHasItsLengthInPixelsAndLegendSitsTopRight) {
  // 1000 px wide at 0.05 m/px: a fifth is 10 m -> a 10 m bar of 200 px.
  cv::Mat img(600, 1000, CV_8UC3, cv::Scalar(205, 205, 205));
  const mp::LegendEntry red{"estimate", cv::Scalar(0, 0, 230), true};
  mp::annotate(img, 0.05, std::span<const mp::LegendEntry>(&red, 1));
  // The bar: the longest run of black pixels on a row of the bottom-left quarter.
  int longest = 0;
  for (int r = img.rows / 2; r < img.rows; ++r) {
    int run = 0;
    for (int c = 0; c < img.cols / 2; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      run = (p[0] < 40 && p[1] < 40 && p[2] < 40) ? run + 1 : 0;
      longest = std::max(longest, run);
    }
  }
  EXPECT_NEAR(longest, 200, 1);
  // The legend's red sample is in the top-right quarter and nowhere else.
  cv::Mat red_mask;
  cv::inRange(img, cv::Scalar(0, 0, 200), cv::Scalar(60, 60, 255), red_mask);
  const cv::Rect bb = cv::boundingRect(red_mask);
  ASSERT_GT(bb.area(), 0);
  EXPECT_GT(bb.x, img.cols / 2);
  EXPECT_LT(bb.y + bb.height, img.rows / 2);
  // The middle of the picture is untouched.
  EXPECT_EQ(img.at<cv::Vec3b>(300, 500), cv::Vec3b(205, 205, 205));
}

TEST(MapPicture, TrajectoryPictureIsCroppedToTheMappedArea) {
  // A 2000 x 1800 canvas at 5 cm with a 10 m x 5 m mapped room far from the borders.
  sextant::map_io::GridMap map;
  map.resolution = 0.05;
  map.origin_x = -50.0;
  map.origin_y = -45.0;
  map.resize(2000, 1800);
  for (int r = 900; r < 1000; ++r) {
    for (int c = 1000; c < 1200; ++c)
      map.at(c, r) = (r == 900 || r == 999 || c == 1000 || c == 1199) ? 100 : 0;
  }
  sextant::trajectory_eval::Trajectory ref, est;
  for (int k = 0; k < 50; ++k) {
    ref.push_back({k * 100000, 1.0 + 0.15 * k, 2.0, 0.0});
    est.push_back({k * 100000, 1.0 + 0.15 * k, 2.1, 0.0});
  }
  const std::filesystem::path dir = SEXTANT_TEST_OUTPUT_DIR;
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "cropped.png").string();
  ASSERT_EQ(sextant::trajectory_eval::write_trajectory_png(png, map, ref, est), "");
  const cv::Mat img = cv::imread(png);
  // The room (10 m x 5 m) plus 1 m per side: 240 x 140 cells (the 0.1 % trim keeps the walls).
  EXPECT_NEAR(img.cols, 240, 4);
  EXPECT_NEAR(img.rows, 140, 4);
}
