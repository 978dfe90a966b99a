#include "sextant/io/grid_map.hpp"

#include <cmath>

namespace sextant::map_io {

void GridMap::resize(int new_width, int new_height, std::int8_t fill) {
  width = new_width;
  height = new_height;
  cells.assign(static_cast<std::size_t>(new_width) * static_cast<std::size_t>(new_height), fill);
}

std::string GridMap::validate() const {
  if (!(std::isfinite(resolution) && resolution > 0.0))
    return "field 'resolution' must be a positive finite number";
  if (!std::isfinite(origin_x)) return "field 'origin_x' must be finite";
  if (!std::isfinite(origin_y)) return "field 'origin_y' must be finite";
  if (!std::isfinite(origin_yaw)) return "field 'origin_yaw' must be finite";
  if (width <= 0) return "field 'width' must be > 0";
  if (height <= 0) return "field 'height' must be > 0";
  if (static_cast<std::int64_t>(width) * height > kMaxCells)
    return "field 'width' x 'height' exceeds kMaxCells";
  if (cells.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    return "field 'cells' holds " + std::to_string(cells.size()) +
           " values, width*height = " + std::to_string(static_cast<std::int64_t>(width) * height);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] < -1 || cells[i] > 100)
      return "field 'cells' value " + std::to_string(cells[i]) + " at index " + std::to_string(i) +
             " outside {-1} U [0, 100]";
  }
  return "";
}

}  // namespace sextant::map_io
