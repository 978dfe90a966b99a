#include "sextant/mapper/grid_snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sextant/io/map_crop.hpp>
#include <sextant/io/png_render.hpp>
#include <sextant/io/ros_map.hpp>

namespace sextant::mapper {
namespace {
map_io::GridMap header(const occupancy_grid::OccupancyGrid& g) {
  map_io::GridMap m;
  m.resolution = g.config().resolution;
  m.origin_x = g.config().origin_x;
  m.origin_y = g.config().origin_y;
  m.width = g.width();
  m.height = g.height();
  return m;
}
}  // namespace

std::string save_grid_snapshot(const std::string& dir, const occupancy_grid::OccupancyGrid& grid,
                               std::vector<std::int8_t>& scratch) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return dir + ": " + ec.message();
  map_io::GridMap m = header(grid);
  m.cells.swap(scratch);
  m.cells.resize(static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height));
  std::string err;
  if (!grid.export_occupancy(m.cells)) err = "export failed";
  map_io::RosMapWriteOptions raw;
  raw.mode = map_io::PixelMode::kRaw;
  if (err.empty()) err = map_io::write_ros_map(std::filesystem::path(dir) / "map.yaml", m, raw);
  if (err.empty()) err = map_io::write_ros_map(std::filesystem::path(dir) / "map_view.yaml", m);
  // The picture is for people: cropped to the mapped area (+1 m), as sextant-map-render does by
  // default; the PGM + YAML keep the whole grid, which a restart reloads.
  if (err.empty())
    err = map_io::write_map_png(std::filesystem::path(dir) / "map.png",
                                map_io::crop_map(m, map_io::known_cells_box(m, {}, 1.0)));
  m.cells.swap(scratch);
  return err;
}

std::string restore_grid_cells(const map_io::GridMap& m, const std::string& name,
                               occupancy_grid::OccupancyGrid& grid) {
  const map_io::GridMap h = header(grid);
  if (m.width != h.width || m.height != h.height || std::abs(m.resolution - h.resolution) > 1e-9 ||
      std::abs(m.origin_x - h.origin_x) > 1e-6 || std::abs(m.origin_y - h.origin_y) > 1e-6 ||
      m.cells.size() != static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height))
    return name + ": " + std::to_string(m.width) + "x" + std::to_string(m.height) + " cells of " +
           std::to_string(m.resolution) + " m at (" + std::to_string(m.origin_x) + ", " +
           std::to_string(m.origin_y) + "), the configured grid is " + std::to_string(h.width) +
           "x" + std::to_string(h.height) + " of " + std::to_string(h.resolution) + " m at (" +
           std::to_string(h.origin_x) + ", " + std::to_string(h.origin_y) + ")";
  grid.clear();
  for (int row = 0; row < m.height; ++row)
    for (int col = 0; col < m.width; ++col) {
      const std::int8_t v = m.at(col, row);
      if (v < 0) continue;
      // Percent back to log-odds (1% steps; 0 and 100 map to the clamping bounds).
      const double p = std::clamp(v / 100.0, 1e-4, 1.0 - 1e-4);
      const double l = std::log(p / (1.0 - p)) * occupancy_grid::kLogOddsScale;
      grid.set_raw_log_odds(
          col, row, static_cast<std::int16_t>(std::lround(std::clamp(l, -30000.0, 30000.0))));
    }
  return "";
}

map_io::GridMap grid_header(const occupancy_grid::OccupancyGrid& grid) { return header(grid); }

}  // namespace sextant::mapper
