#pragma once
// Colour spaces a colour model may live in, and the conversion from 8-bit RGB. Conventions follow
// OpenCV's 8-bit ones (cv::cvtColor) but without rounding, so a model trained on converted
// pixels and the LUT built from bin centres use the same continuous function:
//   YCrCb: Y = 0.299 R + 0.587 G + 0.114 B, Cr = 0.713 (R - Y) + 128, Cb = 0.564 (B - Y) + 128
//   HSV:   V = max, S = 255 (max - min) / max (0 if max = 0), H in [0, 180) degrees / 2
// All outputs in [0, 255] (H in [0, 180)).
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string_view>

namespace sextant::ball_detector {

enum class ColorSpace { kRgb, kYCrCb, kHsv };

[[nodiscard]] constexpr std::string_view color_space_name(ColorSpace s) noexcept {
  return s == ColorSpace::kRgb ? "rgb" : s == ColorSpace::kYCrCb ? "ycrcb" : "hsv";
}

[[nodiscard]] inline std::optional<ColorSpace> parse_color_space(std::string_view name) noexcept {
  if (name == "rgb") return ColorSpace::kRgb;
  if (name == "ycrcb") return ColorSpace::kYCrCb;
  if (name == "hsv") return ColorSpace::kHsv;
  return std::nullopt;
}

// r, g, b in [0, 255] (continuous, so bin centres may be fractional).
[[nodiscard]] inline Eigen::Vector3d convert_rgb(ColorSpace s, double r, double g,
                                                 double b) noexcept {
  switch (s) {
    case ColorSpace::kRgb:
      return {r, g, b};
    case ColorSpace::kYCrCb: {
      const double y = 0.299 * r + 0.587 * g + 0.114 * b;
      return {y, 0.713 * (r - y) + 128.0, 0.564 * (b - y) + 128.0};
    }
    case ColorSpace::kHsv: {
      const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), d = mx - mn;
      const double sat = mx > 0.0 ? 255.0 * d / mx : 0.0;
      double h = 0.0;
      if (d > 0.0) {
        if (mx == r) {
          h = 60.0 * (g - b) / d;
        } else if (mx == g) {
          h = 120.0 + 60.0 * (b - r) / d;
        } else {
          h = 240.0 + 60.0 * (r - g) / d;
        }
        if (h < 0.0) h += 360.0;
      }
      return {0.5 * h, sat, mx};
    }
  }
  return {r, g, b};
}

}  // namespace sextant::ball_detector
