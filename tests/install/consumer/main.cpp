// Links the installed Sextant::occupancy_grid and the installed message headers: one beam along
// +x from the origin must leave the cells it crosses free and its end cell occupied, and a
// laser_scan_t must round-trip through its generated encoder. Built with CORE_ONLY (against a
// SEXTANT_CORE_ONLY install) it checks the grid alone.
#include <cstdio>
#include <sextant/occupancy_grid/occupancy_grid.hpp>
#ifndef SEXTANT_CONSUMER_CORE_ONLY
#include <sextant/laser_scan_t.hpp>
#endif
#include <vector>

int main() {
  sextant::occupancy_grid::GridConfig config;
  config.resolution = 0.1;
  config.origin_x = -5.0;
  config.origin_y = -5.0;
  config.width = 100;
  config.height = 100;
  if (!config.validate().empty()) return 1;
  sextant::occupancy_grid::OccupancyGrid grid(config);
  const std::vector<float> ranges{2.05f};
  sextant::occupancy_grid::ScanView scan;
  scan.ranges = ranges;
  scan.range_max = 30.0f;
  const auto stats = grid.insert_scan({0.0, 0.0, 0.0}, scan);
  int col = 0, row = 0;
  if (stats.beams_hit != 1 || !grid.world_to_cell(2.05, 0.0, col, row)) return 2;
  if (grid.state(col, row) != sextant::occupancy_grid::CellState::kOccupied) return 3;
  if (!grid.world_to_cell(1.0, 0.0, col, row) ||
      grid.state(col, row) != sextant::occupancy_grid::CellState::kFree)
    return 4;
#ifdef SEXTANT_CONSUMER_CORE_ONLY
  std::puts("consumer: Sextant::occupancy_grid works (core-only install)");
  return 0;
#else
  sextant::laser_scan_t msg{};  // value-initialised: generated types leave scalars unset
  msg.utime = 42;
  msg.nranges = 1;
  msg.ranges = ranges;
  std::vector<char> buf(static_cast<std::size_t>(msg.getEncodedSize()));
  if (msg.encode(buf.data(), 0, static_cast<int>(buf.size())) != static_cast<int>(buf.size()))
    return 5;
  sextant::laser_scan_t back{};
  if (back.decode(buf.data(), 0, static_cast<int>(buf.size())) < 0 || back.utime != 42 ||
      back.ranges != ranges)
    return 6;
  std::puts("consumer: Sextant::occupancy_grid and Sextant::lcmtypes work");
  return 0;
#endif
}
