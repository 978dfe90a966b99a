#pragma once
// Splits an exported grid (ROS int8 cells, row 0 = lowest y) into occupancy_grid_t tiles of at
// most MAX_TILE_CELLS cells, zlib-compressed, and publishes them through a callback.
// Buffers are sized once for the grid; zlib's own state is its allocation (outside handlers).
#include <cstdint>
#include <functional>
#include <sextant/occupancy_grid_t.hpp>
#include <vector>

namespace sextant::mapper {

class GridTiler {
 public:
  GridTiler(int width, int height, int tile_side);
  // Fills `msg` per tile (header fields other than the tile's are the caller's) and calls
  // `publish(msg)`; returns total compressed bytes.
  std::size_t publish(const std::vector<std::int8_t>& cells, sextant::occupancy_grid_t& msg,
                      const std::function<void(const sextant::occupancy_grid_t&)>& publish);

 private:
  int width_, height_, side_;
  std::vector<std::uint8_t> raw_;
  std::vector<std::uint8_t> unknown_tile_;  // compressed all-unknown full tile
};

}  // namespace sextant::mapper
