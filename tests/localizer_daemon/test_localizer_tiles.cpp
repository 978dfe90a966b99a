// TileAssembler: MAP_GRID tiles -> a complete map version, against the map they were cut from;
// every rejection rule; no allocation per tile.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <random>
#include <sextant/allocation_counter/allocation_counter.hpp>
#include <vector>

#include "sextant/localizer/tile_assembler.hpp"

namespace lz = sextant::localizer;
using Tile = sextant::occupancy_grid_t;

namespace {
struct Map {
  int w, h;
  std::vector<std::int8_t> cells;
};

Map random_map(int w, int h, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> v(-1, 100);
  Map m{w, h, {}};
  for (int i = 0; i < w * h; ++i) m.cells.push_back(static_cast<std::int8_t>(v(rng)));
  return m;
}

std::vector<Tile> tiles_of(const Map& m, int side, std::int64_t map_utime, bool zlib) {
  std::vector<Tile> out;
  const int cols = (m.w + side - 1) / side, rows = (m.h + side - 1) / side;
  for (int tr = 0; tr < rows; ++tr)
    for (int tc = 0; tc < cols; ++tc) {
      Tile t{};
      t.map_utime = map_utime;
      t.frame = "map";
      t.resolution = 0.05f;
      t.origin_x = -3.0;
      t.origin_y = 2.5;
      t.width = m.w;
      t.height = m.h;
      t.tile_col = tc * side;
      t.tile_row = tr * side;
      t.tile_width = std::min(side, m.w - t.tile_col);
      t.tile_height = std::min(side, m.h - t.tile_row);
      t.tile_index = tr * cols + tc;
      t.tile_count = rows * cols;
      std::vector<std::uint8_t> raw;
      for (int r = 0; r < t.tile_height; ++r)
        for (int c = 0; c < t.tile_width; ++c)
          raw.push_back(static_cast<std::uint8_t>(
              m.cells[static_cast<std::size_t>((t.tile_row + r) * m.w + t.tile_col + c)]));
      if (zlib) {
        uLongf n = compressBound(static_cast<uLong>(raw.size()));
        t.data.resize(n);
        EXPECT_EQ(compress2(t.data.data(), &n, raw.data(), static_cast<uLong>(raw.size()), 6),
                  Z_OK);
        t.data.resize(n);
        t.compression = Tile::COMPRESSION_ZLIB;
      } else {
        t.data = raw;
        t.compression = Tile::COMPRESSION_NONE;
      }
      t.data_size = static_cast<std::int32_t>(t.data.size());
      out.push_back(t);
    }
  return out;
}

void expect_equal(const lz::TileAssembler& a, const Map& m) {
  const auto& v = a.view();
  ASSERT_TRUE(v.valid());
  ASSERT_EQ(v.width, m.w);
  ASSERT_EQ(v.height, m.h);
  EXPECT_EQ(v.resolution, static_cast<double>(0.05f));
  EXPECT_EQ(v.origin_x, -3.0);
  EXPECT_EQ(v.origin_y, 2.5);
  EXPECT_TRUE(std::equal(m.cells.begin(), m.cells.end(), v.cells));
}
}  // namespace

TEST(LocalizerTiles, AssemblesShuffledTilesOfBothCompressionsWithoutAllocating) {
  for (bool zlib : {false, true}) {
    const Map m = random_map(203, 151, zlib ? 2 : 1);  // tiles at the edges are partial
    auto tiles = tiles_of(m, 64, 42, zlib);
    std::mt19937_64 rng(5);
    std::shuffle(tiles.begin(), tiles.end(), rng);
    lz::TileAssembler a(300 * 300, 64);
    sextant::AllocationScope scope;
    for (std::size_t i = 0; i < tiles.size(); ++i) {
      const lz::TileResult r = a.add(tiles[i]);
      ASSERT_EQ(r, i + 1 == tiles.size() ? lz::TileResult::kComplete : lz::TileResult::kPartial)
          << a.error();
      if (i == 2) {
        ASSERT_EQ(a.add(tiles[1]), lz::TileResult::kPartial);  // duplicate: no double count
      }
    }
    EXPECT_EQ(scope.count(), 0u);
    expect_equal(a, m);
    EXPECT_EQ(a.completed_map_utime(), 42);
    EXPECT_EQ(a.add(tiles[0]), lz::TileResult::kAlreadyComplete);  // re-published unchanged map
    EXPECT_EQ(a.counters().versions_completed, 1u);
  }
}

TEST(LocalizerTiles, ANewerVersionReplacesAPartialOne) {
  const Map m1 = random_map(100, 80, 3), m2 = random_map(100, 80, 4);
  const auto t1 = tiles_of(m1, 32, 1, true), t2 = tiles_of(m2, 32, 2, true);
  lz::TileAssembler a(100 * 80, 64);
  for (std::size_t i = 0; i + 1 < t1.size(); ++i) ASSERT_EQ(a.add(t1[i]), lz::TileResult::kPartial);
  for (std::size_t i = 0; i < t2.size(); ++i) (void)a.add(t2[i]);
  expect_equal(a, m2);
  EXPECT_EQ(a.counters().versions_abandoned, 1u);
  // The last tile of version 1 arriving late starts version 1 again (it is a different version).
  EXPECT_EQ(a.add(t1.back()), lz::TileResult::kPartial);
  EXPECT_FALSE(a.view().valid());
}

TEST(LocalizerTiles, RejectsBadTilesNamingTheField) {
  const Map m = random_map(100, 80, 6);
  const auto good = tiles_of(m, 32, 1, true);
  lz::TileAssembler a(100 * 80, 64);
  auto expect_reject = [&](Tile t, const char* what) {
    EXPECT_EQ(a.add(t), lz::TileResult::kRejected) << what;
    EXPECT_NE(a.error().find(what), std::string_view::npos) << a.error();
  };
  Tile t = good[0];
  t.width = 101;  // 101 x 80 > max_cells
  expect_reject(t, "exceeds map_max_cells");
  t = good[0];
  t.resolution = 0.0f;
  expect_reject(t, "resolution");
  t = good[0];
  t.origin_theta = 0.1;
  expect_reject(t, "origin_theta");
  t = good[0];
  t.tile_count = 65;
  expect_reject(t, "tile_count");
  t = good[0];
  t.tile_index = -1;
  expect_reject(t, "tile_index");
  t = good[0];
  t.tile_col = 90;
  expect_reject(t, "outside the 100 x 80 map");
  t = good[0];
  t.compression = 7;
  expect_reject(t, "compression");
  t = good[0];
  t.data.resize(t.data.size() / 2);
  t.data_size = static_cast<int>(t.data.size());
  expect_reject(t, "inflate");
  t = good[0];
  t.data.push_back(0);
  t.data_size += 1;
  expect_reject(t, "inflate");  // trailing bytes
  auto raw = tiles_of(m, 32, 1, false);
  t = raw[0];
  t.data.pop_back();
  t.data_size -= 1;
  expect_reject(t, "data_size");
  t = raw[0];
  t.data[5] = static_cast<std::uint8_t>(101);
  expect_reject(t, "outside {-1} U [0, 100]");
  EXPECT_EQ(a.counters().versions_too_large, 1u);
  EXPECT_EQ(a.counters().tiles_rejected, 11u);
  // Tiles that do not cover the map: all indices present but cells missing.
  auto holes = tiles_of(m, 32, 9, false);
  for (auto& h : holes) h.tile_count = 2;
  holes.resize(2);
  holes[1].tile_index = 1;
  EXPECT_EQ(a.add(holes[0]), lz::TileResult::kPartial);
  EXPECT_EQ(a.add(holes[1]), lz::TileResult::kRejected);
  // After all that, the good tiles still assemble.
  for (const auto& g : good) (void)a.add(g);
  expect_equal(a, m);
}
