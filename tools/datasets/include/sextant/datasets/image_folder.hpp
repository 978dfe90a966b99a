#pragma once
// An image folder with a timestamp file, as in
// ../shared/data/course/w2/{training5,training6,testing}:
//   <dir>/frames/NNN.png      frames, played in file-name order
//   <dir>/times.csv           or ball.csv: a header line, then one row per frame whose first
//                             column is t [s, Unix epoch, decimal]
// Frame k gets row k's time. Policy when counts differ:
// - fewer rows than frames (training5: 56 frames, 23 rows), in every ReadPolicy: the rows present
//   stamp the first frames; every later frame k is stamped t[n-1] + (k - n + 1) dt, dt = the
//   median interval between consecutive rows present (the upper one of an even count; training5:
//   33,429 us, 29.9 Hz), which ignores a dropped frame's gap (training6 has one of 0.134 s).
//   The folder is converted whole;
//   ImageFolder::extrapolated_frames and frame_interval_us say what was done. At least 2 rows
//   with a positive median interval are needed, else it is an error.
// - more rows than frames: kStrict -> error naming the csv; kLenient -> the first `frames` rows
//   are used and the rest counted in ReadStats::skipped_lines.
// Bad csv rows follow read_policy.hpp.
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
  // Frames past the last csv row, stamped at frame_interval_us (header comment); 0 = none.
  std::size_t extrapolated_frames = 0;
  std::int64_t frame_interval_us = 0;  // [us] median row interval used for them (0 if unused)
};

// Lists `dir`. Returns "" on success, else the error ("file:line: what").
[[nodiscard]] std::string read_image_folder(const std::string& dir, ImageFolder& out,
                                            ReadPolicy policy = ReadPolicy::kStrict);

// Width and height of a PNG from its IHDR chunk; false if `bytes` is not a PNG.
[[nodiscard]] bool png_size(const std::vector<std::uint8_t>& bytes, int& width, int& height);

}  // namespace sextant::datasets
