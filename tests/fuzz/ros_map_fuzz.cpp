// ROS map_server maps (daemons/map_io): the YAML parser, the PGM parser and read_ros_map(),
// which the localizer and the mapper's snapshot restore use.
// Input: YAML text, a NUL byte, then the image bytes (written next to the YAML as map.pgm,
// so `image: map.pgm` finds them; PGM P5/P2 by our parser, anything else through OpenCV).
// Checks: parse_pgm gives width * height pixels within the size bound; a parsed YAML has its
// fields within the documented bounds; a map that reads validates (GridMap::validate) and,
// written back losslessly (mode raw) and read again, has the same geometry and cells.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "sextant/io/pgm.hpp"
#include "sextant/io/ros_map.hpp"

namespace mi = sextant::map_io;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto* text = reinterpret_cast<const char*>(data);
  const std::size_t nul = std::find(text, text + size, '\0') - text;
  const std::string_view yaml(text, nul);
  const std::string_view image =
      nul < size ? std::string_view(text + nul + 1, size - nul - 1) : std::string_view();

  mi::GrayImage img;
  if (mi::parse_pgm(image, "map.pgm", img).empty()) {
    SEXTANT_FUZZ_CHECK(img.width > 0 && img.height > 0 &&
                           std::int64_t(img.width) * img.height <= mi::kMaxCells &&
                           img.pixels.size() == std::size_t(img.width) * std::size_t(img.height),
                       "PGM of " + std::to_string(img.width) + "x" + std::to_string(img.height));
  }

  mi::RosMapMetadata meta;
  if (mi::parse_ros_map_yaml(yaml, "map.yaml", meta).empty()) {
    SEXTANT_FUZZ_CHECK(
        meta.resolution >= mi::kMinResolution && meta.resolution <= mi::kMaxResolution,
        "resolution " + std::to_string(meta.resolution));
    SEXTANT_FUZZ_CHECK(std::abs(meta.origin[0]) <= mi::kMaxOriginXY &&
                           std::abs(meta.origin[1]) <= mi::kMaxOriginXY &&
                           std::abs(meta.origin[2]) <= mi::kMaxOriginYaw,
                       "origin out of bounds");
    SEXTANT_FUZZ_CHECK(std::isfinite(meta.occupied_thresh) && std::isfinite(meta.free_thresh),
                       "threshold");
    SEXTANT_FUZZ_CHECK(!meta.image.empty(), "no image");
  }

  const std::string yaml_path = sextant::fuzz::write_scratch("map.yaml", data, nul);
  (void)sextant::fuzz::write_scratch("map.pgm", reinterpret_cast<const std::uint8_t*>(image.data()),
                                     image.size());
  mi::GridMap map;
  if (!mi::read_ros_map(yaml_path, map).empty()) return 0;
  const std::string invalid = map.validate();
  SEXTANT_FUZZ_CHECK(invalid.empty(), "read a map that does not validate: " + invalid);
  const std::string copy = (sextant::fuzz::scratch_dir() / "copy.yaml").string();
  mi::RosMapWriteOptions raw;
  raw.mode = mi::PixelMode::kRaw;
  const std::string werr = mi::write_ros_map(copy, map, raw);
  SEXTANT_FUZZ_CHECK(werr.empty(), "cannot write back a map it read: " + werr);
  mi::GridMap back;
  const std::string rerr = mi::read_ros_map(copy, back);
  SEXTANT_FUZZ_CHECK(rerr.empty(), "cannot read back a map it wrote: " + rerr);
  SEXTANT_FUZZ_CHECK(back.width == map.width && back.height == map.height &&
                         back.cells == map.cells && back.resolution == map.resolution &&
                         back.origin_x == map.origin_x && back.origin_y == map.origin_y &&
                         back.origin_yaw == map.origin_yaw,
                     "raw round trip changed the map");
  return 0;
}
