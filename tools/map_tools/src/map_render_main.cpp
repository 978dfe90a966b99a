// sextant-map-render: renders a ROS map_server map (YAML + image) to PNG, optionally with a TUM
// trajectory drawn on it (red polyline, green start, blue end).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sextant/io/atomic_file.hpp>
#include <sextant/io/map_crop.hpp>
#include <sextant/io/ros_map.hpp>
#include <sextant/map_picture/map_picture.hpp>
#include <string>
#include <vector>

#include "sextant/map_tools/tum_trajectory.hpp"

namespace {
void usage(std::FILE* f) {
  std::fprintf(
      f,
      "Usage: sextant-map-render --map MAP.yaml --out OUT.png [--trajectory TRAJ.tum] [--scale N]\n"
      "                          [--margin M | --full] [--no-annotations]\n"
      "  --map FILE.yaml     ROS map_server map\n"
      "  --out FILE.png      output picture (north up: +y is up)\n"
      "  --trajectory FILE   TUM trajectory 't x y z qx qy qz qw' in the map frame\n"
      "  --scale N           integer upscaling (default 1)\n"
      "  --margin M          crop to the known cells (less the outermost 0.1 %% per side) and the\n"
      "                      trajectory, plus M metres (default 1)\n"
      "  --full              the whole map canvas, no crop\n"
      "  --no-annotations    no legend (top right) and no scale bar in metres (bottom left)\n"
      "  --help\n");
}
}  // namespace

int main(int argc, char** argv) {
  std::string map_path, out_path, traj_path;
  int scale = 1;
  double margin = 1.0;  // [m]; < 0 = no crop
  bool annotations = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "error: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--map")
      map_path = value();
    else if (a == "--out")
      out_path = value();
    else if (a == "--trajectory")
      traj_path = value();
    else if (a == "--full")
      margin = -1.0;
    else if (a == "--no-annotations")
      annotations = false;
    else if (a == "--margin") {
      const std::string v = value();
      char* end = nullptr;
      margin = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(margin >= 0.0 && margin <= 1e4)) {
        std::fprintf(stderr, "error: --margin: want metres in [0, 1e4], got '%s'\n", v.c_str());
        return 2;
      }
    } else if (a == "--scale") {
      const std::string v = value();
      char* end = nullptr;
      scale = static_cast<int>(std::strtol(v.c_str(), &end, 10));
      if (end == v.c_str() || *end != '\0' || scale < 1 || scale > 16) {
        std::fprintf(stderr, "error: --scale: want 1..16, got '%s'\n", v.c_str());
        return 2;
      }
    } else {
      std::fprintf(stderr, "error: unknown option '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  if (map_path.empty() || out_path.empty()) {
    std::fprintf(stderr, "error: --map and --out are required (see --help)\n");
    return 2;
  }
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
