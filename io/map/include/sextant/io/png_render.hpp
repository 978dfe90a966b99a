#pragma once
// A picture of a GridMap for people: north (+y) up, unknown mid-grey (205, as map_saver),
// free white, occupied black, in-between values shaded 255 -> 0 with occupancy.
#include <filesystem>
#include <string>

#include "sextant/io/grid_map.hpp"
#include "sextant/io/pgm.hpp"

namespace sextant::map_io {

// The greyscale picture itself (row 0 = top = highest y).
[[nodiscard]] GrayImage render_map(const GridMap& map);

// Encodes render_map() as 8-bit greyscale PNG (OpenCV imgcodecs) and writes it atomically.
[[nodiscard]] std::string write_map_png(const std::filesystem::path& path, const GridMap& map);

}  // namespace sextant::map_io
