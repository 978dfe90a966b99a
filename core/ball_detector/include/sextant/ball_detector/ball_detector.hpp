#pragma once
// Ball detector: per-pixel colour log-likelihood (LUT over the quantised RGB cube, or the GMM
// directly) >= threshold -> mask; opening then closing by squares (removes speckle, fills
// specular holes); 8-connected components; the largest blobs -> centroid, radius, score.
// Buffers (mask, scratch, flood-fill queue, LUT) are sized at construction for max_width x
// max_height; detect() never allocates and never throws: a bad image returns a status.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sextant/ball_detector/blob_extractor.hpp"
#include "sextant/ball_detector/color_lut.hpp"
#include "sextant/ball_detector/color_model.hpp"
#include "sextant/ball_detector/detection.hpp"

namespace sextant::ball_detector {

enum class PixelOrder { kRgb, kBgr };

// Non-owning view of an 8-bit 3-channel image.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;       // [px]
  int height = 0;      // [px]
  int row_stride = 0;  // [bytes] >= 3 * width
  PixelOrder order = PixelOrder::kRgb;
};

struct BallDetectorConfig {
  // Largest frame accepted [px]; 640x480 is the benchmark size (course frames are 160x120).
  int max_width = 640;
  int max_height = 480;
  // LUT bits per channel: 6 -> 64^3 bins of 4x4x4 colours, 1 MiB; the oracle test bounds the
  // quantisation effect against direct evaluation.
  int lut_bits = 6;
  // Opening radius [px]: 1 (3x3) removes isolated false pixels without eating a 3 px ball.
  int open_radius = 1;
  // Closing radius [px]: 1 (3x3) fills one-pixel holes left by specular highlights.
  int close_radius = 1;
  // Smallest blob kept [px]: the course balls cover > 100 px; 8 px rejects speckle that survived.
  int min_area = 8;
  // Detections kept per frame (largest first).
  int max_detections = 4;

  [[nodiscard]] std::string validate() const {
    if (max_width < 1 || max_height < 1) return "max_width and max_height must be >= 1";
    if (static_cast<long long>(max_width) * max_height > (1LL << 30))
      return "max_width * max_height too large";
    if (lut_bits < 1 || lut_bits > 8) return "lut_bits must be in [1, 8]";
    if (open_radius < 0 || open_radius > 16) return "open_radius must be in [0, 16]";
    if (close_radius < 0 || close_radius > 16) return "close_radius must be in [0, 16]";
    if (min_area < 1) return "min_area must be >= 1";
    if (max_detections < 1) return "max_detections must be >= 1";
    return "";
  }
};

enum class DetectStatus { kOk, kNullData, kEmptyImage, kTooLarge, kBadStride };

[[nodiscard]] constexpr const char* detect_status_name(DetectStatus s) noexcept {
  switch (s) {
    case DetectStatus::kOk:
      return "ok";
    case DetectStatus::kNullData:
      return "null image data";
    case DetectStatus::kEmptyImage:
      return "empty image";
    case DetectStatus::kTooLarge:
      return "image larger than max_width x max_height";
    case DetectStatus::kBadStride:
      return "row_stride < 3 * width";
  }
  return "?";
}

struct DetectResult {
  DetectStatus status = DetectStatus::kOk;
  int count = 0;              // detections written
  int blobs = 0;              // connected components after morphology (any size)
  int foreground_pixels = 0;  // pixels above threshold before morphology
};

class BallDetector {
 public:
  // cfg.validate() must be "" (misuse otherwise). The model is copied; the LUT is built here.
  BallDetector(const BallDetectorConfig& cfg, const ColorModel& model);

  // Fast path (LUT). Writes at most min(out.size(), max_detections) detections, largest first.
  [[nodiscard]] DetectResult detect(const ImageView& img, std::span<Detection> out) noexcept;
  // Same pipeline with the GMM evaluated per pixel (the reference the LUT is measured against).
  [[nodiscard]] DetectResult detect_direct(const ImageView& img, std::span<Detection> out) noexcept;

  // Mask of the last call after morphology: non-zero = foreground, row-major, width of that image.
  [[nodiscard]] const std::uint8_t* mask() const noexcept { return mask_.data(); }
  [[nodiscard]] const ColorLut& lut() const noexcept { return lut_; }
  [[nodiscard]] const ColorModel& model() const noexcept { return model_; }
  [[nodiscard]] const BallDetectorConfig& config() const noexcept { return cfg_; }

 private:
  [[nodiscard]] DetectStatus check(const ImageView& img) const noexcept;
  DetectResult finish(const ImageView& img, std::span<Detection> out, int fg, bool direct) noexcept;

  BallDetectorConfig cfg_;
  ColorModel model_;
  ColorLut lut_;
  float threshold_f_;
  std::vector<std::uint8_t> mask_;
  std::vector<std::uint8_t> scratch_;
  BlobExtractor blobs_;
};

}  // namespace sextant::ball_detector
