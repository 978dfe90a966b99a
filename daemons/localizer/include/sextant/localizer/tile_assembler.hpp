#pragma once
// Assembles sextant::occupancy_grid_t tiles (the mapper's MAP_GRID channel) into one complete
// version of the map, the only thing the localizer builds a likelihood field from.
//
// A version is identified by (map_utime, width, height, resolution, origin, tile_count); a tile
// of another version restarts the assembly (the partial one is abandoned and counted). A version
// is complete when all tile_count distinct tile indices arrived and their cells add up to
// width*height. Re-sent tiles of the version already completed are ignored (kAlreadyComplete):
// the mapper re-publishes an unchanged map every publish period.
//
// Limits and memory: the cell buffer (max_cells bytes), the per-tile flags (max_tiles) and a
// MAX_TILE_CELLS inflate buffer are allocated at construction, and the zlib stream is
// initialised there too (inflateReset per tile; a one-shot Z_FINISH inflate never allocates
// zlib's window), so add() never allocates. A version bigger than max_cells, a tile outside the
// map, a bad compression, a size mismatch, a cell value outside {-1} U [0, 100] or a rotated
// origin (the filter assumes yaw 0) is rejected with a message naming the field.
#include <cstdint>
#include <memory>
#include <sextant/occupancy_grid_t.hpp>
#include <string_view>
#include <vector>

#include "sextant/particle_filter/grid_view.hpp"

namespace sextant::localizer {

enum class TileResult : std::uint8_t {
  kPartial,          // accepted, version not complete yet
  kComplete,         // accepted, and the version is now complete: view() is the new map
  kAlreadyComplete,  // a tile of the version completed before: ignored
  kRejected,         // bad tile (error() says why); the assembly is unchanged
};

struct TileAssemblerCounters {
  std::uint64_t tiles = 0;  // tiles offered
  std::uint64_t tiles_rejected = 0;
  std::uint64_t versions_completed = 0;
  std::uint64_t versions_abandoned = 0;  // replaced by a newer version before completion
  std::uint64_t versions_too_large = 0;  // distinct versions over max_cells
};

class TileAssembler {
 public:
  // max_cells [cells] >= 1, max_tiles >= 1. Throws std::invalid_argument on bad limits and
  // std::runtime_error if zlib cannot be initialised.
  TileAssembler(std::int64_t max_cells, int max_tiles);
  ~TileAssembler();
  TileAssembler(const TileAssembler&) = delete;
  TileAssembler& operator=(const TileAssembler&) = delete;

  [[nodiscard]] TileResult add(const sextant::occupancy_grid_t& tile) noexcept;

  // The last completed version (cells owned by the assembler, valid until the next add() that
  // starts a new version). Invalid (valid() false) before the first completion.
  [[nodiscard]] const particle_filter::GridView& view() const noexcept { return view_; }
  [[nodiscard]] std::int64_t completed_map_utime() const noexcept { return completed_.map_utime; }
  // The reason of the last kRejected (a NUL-terminated buffer owned by the assembler).
  [[nodiscard]] std::string_view error() const noexcept { return error_; }
  [[nodiscard]] const TileAssemblerCounters& counters() const noexcept { return counters_; }

 private:
  struct VersionId {
    std::int64_t map_utime = 0;
    std::int32_t width = 0, height = 0, tile_count = 0;
    float resolution = 0.0f;
    double origin_x = 0.0, origin_y = 0.0;
    bool valid = false;
    [[nodiscard]] bool operator==(const VersionId&) const = default;
  };
  TileResult reject(const char* fmt, ...) noexcept __attribute__((format(printf, 2, 3)));
  [[nodiscard]] bool inflate_tile(const sextant::occupancy_grid_t& tile,
                                  std::size_t cells) noexcept;

  std::int64_t max_cells_;
  int max_tiles_;
  std::vector<std::int8_t> cells_;
  std::vector<std::uint8_t> tile_seen_;
  std::vector<std::uint8_t> inflated_;
  struct ZStream;
  std::unique_ptr<ZStream> z_;
  VersionId assembling_, completed_, last_too_large_;
  std::int32_t tiles_received_ = 0;
  std::int64_t cells_received_ = 0;
  particle_filter::GridView view_;
  TileAssemblerCounters counters_;
  char error_buf_[256] = {};
  std::string_view error_;
};

}  // namespace sextant::localizer
