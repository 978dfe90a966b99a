#pragma once
// Cell agreement of two 2D occupancy grids (sextant::map_io::GridMap, ROS values: -1 unknown,
// 0..100 occupancy). Cells of A are matched to B by their centre's world position (origin and
// resolution may differ; yaw must be 0 in both). State: unknown (-1), free (< threshold),
// occupied (>= threshold); threshold 50 by default (p = 0.5, as OctoMap / the mapper).
#include <cstdint>
#include <sextant/io/grid_map.hpp>
#include <string>

namespace sextant::map_tools {

struct GridComparison {
  std::uint64_t both_free = 0, both_occupied = 0;
  std::uint64_t a_free_b_occupied = 0, a_occupied_b_free = 0;
  std::uint64_t only_a = 0, only_b = 0;  // known in one, unknown (or outside) in the other
  [[nodiscard]] std::uint64_t known_either() const noexcept {
    return both_free + both_occupied + a_free_b_occupied + a_occupied_b_free + only_a + only_b;
  }
  [[nodiscard]] double agreement() const noexcept {
    const std::uint64_t k = known_either();
    return k == 0 ? 1.0 : static_cast<double>(both_free + both_occupied) / static_cast<double>(k);
  }
};

// "" on success, else why the maps cannot be compared (rotated grids).
[[nodiscard]] std::string compare_grids(const map_io::GridMap& a, const map_io::GridMap& b,
                                        GridComparison& out, int occupied_threshold = 50);

}  // namespace sextant::map_tools
