#pragma once
// One blob found by the detector, in pixel coordinates: u = column (right), v = row (down),
// origin at the top-left corner of the top-left pixel (pixel (i, j) has its centre at
// (i + 0.5, j + 0.5)), as in sextant::image_t.
namespace sextant::ball_detector {

struct Detection {
  double u = 0.0;       // [px] centroid column
  double v = 0.0;       // [px] centroid row
  double radius = 0.0;  // [px] equivalent-circle radius sqrt(area / pi)
  double area = 0.0;    // [px^2] pixel count after morphology
  double score = 0.0;   // mean per-pixel log-likelihood of the blob under the colour model [nats]
  int min_x = 0, min_y = 0, max_x = 0, max_y = 0;  // [px] inclusive bounding box
};

}  // namespace sextant::ball_detector
