#include "sextant/mapper/grid_tiles.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstring>

namespace sextant::mapper {

GridTiler::GridTiler(int width, int height, int tile_side)
    : width_(width), height_(height), side_(tile_side) {
  raw_.resize(static_cast<std::size_t>(side_) * static_cast<std::size_t>(side_));
}

std::size_t GridTiler::publish(const std::vector<std::int8_t>& cells,
                               sextant::occupancy_grid_t& msg,
                               const std::function<void(const sextant::occupancy_grid_t&)>& out) {
  const int tx = (width_ + side_ - 1) / side_;
  const int ty = (height_ + side_ - 1) / side_;
  std::size_t bytes = 0;
  msg.width = width_;
  msg.height = height_;
  msg.tile_count = tx * ty;
  msg.compression = sextant::occupancy_grid_t::COMPRESSION_ZLIB;
  for (int j = 0; j < ty; ++j) {
    for (int i = 0; i < tx; ++i) {
      const int c0 = i * side_, r0 = j * side_;
      const int w = std::min(side_, width_ - c0), h = std::min(side_, height_ - r0);
      bool all_unknown = true;
      for (int r = 0; r < h; ++r) {
        const std::int8_t* src = cells.data() + static_cast<std::size_t>(r0 + r) * width_ + c0;
        std::memcpy(raw_.data() + static_cast<std::size_t>(r) * w, src,
                    static_cast<std::size_t>(w));
        for (int c = 0; c < w && all_unknown; ++c) all_unknown = src[c] == -1;
      }
      const uLong n = static_cast<uLong>(w) * static_cast<uLong>(h);
      if (all_unknown && w == side_ && h == side_) {
        // Most of a map is unexplored: compress the all-unknown tile once.
        if (unknown_tile_.empty()) {
          uLongf d = compressBound(n);
          unknown_tile_.resize(d);
          if (compress2(unknown_tile_.data(), &d, raw_.data(), n, Z_BEST_SPEED) != Z_OK)
            unknown_tile_.clear();
          else
            unknown_tile_.resize(d);
        }
        if (!unknown_tile_.empty()) {
          msg.data.assign(unknown_tile_.begin(), unknown_tile_.end());
          msg.data_size = static_cast<std::int32_t>(unknown_tile_.size());
          msg.tile_col = c0;
          msg.tile_row = r0;
          msg.tile_width = w;
          msg.tile_height = h;
          msg.tile_index = j * tx + i;
          bytes += unknown_tile_.size();
          out(msg);
          continue;
        }
      }
      uLongf dst = compressBound(n);
      msg.data.resize(dst);
      if (compress2(msg.data.data(), &dst, raw_.data(), n, Z_BEST_SPEED) != Z_OK) continue;
      msg.data.resize(dst);
      msg.data_size = static_cast<std::int32_t>(dst);
      msg.tile_col = c0;
      msg.tile_row = r0;
      msg.tile_width = w;
      msg.tile_height = h;
      msg.tile_index = j * tx + i;
      bytes += dst;
      out(msg);
    }
  }
  return bytes;
}

}  // namespace sextant::mapper
