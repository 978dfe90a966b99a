#pragma once
// Annotations that make a map picture readable on its own: a scale bar in metres and a legend
// of what each colour means. Drawn in place on a BGR image (OpenCV), in the image's corners.
#include <filesystem>
#include <opencv2/core.hpp>
#include <span>
#include <string>

#include "sextant/io/grid_map.hpp"

namespace sextant::map_picture {

struct LegendEntry {
  std::string label;
  cv::Scalar colour;  // BGR
  bool line = false;  // drawn as a line sample (a trajectory) instead of a filled swatch (a cell)
};

// Legend entries of a map rendered by map_io::render_map: occupied black, free white, unknown grey.
[[nodiscard]] std::span<const LegendEntry> map_cell_legend();

// The length of the scale bar: 1, 2 or 5 x 10^k metres, the largest at most `max_metres`.
[[nodiscard]] double scale_bar_metres(double max_metres);

// Draws the scale bar (bottom left, about a fifth of the width, labelled "10 m") for
// `metres_per_pixel`, and the legend box (top right) with `entries`. Text is scaled to the
// image; images narrower than 120 px get the scale bar only.
void annotate(cv::Mat& bgr, double metres_per_pixel, std::span<const LegendEntry> entries);

// The legend box alone (top right), for pictures without a metric scale (camera frames).
void draw_legend(cv::Mat& bgr, std::span<const LegendEntry> entries);

// map_io::render_map as a BGR image, each cell `scale` x `scale` pixels (row 0 = highest y).
[[nodiscard]] cv::Mat map_bgr(const map_io::GridMap& map, int scale = 1);

// Encodes `bgr` as PNG and writes it atomically; "" or the error naming the path.
[[nodiscard]] std::string write_png(const std::filesystem::path& path, const cv::Mat& bgr);

// The picture of a map alone: cropped to its known cells + `margin` metres (map_io's
// known_cells_box; margin < 0: the whole canvas), with the cell legend and a scale bar.
[[nodiscard]] std::string write_map_picture(const std::filesystem::path& path,
                                            const map_io::GridMap& map, double margin = 1.0);

}  // namespace sextant::map_picture
