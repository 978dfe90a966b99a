#include "sextant/tracker/png_decoder.hpp"

#include <zlib.h>

#include <cstdlib>
#include <cstring>

namespace sextant::tracker {

struct PngDecoder::Zlib {
  z_stream s{};
  bool ok = false;
};

namespace {
constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::uint32_t be32(const std::uint8_t* p) noexcept {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         p[3];
}

// Paeth predictor, ISO 15948 section 9.4.
inline std::uint8_t paeth(int a, int b, int c) noexcept {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<std::uint8_t>(a);
  return static_cast<std::uint8_t>(pb <= pc ? b : c);
}
}  // namespace

PngDecoder::PngDecoder(int max_width, int max_height)
    : max_width_(max_width),
      max_height_(max_height),
      raw_(static_cast<std::size_t>(max_height) * (1 + 4 * static_cast<std::size_t>(max_width))),
      z_(std::make_unique<Zlib>()) {
  z_->ok = inflateInit(&z_->s) == Z_OK;
}

PngDecoder::~PngDecoder() {
  if (z_->ok) inflateEnd(&z_->s);
}

PngStatus PngDecoder::decode(const std::uint8_t* data, std::size_t size, std::uint8_t* rgb,
                             int& width, int& height) noexcept {
  if (!z_->ok) return PngStatus::kCorrupt;
  if (data == nullptr || size < 8 + 25 || std::memcmp(data, kSignature, 8) != 0)
    return PngStatus::kNotPng;
  std::size_t pos = 8;
  int w = 0, h = 0, channels = 0;
  bool have_header = false, stream_end = false;
  std::size_t expected = 0;
  z_stream& s = z_->s;
  if (inflateReset(&s) != Z_OK) return PngStatus::kCorrupt;
  s.next_out = raw_.data();
  s.avail_out = 0;
  while (true) {
    if (size - pos < 12) return PngStatus::kCorrupt;  // every chunk: length, type, data, CRC
    const std::uint32_t len = be32(data + pos);
    if (len > size - pos - 12) return PngStatus::kCorrupt;
    const std::uint8_t* type = data + pos + 4;
    const std::uint8_t* body = data + pos + 8;
    // CRC over type and data (ISO 15948 section 5.3).
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), type, static_cast<uInt>(len + 4));
    if (crc != be32(body + len)) return PngStatus::kCorrupt;
    pos += 12 + len;
    if (std::memcmp(type, "IHDR", 4) == 0) {
      if (have_header || len != 13) return PngStatus::kCorrupt;
      const std::uint32_t uw = be32(body), uh = be32(body + 4);
      const int depth = body[8], color = body[9];
      if (uw == 0 || uh == 0) return PngStatus::kCorrupt;
      if (depth != 8 || body[10] != 0 || body[11] != 0 || body[12] != 0)
        return PngStatus::kUnsupported;
      switch (color) {
        case 0:
          channels = 1;
          break;
        case 2:
          channels = 3;
          break;
        case 4:
          channels = 2;
          break;
        case 6:
          channels = 4;
          break;
        default:
          return PngStatus::kUnsupported;  // 3 = palette
      }
      if (uw > static_cast<std::uint32_t>(max_width_) ||
          uh > static_cast<std::uint32_t>(max_height_))
        return PngStatus::kTooLarge;
      w = static_cast<int>(uw);
      h = static_cast<int>(uh);
      expected = static_cast<std::size_t>(h) * (1 + static_cast<std::size_t>(w) * channels);
      s.avail_out = static_cast<uInt>(expected);
      have_header = true;
    } else if (std::memcmp(type, "IDAT", 4) == 0) {
      if (!have_header) return PngStatus::kCorrupt;
      if (stream_end) {
        if (len != 0) return PngStatus::kCorrupt;  // data after the end of the zlib stream
        continue;
      }
      s.next_in = const_cast<Bytef*>(body);
      s.avail_in = len;
      while (s.avail_in > 0) {
        const int rc = inflate(&s, Z_NO_FLUSH);
        if (rc == Z_STREAM_END) {
          stream_end = true;
          break;
        }
        // Z_BUF_ERROR with avail_out == 0: more output than the header allows.
        if (rc != Z_OK) return PngStatus::kCorrupt;
      }
      if (stream_end && s.avail_in != 0) return PngStatus::kCorrupt;
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      break;
    } else if ((type[0] & 0x20) == 0) {
      // An unknown critical chunk (upper-case first letter), e.g. PLTE we cannot use.
      if (std::memcmp(type, "PLTE", 4) != 0) return PngStatus::kUnsupported;
    }
  }
  if (!have_header || !stream_end || s.total_out != expected) return PngStatus::kCorrupt;
  const PngStatus st = unfilter_to_rgb(w, h, channels, rgb);
  if (st != PngStatus::kOk) return st;
  width = w;
  height = h;
  return PngStatus::kOk;
}

PngStatus PngDecoder::unfilter_to_rgb(int width, int height, int channels,
                                      std::uint8_t* rgb) noexcept {
  const std::size_t row_bytes = static_cast<std::size_t>(width) * channels;
  const int bpp = channels;  // bytes per complete pixel at depth 8 (ISO 15948 section 9.2)
  std::uint8_t* prior = nullptr;
  for (int y = 0; y < height; ++y) {
    std::uint8_t* line = raw_.data() + static_cast<std::size_t>(y) * (row_bytes + 1);
    const int filter = line[0];
    std::uint8_t* x = line + 1;
    // Reconstruction functions, ISO 15948 section 9.2 (prior row = 0 above the first row).
    switch (filter) {
      case 0:
        break;
      case 1:
        for (std::size_t i = bpp; i < row_bytes; ++i)
          x[i] = static_cast<std::uint8_t>(x[i] + x[i - bpp]);
        break;
      case 2:
        if (prior)
          for (std::size_t i = 0; i < row_bytes; ++i)
            x[i] = static_cast<std::uint8_t>(x[i] + prior[i]);
        break;
      case 3:
        for (std::size_t i = 0; i < row_bytes; ++i) {
          const int a = i >= static_cast<std::size_t>(bpp) ? x[i - bpp] : 0,
                    b = prior ? prior[i] : 0;
          x[i] = static_cast<std::uint8_t>(x[i] + ((a + b) >> 1));
        }
        break;
      case 4:
        for (std::size_t i = 0; i < row_bytes; ++i) {
          const bool left = i >= static_cast<std::size_t>(bpp);
          const int a = left ? x[i - bpp] : 0, b = prior ? prior[i] : 0,
                    c = (left && prior) ? prior[i - bpp] : 0;
          x[i] = static_cast<std::uint8_t>(x[i] + paeth(a, b, c));
        }
        break;
      default:
        return PngStatus::kCorrupt;
    }
    std::uint8_t* out = rgb + static_cast<std::size_t>(y) * 3 * width;
    switch (channels) {
      case 3:
        std::memcpy(out, x, row_bytes);
        break;
      case 4:
        for (int i = 0; i < width; ++i) std::memcpy(out + 3 * i, x + 4 * i, 3);
        break;
      default:  // grey (1) or grey + alpha (2)
        for (int i = 0; i < width; ++i)
          out[3 * i] = out[3 * i + 1] = out[3 * i + 2] = x[channels * i];
        break;
    }
    prior = x;
  }
  return PngStatus::kOk;
}

}  // namespace sextant::tracker
