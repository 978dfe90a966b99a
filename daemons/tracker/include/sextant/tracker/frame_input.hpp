#pragma once
// Turns a sextant::image_t into an 8-bit 3-channel view for the ball detector, checking it first.
//   RGB8 / BGR8: used in place (no copy) after the checks width, height in [1, max],
//                row_stride >= 3 width, size == row_stride * height.
//   PNG:         decoded by PngDecoder into a buffer sized at construction; allocation-free
//                after the first image.
//   JPEG:        size read from the SOF marker and checked first, then cv::imdecode into a
//                reused cv::Mat. OpenCV creates a decoder object (and libjpeg state) per call, so
//                JPEG decoding allocates on every frame: the daemon's steady_state_allocations
//                counts it honestly.
//   MONO8 and anything else: rejected (kBadEncoding).
// For compressed encodings width/height in the message must match the file's (0 = unknown).
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <sextant/image_t.hpp>
#include <vector>

#include "sextant/ball_detector/ball_detector.hpp"
#include "sextant/tracker/png_decoder.hpp"

namespace sextant::tracker {

enum class FrameStatus { kOk, kBadEncoding, kBadSize, kTooLarge, kDecodeFailed };

[[nodiscard]] constexpr const char* frame_status_name(FrameStatus s) noexcept {
  switch (s) {
    case FrameStatus::kOk:
      return "ok";
    case FrameStatus::kBadEncoding:
      return "unsupported encoding (want RGB8, BGR8, PNG or JPEG)";
    case FrameStatus::kBadSize:
      return "inconsistent size (size != row_stride * height, or header mismatch)";
    case FrameStatus::kTooLarge:
      return "image larger than max_width x max_height";
    case FrameStatus::kDecodeFailed:
      return "compressed image failed to decode";
  }
  return "?";
}

// Width and height [px] from a JPEG's first SOFn marker; false if none is found in `size` bytes.
[[nodiscard]] bool jpeg_size(const std::uint8_t* data, std::size_t size, int& width,
                             int& height) noexcept;

class FrameInput {
 public:
  FrameInput(int max_width, int max_height);

  // On kOk `view` points into `msg` (raw) or into this object's buffers (valid until the next
  // call). Never throws.
  [[nodiscard]] FrameStatus convert(const sextant::image_t& msg,
                                    ball_detector::ImageView& view) noexcept;

  // Last decoder status for PNG (for error messages).
  [[nodiscard]] PngStatus last_png_status() const noexcept { return png_status_; }

 private:
  int max_width_;
  int max_height_;
  PngDecoder png_;
  std::vector<std::uint8_t> rgb_;
  cv::Mat jpeg_;
  PngStatus png_status_ = PngStatus::kOk;
};

}  // namespace sextant::tracker
