#include "sextant/localizer/tile_assembler.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace sextant::localizer {

struct TileAssembler::ZStream {
  z_stream s{};
};

TileAssembler::TileAssembler(std::int64_t max_cells, int max_tiles)
    : max_cells_(max_cells), max_tiles_(max_tiles), z_(std::make_unique<ZStream>()) {
  if (max_cells < 1) throw std::invalid_argument("TileAssembler: max_cells must be >= 1");
  if (max_tiles < 1) throw std::invalid_argument("TileAssembler: max_tiles must be >= 1");
  cells_.assign(static_cast<std::size_t>(max_cells), std::int8_t{-1});
  tile_seen_.assign(static_cast<std::size_t>(max_tiles), 0);
  inflated_.resize(static_cast<std::size_t>(sextant::occupancy_grid_t::MAX_TILE_CELLS));
  // Initialised once: inflateReset() per tile reuses the state (no allocation in add()).
  if (inflateInit(&z_->s) != Z_OK) throw std::runtime_error("TileAssembler: inflateInit failed");
}

TileAssembler::~TileAssembler() { inflateEnd(&z_->s); }

TileResult TileAssembler::reject(const char* fmt, ...) noexcept {
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(error_buf_, sizeof error_buf_, fmt, ap);
  va_end(ap);
  error_ = std::string_view(
      error_buf_,
      n < 0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(n), sizeof error_buf_ - 1));
  ++counters_.tiles_rejected;
  return TileResult::kRejected;
}

bool TileAssembler::inflate_tile(const sextant::occupancy_grid_t& t, std::size_t cells) noexcept {
  z_stream& s = z_->s;
  if (inflateReset(&s) != Z_OK) return false;
  s.next_in = const_cast<Bytef*>(t.data.data());
  s.avail_in = static_cast<uInt>(t.data.size());
  s.next_out = inflated_.data();
  s.avail_out = static_cast<uInt>(cells);
  // One call with the whole output buffer: Z_STREAM_END with exactly `cells` bytes, or the
  // tile is bad (truncated stream, more data than the tile holds, trailing garbage).
  const int rc = inflate(&s, Z_FINISH);
  return rc == Z_STREAM_END && s.total_out == cells && s.avail_in == 0;
}

TileResult TileAssembler::add(const sextant::occupancy_grid_t& t) noexcept {
  ++counters_.tiles;
  const VersionId id{t.map_utime,  t.width,    t.height,   t.tile_count,
                     t.resolution, t.origin_x, t.origin_y, true};
  if (completed_.valid && id == completed_) return TileResult::kAlreadyComplete;

  // Header of the whole map.
  if (t.width < 1 || t.height < 1)
    return reject("MAP_GRID tile: field 'width'/'height': %d x %d", t.width, t.height);
  const std::int64_t total = std::int64_t{t.width} * std::int64_t{t.height};
  if (total > max_cells_) {
    if (!(last_too_large_ == id)) ++counters_.versions_too_large;
    last_too_large_ = id;
    return reject(
        "MAP_GRID map version %d x %d = %lld cells exceeds map_max_cells = %lld: rejected", t.width,
        t.height, static_cast<long long>(total), static_cast<long long>(max_cells_));
  }
  if (!(std::isfinite(t.resolution) && t.resolution > 0.0f))
    return reject("MAP_GRID tile: field 'resolution': %g", static_cast<double>(t.resolution));
  if (!std::isfinite(t.origin_x) || !std::isfinite(t.origin_y))
    return reject("MAP_GRID tile: field 'origin_x'/'origin_y' not finite");
  if (!(std::abs(t.origin_theta) <= 1e-9))
    return reject("MAP_GRID tile: field 'origin_theta' = %g: rotated maps are not supported",
                  t.origin_theta);
  if (t.tile_count < 1 || t.tile_count > max_tiles_)
    return reject("MAP_GRID tile: field 'tile_count' = %d outside [1, map_max_tiles = %d]",
                  t.tile_count, max_tiles_);
  if (t.tile_index < 0 || t.tile_index >= t.tile_count)
    return reject("MAP_GRID tile: field 'tile_index' = %d outside [0, %d)", t.tile_index,
                  t.tile_count);

  // This tile's rectangle and payload.
  if (t.tile_width < 1 || t.tile_height < 1 || t.tile_col < 0 || t.tile_row < 0 ||
      std::int64_t{t.tile_col} + t.tile_width > t.width ||
      std::int64_t{t.tile_row} + t.tile_height > t.height)
    return reject("MAP_GRID tile %d: rectangle (%d, %d) + %d x %d outside the %d x %d map",
                  t.tile_index, t.tile_col, t.tile_row, t.tile_width, t.tile_height, t.width,
                  t.height);
  const std::int64_t tile_cells = std::int64_t{t.tile_width} * t.tile_height;
  if (tile_cells > sextant::occupancy_grid_t::MAX_TILE_CELLS)
    return reject("MAP_GRID tile %d: %lld cells exceed MAX_TILE_CELLS", t.tile_index,
                  static_cast<long long>(tile_cells));
  const auto n = static_cast<std::size_t>(tile_cells);
  const std::uint8_t* src = nullptr;
  if (t.compression == sextant::occupancy_grid_t::COMPRESSION_NONE) {
    if (t.data.size() != n)
      return reject("MAP_GRID tile %d: field 'data_size' = %zu, want %zu (uncompressed)",
                    t.tile_index, t.data.size(), n);
    src = t.data.data();
  } else if (t.compression == sextant::occupancy_grid_t::COMPRESSION_ZLIB) {
    if (!inflate_tile(t, n))
      return reject("MAP_GRID tile %d: zlib data does not inflate to %zu cells", t.tile_index, n);
    src = inflated_.data();
  } else {
    return reject("MAP_GRID tile %d: field 'compression' = %d unknown", t.tile_index,
                  t.compression);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = static_cast<std::int8_t>(src[i]);
    if (v < -1 || v > 100)
      return reject("MAP_GRID tile %d: cell %zu = %d outside {-1} U [0, 100]", t.tile_index, i, v);
  }

  // Accepted: start a new version if needed, then copy the rows.
  if (!(assembling_ == id)) {
    if (assembling_.valid && tiles_received_ > 0) ++counters_.versions_abandoned;
    assembling_ = id;
    tiles_received_ = 0;
    cells_received_ = 0;
    std::fill_n(tile_seen_.begin(), t.tile_count, std::uint8_t{0});
    std::fill_n(cells_.begin(), total, std::int8_t{-1});
    view_ = {};  // the buffer no longer holds the completed version
  }
  const auto idx = static_cast<std::size_t>(t.tile_index);
  if (tile_seen_[idx] != 0) return TileResult::kPartial;  // a duplicate of this version's tile
  tile_seen_[idx] = 1;
  for (int r = 0; r < t.tile_height; ++r) {
    const std::size_t dst =
        static_cast<std::size_t>(t.tile_row + r) * static_cast<std::size_t>(t.width) +
        static_cast<std::size_t>(t.tile_col);
    std::memcpy(cells_.data() + dst,
                src + static_cast<std::size_t>(r) * static_cast<std::size_t>(t.tile_width),
                static_cast<std::size_t>(t.tile_width));
  }
  ++tiles_received_;
  cells_received_ += tile_cells;
  if (tiles_received_ < t.tile_count) return TileResult::kPartial;
  if (cells_received_ != total) {
    // All indices arrived but they do not tile the map: the version can never be right.
    assembling_ = {};
    return reject("MAP_GRID map version: %d tiles hold %lld cells, the map has %lld", t.tile_count,
                  static_cast<long long>(cells_received_), static_cast<long long>(total));
  }
  completed_ = id;
  assembling_ = {};
  ++counters_.versions_completed;
  view_.width = t.width;
  view_.height = t.height;
  view_.resolution = static_cast<double>(t.resolution);
  view_.origin_x = t.origin_x;
  view_.origin_y = t.origin_y;
  view_.cells = cells_.data();
  return TileResult::kComplete;
}

}  // namespace sextant::localizer
