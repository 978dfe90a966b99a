#pragma once
// The part of a map worth showing: a building mapped on a canvas sized for the worst case is
// otherwise a small picture in a sea of unknown grey.
#include <span>

#include "sextant/io/grid_map.hpp"

namespace sextant::map_io {

// Inclusive cell ranges: columns c0..c1, rows r0..r1 (row 0 = lowest y, as GridMap).
struct CellBox {
  int c0 = 0, r0 = 0, c1 = -1, r1 = -1;
  [[nodiscard]] int width() const noexcept { return c1 - c0 + 1; }
  [[nodiscard]] int height() const noexcept { return r1 - r0 + 1; }
};

// A point to keep in view, in map-frame metres (e.g. a trajectory pose).
struct MapPoint {
  double x = 0.0;
  double y = 0.0;
};

// The box around the known cells, less the outermost 0.1 % of them on each side (single stray
// returns far outside the building would otherwise set it), grown to hold `keep` (non-finite
// points ignored) and then by `margin` metres on every side, clipped to the map. The whole map
// when nothing is known and `keep` is empty. The map must be valid (GridMap::validate()).
[[nodiscard]] CellBox known_cells_box(const GridMap& map, std::span<const MapPoint> keep,
                                      double margin);

// The cells of `box` (clipped to the map) as a map of their own: same resolution and yaw,
// origin moved to the box's lower-left corner.
[[nodiscard]] GridMap crop_map(const GridMap& map, const CellBox& box);

}  // namespace sextant::map_io
