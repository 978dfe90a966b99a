#pragma once
// An image folder with a timestamp file, as in ../shared/data/course/w2/{training5,training6,testing}:
//   <dir>/frames/NNN.png      frames, played in file-name order
//   <dir>/times.csv           or ball.csv: a header line, then one row per frame whose first
//                             column is t [s, Unix epoch, decimal]
// Frame k gets row k's time. Policy when counts differ (training5: 56 frames, 23 rows):
// kStrict -> error naming the csv; kLenient -> the first min(frames, rows) frames are kept and
// the rest counted in ReadStats::skipped_lines. Bad csv rows follow read_policy.hpp.
#include <cstdint>
#include <string>
#include <vector>

#include "sextant/datasets/read_policy.hpp"

namespace sextant::datasets {

struct ImageFrame {
  std::string path;        // full path of the image file
  std::int64_t utime = 0;  // [us] from the csv time text, exact (as CarmenStamp::utime)
};

struct ImageFolder {
  std::string timestamp_file;  // the csv used
  std::vector<ImageFrame> frames;
  ReadStats stats;
};

// Lists `dir`. Returns "" on success, else the error ("file:line: what").
[[nodiscard]] std::string read_image_folder(const std::string& dir, ImageFolder& out,
                                            ReadPolicy policy = ReadPolicy::kStrict);

// Width and height of a PNG from its IHDR chunk; false if `bytes` is not a PNG.
[[nodiscard]] bool png_size(const std::vector<std::uint8_t>& bytes, int& width, int& height);

}  // namespace sextant::datasets
