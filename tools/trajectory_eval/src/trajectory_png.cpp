#include "sextant/trajectory_eval/trajectory_png.hpp"

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sextant/map_io/png_render.hpp"

namespace sextant::trajectory_eval {

std::string write_trajectory_png(const std::string& path, const map_io::GridMap& map, const Trajectory& reference,
                                 const Trajectory& estimate, int max_side) {
  if (!map.validate().empty()) return path + ": map invalid: " + map.validate();
  const map_io::GrayImage g = map_io::render_map(map);
  cv::Mat gray(g.height, g.width, CV_8UC1, const_cast<std::uint8_t*>(g.pixels.data()));
  cv::Mat img;
  cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
  const double scale = std::min(1.0, static_cast<double>(max_side) / std::max(g.width, g.height));
  if (scale < 1.0) cv::resize(img, img, cv::Size(), scale, scale, cv::INTER_AREA);
  auto to_px = [&](const StampedPose& p) {
    const double c = (p.x - map.origin_x) / map.resolution, r = (p.y - map.origin_y) / map.resolution;
    return cv::Point(static_cast<int>(c * scale), static_cast<int>((g.height - r) * scale));
  };
  auto draw = [&](const Trajectory& t, const cv::Scalar& colour) {
    for (std::size_t k = 1; k < t.size(); ++k) cv::line(img, to_px(t[k - 1]), to_px(t[k]), colour, 1, cv::LINE_AA);
  };
  draw(reference, cv::Scalar(0, 170, 0));
  draw(estimate, cv::Scalar(0, 0, 230));
  try {
    if (!cv::imwrite(path, img)) return path + ": cannot write PNG";
  } catch (const cv::Exception& e) {
    return path + ": " + e.what();
  }
  return "";
}

}  // namespace sextant::trajectory_eval
