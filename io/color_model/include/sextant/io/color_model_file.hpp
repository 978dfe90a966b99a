#pragma once
// Text file format of a colour model (ball_detector::ColorModel), read by the tracker tools:
//
//   # comments and blank lines are ignored
//   sextant_color_model 1                 format name and version (first non-comment line)
//   color_space ycrcb                     rgb | ycrcb | hsv (ball_detector/color_space.hpp)
//   threshold 1.77                        pixel score threshold [nats]
//   ball_components 3                     K >= 1, followed by K component lines
//   component w m0 m1 m2 c00 c01 c02 c11 c12 c22     weight, mean, upper triangle of the covariance
//   background_components 0               0 (one-class) or K, followed by K component lines
//
// Weights of a mixture must sum to 1 (1e-6); every number finite; covariances positive definite.
// Errors name the file, the line and the field.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sextant/ball_detector/color_model.hpp"

namespace sextant::io {

// Returns "" on success, else "<path>:<line>: <what>". Only a regular file of at most 1 MiB is
// read: a FIFO, /dev/zero or another device is refused without reading ("<path>: not a regular
// file").
[[nodiscard]] std::string read_color_model(const std::string& path,
                                           ball_detector::ColorModel& model);
// Returns "" on success, else an error naming the path.
[[nodiscard]] std::string write_color_model(const std::string& path,
                                            const ball_detector::ColorModel& model);

// "r,g,b" CSV with a header line (course w1 ball_pixels_rgb.csv). Values 0..255.
[[nodiscard]] std::string read_pixel_csv(const std::string& path,
                                         Eigen::Matrix<double, 3, Eigen::Dynamic>& rgb);

}  // namespace sextant::io
