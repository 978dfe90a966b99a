#pragma once
// Netpbm graymaps (PGM): read P5 (binary) and P2 (ASCII), write P5.
// Image convention: row 0 is the TOP row of the picture (unlike GridMap).
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sextant::map_io {

struct GrayImage {
  int width = 0;                     // [px]
  int height = 0;                    // [px]
  std::vector<std::uint8_t> pixels;  // width*height, row-major, row 0 = top
};

// Parses PGM bytes. maxval may be 1..65535; values are rescaled to 0..255 with
// round(v * 255 / maxval) (16-bit samples are big-endian, as Netpbm specifies).
// `name` prefixes every error, e.g. "map.pgm: header says 100x50 but holds 4000 bytes".
[[nodiscard]] std::string parse_pgm(std::string_view bytes, std::string_view name, GrayImage& out);

// Reads and parses a PGM file; errors name the file.
[[nodiscard]] std::string read_pgm(const std::filesystem::path& path, GrayImage& out);

// Encodes as binary P5, maxval 255.
[[nodiscard]] std::string encode_pgm(const GrayImage& image);

// encode_pgm + write_file_atomically.
[[nodiscard]] std::string write_pgm(const std::filesystem::path& path, const GrayImage& image);

}  // namespace sextant::map_io
