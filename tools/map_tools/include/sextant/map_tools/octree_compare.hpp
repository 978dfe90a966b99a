#pragma once
// Leaf-by-leaf comparison of two OctoMap OcTrees at the finest level (both trees are copied
// and expanded, so pruned and unpruned trees of the same map compare equal).
#include <octomap/OcTree.h>

#include <cstdint>

namespace sextant::map_tools {

struct OctreeComparison {
  bool same_resolution = false;
  // Voxels (finest level) by state in A x state in B.
  std::uint64_t both_free = 0, both_occupied = 0;
  std::uint64_t a_free_b_occupied = 0, a_occupied_b_free = 0;
  std::uint64_t only_a = 0, only_b = 0;  // known in one tree, unknown in the other
  // Voxels known in both whose log-odds differ by more than `tolerance`.
  std::uint64_t log_odds_mismatch = 0;
  float max_log_odds_difference = 0.0f;

  [[nodiscard]] std::uint64_t known_either() const noexcept {
    return both_free + both_occupied + a_free_b_occupied + a_occupied_b_free + only_a + only_b;
  }
  // Fraction of voxels known in either tree with the same state (free/occupied) in both.
  [[nodiscard]] double agreement() const noexcept {
    const std::uint64_t k = known_either();
    return k == 0 ? 1.0 : static_cast<double>(both_free + both_occupied) / static_cast<double>(k);
  }
  // Same voxels known, same state, log-odds within tolerance.
  [[nodiscard]] bool identical() const noexcept {
    return same_resolution && only_a == 0 && only_b == 0 && a_free_b_occupied == 0 &&
           a_occupied_b_free == 0 && log_odds_mismatch == 0;
  }
};

// Occupancy state by each tree's own threshold (isNodeOccupied).
[[nodiscard]] OctreeComparison compare_octrees(const octomap::OcTree& a, const octomap::OcTree& b,
                                               float log_odds_tolerance = 0.0f);

}  // namespace sextant::map_tools
