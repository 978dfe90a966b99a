#include "sextant/tracker/frame_input.hpp"

#include <opencv2/imgcodecs.hpp>

namespace sextant::tracker {

bool jpeg_size(const std::uint8_t* d, std::size_t size, int& width, int& height) noexcept {
  // Marker segments (ITU-T T.81 annex B): FF xx, then a 2-byte big-endian length for all but
  // SOI/EOI/RSTn/TEM. SOF0..SOF15 except DHT (C4), JPG (C8), DAC (CC) carry P, Y, X.
  if (size < 4 || d[0] != 0xFF || d[1] != 0xD8) return false;
  std::size_t pos = 2;
  while (pos + 4 <= size) {
    if (d[pos] != 0xFF) return false;
    const std::uint8_t m = d[pos + 1];
    if (m == 0xFF) {
      ++pos;
      continue;
    }  // fill byte
    if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) {
      pos += 2;
      continue;
    }
    if (m == 0xD9 || m == 0xDA) return false;  // end of image / start of scan before any SOF
    const std::size_t len = (std::size_t{d[pos + 2]} << 8) | d[pos + 3];
    if (len < 2 || pos + 2 + len > size) return false;
    if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
      if (len < 7) return false;
      height = (d[pos + 5] << 8) | d[pos + 6];
      width = (d[pos + 7] << 8) | d[pos + 8];
      return width > 0 && height > 0;
    }
    pos += 2 + len;
  }
  return false;
}

FrameInput::FrameInput(int max_width, int max_height)
    : max_width_(max_width),
      max_height_(max_height),
      png_(max_width, max_height),
      rgb_(3 * static_cast<std::size_t>(max_width) * static_cast<std::size_t>(max_height)),
      jpeg_(max_height, max_width, CV_8UC3) {}

FrameStatus FrameInput::convert(const sextant::image_t& msg,
                                ball_detector::ImageView& view) noexcept {
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(msg.data.data());
  const std::size_t n = msg.data.size();
  switch (msg.encoding) {
    case sextant::image_t::ENCODING_RGB8:
    case sextant::image_t::ENCODING_BGR8: {
      if (msg.width <= 0 || msg.height <= 0) return FrameStatus::kBadSize;
      if (msg.width > max_width_ || msg.height > max_height_) return FrameStatus::kTooLarge;
      if (msg.row_stride < 3 * msg.width) return FrameStatus::kBadSize;
      if (static_cast<long long>(msg.size) != static_cast<long long>(msg.row_stride) * msg.height)
        return FrameStatus::kBadSize;
      view = {bytes, msg.width, msg.height, msg.row_stride,
              msg.encoding == sextant::image_t::ENCODING_RGB8 ? ball_detector::PixelOrder::kRgb
                                                              : ball_detector::PixelOrder::kBgr};
      return FrameStatus::kOk;
    }
    case sextant::image_t::ENCODING_PNG: {
      int w = 0, h = 0;
      png_status_ = png_.decode(bytes, n, rgb_.data(), w, h);
      if (png_status_ == PngStatus::kTooLarge) return FrameStatus::kTooLarge;
      if (png_status_ != PngStatus::kOk) return FrameStatus::kDecodeFailed;
      if ((msg.width != 0 && msg.width != w) || (msg.height != 0 && msg.height != h))
        return FrameStatus::kBadSize;
      view = {rgb_.data(), w, h, 3 * w, ball_detector::PixelOrder::kRgb};
      return FrameStatus::kOk;
    }
    case sextant::image_t::ENCODING_JPEG: {
      int w = 0, h = 0;
      if (!jpeg_size(bytes, n, w, h)) return FrameStatus::kDecodeFailed;
      if (w > max_width_ || h > max_height_) return FrameStatus::kTooLarge;
      if ((msg.width != 0 && msg.width != w) || (msg.height != 0 && msg.height != h))
        return FrameStatus::kBadSize;
      try {
        const cv::Mat buf(1, static_cast<int>(n), CV_8UC1, const_cast<std::uint8_t*>(bytes));
        cv::imdecode(buf, cv::IMREAD_COLOR, &jpeg_);
      } catch (...) {
        return FrameStatus::kDecodeFailed;
      }
      if (jpeg_.empty() || jpeg_.cols != w || jpeg_.rows != h || jpeg_.type() != CV_8UC3)
        return FrameStatus::kDecodeFailed;
      view = {jpeg_.data, w, h, static_cast<int>(jpeg_.step[0]), ball_detector::PixelOrder::kBgr};
      return FrameStatus::kOk;
    }
    default:
      return FrameStatus::kBadEncoding;
  }
}

}  // namespace sextant::tracker
