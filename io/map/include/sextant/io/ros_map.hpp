#pragma once
// ROS map_server maps: a YAML file plus an image (PGM, or PNG read through OpenCV).
//
// YAML keys (map_server, wiki.ros.org/map_server#YAML_format):
//   image            image path, relative to the YAML file's directory (required)
//   resolution       [m/px] (required), in [kMinResolution, kMaxResolution]
//   origin           [x, y, yaw] of the lower-left pixel, [m, m, rad] (required); |x|, |y| <=
//                    kMaxOriginXY, |yaw| <= kMaxOriginYaw
//   negate           0/1 or false/true: swap black and white (default 0)
//   occupied_thresh  occupancy above which a pixel is occupied (default 0.65, map_saver's)
//   free_thresh      occupancy below which a pixel is free (default 0.196, map_saver's)
//   mode             trinary | scale | raw (ROS 2 nav2_map_server; default trinary)
// Unknown keys are ignored, as map_server does.
//
// Pixel -> cell (map_server image_loader): c = pixel value (mean of the colour channels);
// with negate, c = 255 - c. raw: cell = c (so 255 reads as -1 unknown).
// Otherwise p = (255 - c) / 255; p > occupied_thresh -> 100; p < free_thresh -> 0;
// else trinary -> -1, scale -> 1 + 98 * (p - free) / (occupied - free) rounded.
// The image's first row is the map's TOP row (highest y); GridMap row 0 is the bottom.
#include <cstdint>
#include <filesystem>
#include <string>

#include "sextant/io/grid_map.hpp"
#include "sextant/io/pgm.hpp"

namespace sextant::map_io {

// Bounds of a plausible map: a 1 um .. 1 km cell; an origin within 10^8 m (UTM northings reach
// 10^7 m) and a yaw within 100 rad. Outside them the YAML is refused naming the field (a
// resolution of 5e-324 or an origin of 1e308 is a corrupt file, not a map).
inline constexpr double kMinResolution = 1e-6;  // [m]
inline constexpr double kMaxResolution = 1e3;   // [m]
inline constexpr double kMaxOriginXY = 1e8;     // [m]
inline constexpr double kMaxOriginYaw = 100.0;  // [rad]

enum class PixelMode { kTrinary, kScale, kRaw };

struct RosMapMetadata {
  std::string image;             // as written in the YAML
  double resolution = 0.0;       // [m]
  double origin[3] = {0, 0, 0};  // [m, m, rad]
  bool negate = false;
  double occupied_thresh = 0.65;  // map_saver default
  double free_thresh = 0.196;     // map_saver default (205 grey reads as unknown)
  PixelMode mode = PixelMode::kTrinary;
};

// The map_server pixel rule above, for one 8-bit pixel value.
[[nodiscard]] std::int8_t pixel_to_cell(std::uint8_t pixel, const RosMapMetadata& meta) noexcept;

// Parses YAML text; `name` prefixes errors ("map.yaml:3: field 'resolution': ...",
// "map.yaml: field 'origin' missing").
[[nodiscard]] std::string parse_ros_map_yaml(std::string_view text, std::string_view name,
                                             RosMapMetadata& out);

// Reads a map_server YAML and its image into `map` (and `meta` when given).
// Returns "" on success, else an error naming the file and the field or line.
[[nodiscard]] std::string read_ros_map(const std::filesystem::path& yaml_path, GridMap& map,
                                       RosMapMetadata* meta = nullptr);

// The map of an image already read and its metadata (the pixel rule above, row flip): for
// bytes that were verified in memory and must not be read again from a file. Never fails.
[[nodiscard]] GridMap ros_map_from_image(const GrayImage& img, const RosMapMetadata& meta);

struct RosMapWriteOptions {
  // kTrinary writes what map_saver writes: cell 0..free_max -> 254, >= occupied_min -> 0,
  // anything else (unknown, in between) -> 205, and YAML thresholds 0.65 / 0.196.
  // kRaw writes the cell byte itself (lossless; unknown -1 -> 255) with `mode: raw`.
  // kScale writes p = cell/100 as 255 - round(255 p), unknown 205, with `mode: scale`.
  PixelMode mode = PixelMode::kTrinary;
  int free_max = 25;       // map_saver's threshold_free default
  int occupied_min = 65;   // map_saver's threshold_occupied default
  std::string image_name;  // file name of the image next to the YAML; "" = <yaml stem>.pgm
};

// Writes the image (P5 PGM), then the YAML, each atomically. yaw goes into origin[2].
[[nodiscard]] std::string write_ros_map(const std::filesystem::path& yaml_path, const GridMap& map,
                                        const RosMapWriteOptions& options = {});

}  // namespace sextant::map_io
