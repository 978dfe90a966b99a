#include "sextant/io/pgm.hpp"

#include <cctype>
#include <charconv>

#include "sextant/io/atomic_file.hpp"
#include "sextant/io/grid_map.hpp"

namespace sextant::map_io {

namespace {

// Netpbm header tokens: whitespace-separated, '#' starts a comment up to end of line.
class HeaderReader {
 public:
  explicit HeaderReader(std::string_view bytes) : bytes_(bytes) {}

  void skip_space_and_comments() {
    while (pos_ < bytes_.size()) {
      const char c = bytes_[pos_];
      if (c == '#') {
        while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && bytes_[pos_] != '\r') ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        if (c == '\n') ++line_;
        ++pos_;
      } else {
        return;
      }
    }
  }
  // Reads one unsigned decimal number; false if there is none.
  bool number(std::int64_t& value) {
    skip_space_and_comments();
    const char* first = bytes_.data() + pos_;
    const char* last = bytes_.data() + bytes_.size();
    std::size_t len = 0;
    while (first + len < last && std::isdigit(static_cast<unsigned char>(first[len])) && len < 12)
      ++len;
    if (len == 0) return false;
    auto [ptr, ec] = std::from_chars(first, first + len, value);
    if (ec != std::errc()) return false;
    pos_ += static_cast<std::size_t>(ptr - first);
    return true;
  }
  [[nodiscard]] std::size_t pos() const { return pos_; }
  void advance(std::size_t n) { pos_ += n; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] bool at_space() const {
    return pos_ < bytes_.size() && std::isspace(static_cast<unsigned char>(bytes_[pos_]));
  }

 private:
  std::string_view bytes_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

std::string prefix(std::string_view name) { return std::string(name) + ": "; }

std::uint8_t rescale(std::int64_t v, std::int64_t maxval) {
  if (maxval == 255) return static_cast<std::uint8_t>(v);
  return static_cast<std::uint8_t>((v * 255 + maxval / 2) / maxval);
}

}  // namespace

std::string parse_pgm(std::string_view bytes, std::string_view name, GrayImage& out) {
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2'))
    return prefix(name) + "not a PGM file (magic must be P5 or P2)";
  const bool binary = bytes[1] == '5';
  HeaderReader hr(bytes);
  hr.advance(2);
  std::int64_t w = 0, h = 0, maxval = 0;
  if (!hr.number(w)) return prefix(name) + "header: width missing or not a number";
  if (!hr.number(h)) return prefix(name) + "header: height missing or not a number";
  if (!hr.number(maxval)) return prefix(name) + "header: maxval missing or not a number";
  if (w <= 0 || h <= 0)
    return prefix(name) + "header: size " + std::to_string(w) + "x" + std::to_string(h) +
           " is empty";
  // Each side first: both may have 12 digits, and their product would overflow.
  if (w > kMaxCells || h > kMaxCells || w * h > kMaxCells)
    return prefix(name) + "header: size " + std::to_string(w) + "x" + std::to_string(h) +
           " exceeds the limit of " + std::to_string(kMaxCells) + " pixels";
  if (maxval < 1 || maxval > 65535)
    return prefix(name) + "header: maxval " + std::to_string(maxval) + " outside 1..65535";
  const std::size_t n = static_cast<std::size_t>(w * h);
  GrayImage img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  // The raster is checked against what the bytes can hold before it is allocated: a header
  // alone must not cost a 2^28-pixel buffer.
  if (binary) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (!hr.at_space()) return prefix(name) + "header: no whitespace after maxval";
    hr.advance(1);
    const std::size_t bps = maxval > 255 ? 2 : 1;
    const std::size_t have = bytes.size() - hr.pos();
    if (have != n * bps)
      return prefix(name) + "header says " + std::to_string(w) + "x" + std::to_string(h) + " (" +
             std::to_string(n * bps) + " bytes) but holds " + std::to_string(have) + " bytes";
    img.pixels.resize(n);
    const auto* raster = reinterpret_cast<const unsigned char*>(bytes.data() + hr.pos());
    for (std::size_t i = 0; i < n; ++i) {
      const std::int64_t v =
          bps == 1 ? raster[i] : (std::int64_t{raster[2 * i]} << 8) | raster[2 * i + 1];
      if (v > maxval)
        return prefix(name) + "pixel " + std::to_string(i) + " value " + std::to_string(v) +
               " exceeds maxval " + std::to_string(maxval);
      img.pixels[i] = rescale(v, maxval);
    }
  } else {
    // n ASCII values need n digits and n - 1 separators.
    const std::size_t have = bytes.size() - hr.pos();
    if (n > (have + 1) / 2)
      return prefix(name) + "header says " + std::to_string(w) + "x" + std::to_string(h) + " (" +
             std::to_string(n) + " values) but the " + std::to_string(have) +
             " bytes after it hold at most " + std::to_string((have + 1) / 2);
    img.pixels.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::int64_t v = 0;
      if (!hr.number(v)) {
        hr.skip_space_and_comments();
        if (hr.pos() >= bytes.size())
          return prefix(name) + "header says " + std::to_string(w) + "x" + std::to_string(h) +
                 " but holds " + std::to_string(i) + " values";
        return prefix(name) + "line " + std::to_string(hr.line()) + ": pixel " + std::to_string(i) +
               " is not a number";
      }
      if (v > maxval)
        return prefix(name) + "line " + std::to_string(hr.line()) + ": pixel " + std::to_string(i) +
               " value " + std::to_string(v) + " exceeds maxval " + std::to_string(maxval);
      img.pixels[i] = rescale(v, maxval);
    }
    hr.skip_space_and_comments();
    if (hr.pos() != bytes.size())
      return prefix(name) + "header says " + std::to_string(w) + "x" + std::to_string(h) +
             " but more values follow (line " + std::to_string(hr.line()) + ")";
  }
  out = std::move(img);
  return "";
}

std::string read_pgm(const std::filesystem::path& path, GrayImage& out) {
  std::string bytes;
  if (std::string err = read_whole_file(path, bytes); !err.empty()) return err;
  return parse_pgm(bytes, path.string(), out);
}

std::string encode_pgm(const GrayImage& image) {
  std::string out =
      "P5\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n255\n";
  out.append(reinterpret_cast<const char*>(image.pixels.data()), image.pixels.size());
  return out;
}

std::string write_pgm(const std::filesystem::path& path, const GrayImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() !=
          static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height))
    return path.string() + ": image size " + std::to_string(image.width) + "x" +
           std::to_string(image.height) + " does not match " + std::to_string(image.pixels.size()) +
           " pixels";
  return write_file_atomically(path, encode_pgm(image));
}

}  // namespace sextant::map_io
