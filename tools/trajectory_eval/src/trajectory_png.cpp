#include "sextant/trajectory_eval/trajectory_png.hpp"

#include <algorithm>
#include <array>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "sextant/io/map_crop.hpp"
#include "sextant/map_picture/map_picture.hpp"

namespace sextant::trajectory_eval {

std::string write_trajectory_png(const std::string& path, const map_io::GridMap& full,
                                 const Trajectory& reference, const Trajectory& estimate,
                                 int max_side) {
  if (!full.validate().empty()) return path + ": map invalid: " + full.validate();
  // Cropped to the mapped area and both trajectories, plus 1 m (as sextant-map-render).
  std::vector<map_io::MapPoint> keep;
  keep.reserve(reference.size() + estimate.size());
  for (const Trajectory* t : {&reference, &estimate}) {
    for (const StampedPose& p : *t) keep.push_back({p.x, p.y});
  }
  const map_io::GridMap map = map_io::crop_map(full, map_io::known_cells_box(full, keep, 1.0));
  cv::Mat img = map_picture::map_bgr(map);
  const double scale =
      std::min(1.0, static_cast<double>(max_side) / std::max(map.width, map.height));
  if (scale < 1.0) cv::resize(img, img, cv::Size(), scale, scale, cv::INTER_AREA);
  auto to_px = [&](const StampedPose& p) {
    const double c = (p.x - map.origin_x) / map.resolution,
                 r = (p.y - map.origin_y) / map.resolution;
    return cv::Point(static_cast<int>(c * scale), static_cast<int>((map.height - r) * scale));
  };
  const cv::Scalar green(0, 170, 0), red(0, 0, 230);
  auto draw = [&](const Trajectory& t, const cv::Scalar& colour) {
    for (std::size_t k = 1; k < t.size(); ++k)
      cv::line(img, to_px(t[k - 1]), to_px(t[k]), colour, 1, cv::LINE_AA);
  };
  draw(reference, green);
  draw(estimate, red);
  std::vector<map_picture::LegendEntry> legend;
  if (!reference.empty()) legend.push_back({"reference", green, true});
  if (!estimate.empty()) legend.push_back({"estimate", red, true});
  for (const map_picture::LegendEntry& e : map_picture::map_cell_legend()) legend.push_back(e);
  map_picture::annotate(img, map.resolution / scale, legend);
  return map_picture::write_png(path, img);
}

}  // namespace sextant::trajectory_eval
