#pragma once
// Allocation-free PNG decoder for the tracker's camera input (PNG 1.2 / ISO 15948 subset).
//
// Supported: bit depth 8, colour types 0 (grey), 2 (RGB), 4 (grey + alpha), 6 (RGBA),
// non-interlaced; output is always packed 8-bit RGB (alpha dropped, grey replicated).
// Not supported (rejected with a status, never thrown): palettes, 1/2/4/16-bit depths, Adam7
// interlacing. Every chunk CRC is checked; the zlib stream must inflate to exactly
// height * (1 + width * channels) bytes (ISO 15948 section 7.2: one filter byte per row).
//
// Memory: the inflate scratch (max_height rows of 1 + 4 max_width bytes) and the zlib stream
// are allocated by the constructor; zlib allocates its 32 KiB window on the first decode and
// keeps it across inflateReset(), so from the second image on decode() allocates nothing
// (asserted in tests/tracker_daemon).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace sextant::tracker {

enum class PngStatus {
  kOk,
  kNotPng,       // signature missing or data shorter than a header
  kCorrupt,      // bad chunk length/CRC, missing IHDR/IDAT/IEND, zlib error, wrong data size
  kUnsupported,  // bit depth != 8, palette, interlaced, unknown filter method
  kTooLarge,     // width or height above the decoder's maximum
};

[[nodiscard]] constexpr const char* png_status_name(PngStatus s) noexcept {
  switch (s) {
    case PngStatus::kOk:
      return "ok";
    case PngStatus::kNotPng:
      return "not a PNG";
    case PngStatus::kCorrupt:
      return "corrupt PNG";
    case PngStatus::kUnsupported:
      return "unsupported PNG (want 8-bit grey/RGB/RGBA, non-interlaced)";
    case PngStatus::kTooLarge:
      return "PNG larger than max_width x max_height";
  }
  return "?";
}

class PngDecoder {
 public:
  // max_width, max_height >= 1 [px]: the largest image decode() accepts.
  PngDecoder(int max_width, int max_height);
  ~PngDecoder();
  PngDecoder(const PngDecoder&) = delete;
  PngDecoder& operator=(const PngDecoder&) = delete;

  // Decodes `size` bytes at `data` into `rgb` (3 * max_width * max_height bytes, caller-owned),
  // packed: row stride 3 * width. width/height are set on kOk. Never throws.
  [[nodiscard]] PngStatus decode(const std::uint8_t* data, std::size_t size, std::uint8_t* rgb,
                                 int& width, int& height) noexcept;

 private:
  struct Zlib;
  [[nodiscard]] PngStatus unfilter_to_rgb(int width, int height, int channels,
                                          std::uint8_t* rgb) noexcept;

  int max_width_;
  int max_height_;
  std::vector<std::uint8_t> raw_;  // inflated, filtered scanlines
  std::unique_ptr<Zlib> z_;
};

}  // namespace sextant::tracker
