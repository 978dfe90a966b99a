#pragma once
// Binary erosion/dilation of a 0/1 byte mask by a (2r+1)x(2r+1) square, separable (a row pass
// then a column pass: min/max over a square equals min/max of the row mins/maxes). Window parts
// outside the image are ignored (as OpenCV's default border for erode/dilate). In-place safe:
// `scratch` must hold width*height bytes; no allocation.
#include <cstdint>

namespace sextant::ball_detector {

void erode_square(std::uint8_t* mask, std::uint8_t* scratch, int width, int height,
                  int radius) noexcept;
void dilate_square(std::uint8_t* mask, std::uint8_t* scratch, int width, int height,
                   int radius) noexcept;

}  // namespace sextant::ball_detector
