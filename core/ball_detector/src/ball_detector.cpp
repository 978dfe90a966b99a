#include "sextant/ball_detector/ball_detector.hpp"

#include <algorithm>

#include "sextant/ball_detector/binary_morphology.hpp"

namespace sextant::ball_detector {

BallDetector::BallDetector(const BallDetectorConfig& cfg, const ColorModel& model)
    : cfg_(cfg),
      model_(model),
      lut_(model, cfg.lut_bits),
      threshold_f_(static_cast<float>(model.threshold)),
      mask_(static_cast<std::size_t>(cfg.max_width) * cfg.max_height),
      scratch_(mask_.size()),
      blobs_(mask_.size()) {}

DetectStatus BallDetector::check(const ImageView& img) const noexcept {
  if (img.data == nullptr) return DetectStatus::kNullData;
  if (img.width <= 0 || img.height <= 0) return DetectStatus::kEmptyImage;
  if (img.width > cfg_.max_width || img.height > cfg_.max_height) return DetectStatus::kTooLarge;
  if (img.row_stride < 3 * img.width) return DetectStatus::kBadStride;
  return DetectStatus::kOk;
}

namespace {
// Byte offsets of R and B inside a pixel.
inline int red_offset(PixelOrder o) noexcept { return o == PixelOrder::kRgb ? 0 : 2; }
}  // namespace

DetectResult BallDetector::detect(const ImageView& img, std::span<Detection> out) noexcept {
  DetectResult res;
  res.status = check(img);
  if (res.status != DetectStatus::kOk) return res;
  const int ro = red_offset(img.order), bo = 2 - ro;
  const float* table = lut_.data();
  const int bits = lut_.bits(), shift = 8 - bits;
  int fg = 0;
  for (int y = 0; y < img.height; ++y) {
    const std::uint8_t* px = img.data + static_cast<std::ptrdiff_t>(y) * img.row_stride;
    std::uint8_t* m = mask_.data() + static_cast<std::ptrdiff_t>(y) * img.width;
    for (int x = 0; x < img.width; ++x, px += 3) {
      const std::size_t idx = (static_cast<std::size_t>(px[ro] >> shift) << (2 * bits)) |
                              (static_cast<std::size_t>(px[1] >> shift) << bits) |
                              static_cast<std::size_t>(px[bo] >> shift);
      const std::uint8_t on = table[idx] >= threshold_f_ ? 1 : 0;
      m[x] = on;
      fg += on;
    }
  }
  return finish(img, out, fg, false);
}

DetectResult BallDetector::detect_direct(const ImageView& img, std::span<Detection> out) noexcept {
  DetectResult res;
  res.status = check(img);
  if (res.status != DetectStatus::kOk) return res;
  const int ro = red_offset(img.order), bo = 2 - ro;
  int fg = 0;
  for (int y = 0; y < img.height; ++y) {
    const std::uint8_t* px = img.data + static_cast<std::ptrdiff_t>(y) * img.row_stride;
    std::uint8_t* m = mask_.data() + static_cast<std::ptrdiff_t>(y) * img.width;
    for (int x = 0; x < img.width; ++x, px += 3) {
      const std::uint8_t on =
          model_.log_likelihood_rgb(px[ro], px[1], px[bo]) >= model_.threshold ? 1 : 0;
      m[x] = on;
      fg += on;
    }
  }
  return finish(img, out, fg, true);
}

DetectResult BallDetector::finish(const ImageView& img, std::span<Detection> out, int fg,
                                  bool direct) noexcept {
  DetectResult res;
  res.foreground_pixels = fg;
  const int w = img.width, h = img.height;
  erode_square(mask_.data(), scratch_.data(), w, h, cfg_.open_radius);
  dilate_square(mask_.data(), scratch_.data(), w, h, cfg_.open_radius);
  dilate_square(mask_.data(), scratch_.data(), w, h, cfg_.close_radius);
  erode_square(mask_.data(), scratch_.data(), w, h, cfg_.close_radius);
  const std::size_t n_out = std::min(out.size(), static_cast<std::size_t>(cfg_.max_detections));
  const int ro = red_offset(img.order), bo = 2 - ro;
  auto score = [&](int x, int y) -> double {
    const std::uint8_t* px = img.data + static_cast<std::ptrdiff_t>(y) * img.row_stride + 3 * x;
    return direct ? model_.log_likelihood_rgb(px[ro], px[1], px[bo])
                  : lut_.log_likelihood(px[ro], px[1], px[bo]);
  };
  res.count = blobs_.extract(mask_.data(), w, h, cfg_.min_area, out.first(n_out), score);
  res.blobs = blobs_.blobs_seen();
  return res;
}

}  // namespace sextant::ball_detector
