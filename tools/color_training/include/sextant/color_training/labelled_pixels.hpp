#pragma once
// Gathering labelled RGB pixels for colour training from images: a regions file (circles or
// rectangles per image), mask images, or whole frames (background samples).
//
// Regions file: CSV, one shape per line, '#' comments; image paths relative to `image_root`
// (the data folder, sextant-train-color --data-dir), or to the regions file's directory when
// `image_root` is "", unless absolute. Pixel coordinates as in image_t (pixel (i, j) has centre
// (i+.5, j+.5)):
//   image,circle,cx,cy,r        [px]
//   image,rect,x0,y0,width,height   [px]
// Positives: pixels whose centre lies inside a shape. Negatives: pixels farther than `margin` px
// outside every shape of that image (label edges are imprecise), every `stride`-th one.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace sextant::color_training {

using Pixels = Eigen::Matrix<double, 3, Eigen::Dynamic>;

struct RegionLabel {
  std::string image;  // resolved path
  bool circle = true;
  double a = 0, b = 0, c = 0, d = 0;  // circle: cx, cy, r; rect: x0, y0, width, height
};

[[nodiscard]] std::string read_regions(const std::string& path, std::vector<RegionLabel>& out,
                                       const std::string& image_root = "");

// Appends to pos/neg (as std::vector of r,g,b triples). Errors name the image.
[[nodiscard]] std::string collect_region_pixels(const std::vector<RegionLabel>& labels,
                                                double margin, int stride, std::vector<double>& pos,
                                                std::vector<double>& neg);
// mask: non-zero = ball. Same size as the image.
[[nodiscard]] std::string collect_mask_pixels(const std::string& image, const std::string& mask,
                                              int stride, std::vector<double>& pos,
                                              std::vector<double>& neg);
// Every stride-th pixel (in x and y) of each image.
[[nodiscard]] std::string collect_frame_pixels(const std::vector<std::string>& images, int stride,
                                               std::vector<double>& out);

// r,g,b triples -> 3 x N.
[[nodiscard]] Pixels to_matrix(const std::vector<double>& v);

}  // namespace sextant::color_training
