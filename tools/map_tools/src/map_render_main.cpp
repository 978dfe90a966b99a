// sextant-map-render: renders a ROS map_server map (YAML + image) to PNG, optionally with a TUM
// trajectory drawn on it (red polyline, green start, blue end).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sextant/io/atomic_file.hpp>
#include <sextant/io/map_crop.hpp>
#include <sextant/io/ros_map.hpp>
#include <sextant/map_picture/map_picture.hpp>
#include <string>
#include <vector>

#include "sextant/io/params.hpp"
#include "sextant/map_tools/tum_trajectory.hpp"

namespace {

struct Options {
  std::string map, out, trajectory;
  int scale = 1;
  double margin = 1.0;  // [m]
  bool full = false;
  bool no_annotations = false;
};

const char* kAbout =
    "Renders a ROS map_server map (YAML + image) to a PNG, north up (+y is up), optionally with a\n"
    "TUM trajectory ('t x y z qx qy qz qw' in the map frame) drawn on it: red polyline, green\n"
    "start, blue end. The picture is cropped to the known cells (less the outermost 0.1 % per\n"
    "side) and the trajectory, plus --margin; a legend sits top right and a scale bar in metres\n"
    "bottom left. Prints the picture's size, the map cells shown and how many poses fell outside.\n"
    "Exit status: 0 ok, 1 bad input or output, 2 usage error.";

}  // namespace

int main(int argc, char** argv) {
  Options o;
  sextant::io::ParamTable p;
  p.add("map", "ROS map_server map YAML (required)", &o.map);
  p.add("out", "output picture, PNG (required)", &o.out);
  p.add("trajectory", "TUM trajectory to draw; empty: none", &o.trajectory);
  p.add("scale", "integer upscaling", &o.scale, 1, 16);
  p.add("margin", "crop margin around the known cells and the trajectory [m]", &o.margin, 0.0, 1e4);
  p.add("full", "the whole map canvas, no crop (--margin is unused)", &o.full);
  p.add("no_annotations", "no legend and no scale bar", &o.no_annotations);
  sextant::io::parse_command_line_or_exit(p, argc, argv, "sextant-map-render", kAbout);
  if (o.map.empty() || o.out.empty()) {
    std::fprintf(stderr,
                 "sextant-map-render: command line: --map and --out are required (see --help)\n");
    return 2;
  }
  const std::string& map_path = o.map;
  const std::string& out_path = o.out;
  const std::string& traj_path = o.trajectory;
  const int scale = o.scale;
  const double margin = o.full ? -1.0 : o.margin;  // < 0 = no crop
  const bool annotations = !o.no_annotations;
  sextant::map_io::GridMap map;
  if (const std::string e = sextant::map_io::read_ros_map(map_path, map); !e.empty()) {
    std::fprintf(stderr, "error: %s\n", e.c_str());
    return 1;
  }
  std::vector<sextant::map_tools::TumPose> traj;
  if (!traj_path.empty()) {
    if (const std::string e = sextant::map_tools::read_tum(traj_path, traj); !e.empty()) {
      std::fprintf(stderr, "error: %s\n", e.c_str());
      return 1;
    }
  }
  // Crop box in cells: the known cells and the trajectory, plus the margin.
  sextant::map_io::CellBox box{0, 0, map.width - 1, map.height - 1};
  if (margin >= 0.0)
    box = sextant::map_io::known_cells_box(map, sextant::map_tools::planar_positions(traj), margin);
  const int c0 = box.c0, c1 = box.c1, r0 = box.r0, r1 = box.r1;  // columns, rows (row 0 = lowest y)
  cv::Mat img = sextant::map_picture::map_bgr(sextant::map_io::crop_map(map, box), scale);
  // World -> pixel: column from x, row from the top of the crop (image row 0 = highest y).
  auto to_px = [&](double x, double y) {
    const double c = ((x - map.origin_x) / map.resolution - c0) * scale;
    const double r = (r1 + 1 - (y - map.origin_y) / map.resolution) * scale;
    return cv::Point(static_cast<int>(std::lround(c)), static_cast<int>(std::lround(r)));
  };
  std::size_t outside = 0;
  if (!traj.empty()) {
    std::vector<cv::Point> pts;
    for (const auto& p : traj) {
      pts.push_back(to_px(p.x, p.y));
      if (pts.back().x < 0 || pts.back().y < 0 || pts.back().x >= img.cols ||
          pts.back().y >= img.rows)
        ++outside;
    }
    cv::polylines(img, pts, false, cv::Scalar(0, 0, 255), std::max(1, scale), cv::LINE_AA);
    cv::circle(img, pts.front(), 3 * std::max(1, scale), cv::Scalar(0, 160, 0), cv::FILLED);
    cv::circle(img, pts.back(), 3 * std::max(1, scale), cv::Scalar(255, 0, 0), cv::FILLED);
  }
  std::vector<sextant::map_picture::LegendEntry> legend;
  if (!traj.empty()) {
    legend.push_back({"trajectory", cv::Scalar(0, 0, 255), true});
    legend.push_back({"start", cv::Scalar(0, 160, 0)});
    legend.push_back({"end", cv::Scalar(255, 0, 0)});
  }
  for (const auto& e : sextant::map_picture::map_cell_legend()) legend.push_back(e);
  if (annotations) sextant::map_picture::annotate(img, map.resolution / scale, legend);
  if (const std::string e = sextant::map_picture::write_png(out_path, img); !e.empty()) {
    std::fprintf(stderr, "error: %s\n", e.c_str());
    return 1;
  }
  std::printf(
      "%s: %d x %d px (map cells %d..%d x %d..%d of %d x %d), %zu trajectory poses (%zu outside "
      "the map)\n",
      out_path.c_str(), img.cols, img.rows, c0, c1, r0, r1, map.width, map.height, traj.size(),
      outside);
  return 0;
}
