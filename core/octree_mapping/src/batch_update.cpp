#include "sextant/octree_mapping/batch_update.hpp"

#include <bit>

namespace sextant::octree_mapping {
namespace {
// Spreads the 16 low bits of v to every third bit (bit i -> bit 3i).
inline std::uint64_t spread3(std::uint64_t v) noexcept {
  v &= 0xFFFFULL;
  v = (v | (v << 16)) & 0x0000FF0000FFULL;
  v = (v | (v << 8)) & 0x00F00F00F00FULL;
  v = (v | (v << 4)) & 0x0C30C30C30C3ULL;
  v = (v | (v << 2)) & 0x249249249249ULL;
  return v;
}
// Inverse of spread3: gathers every third bit.
inline std::uint64_t compact3(std::uint64_t v) noexcept {
  v &= 0x249249249249ULL;
  v = (v | (v >> 2)) & 0x0C30C30C30C3ULL;
  v = (v | (v >> 4)) & 0x00F00F00F00FULL;
  v = (v | (v >> 8)) & 0x0000FF0000FFULL;
  v = (v | (v >> 16)) & 0xFFFFULL;
  return v;
}
constexpr int kLevels = 16;  // OcTree tree_depth
}  // namespace

std::uint64_t morton_of_packed(std::uint64_t p) noexcept {
  return spread3(p) | (spread3(p >> 16) << 1) | (spread3(p >> 32) << 2);
}

octomap::OcTreeKey key_of_morton(std::uint64_t c) noexcept {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(compact3(c)),
                            static_cast<octomap::key_type>(compact3(c >> 1)),
                            static_cast<octomap::key_type>(compact3(c >> 2)));
}

void batch_update_sorted(octomap::OcTree& tree, std::span<const std::uint64_t> codes,
                         float update) {
  using Node = octomap::OcTreeNode;
  Node* path[kLevels + 1];
  path[0] = tree.getRoot();
  if (path[0] == nullptr) return;
  int valid = 0;  // path[0..valid] is the current path
  std::uint64_t prev = 0;
  bool first = true;
  for (const std::uint64_t code : codes) {
    int depth = 0;
    if (!first) {
      const std::uint64_t diff = code ^ prev;
      // Highest differing level; depths above it (towards the root) are shared.
      const int level = (63 - std::countl_zero(diff)) / 3;
      depth = kLevels - 1 - level;
      if (depth > valid) depth = valid;
    }
    first = false;
    prev = code;
    Node* node = path[depth];
    bool just_created = false;
    while (depth < kLevels) {
      const unsigned idx = static_cast<unsigned>((code >> (3 * (kLevels - 1 - depth))) & 7u);
      if (!tree.nodeChildExists(node, idx)) {
        // updateNodeRecurs: a node without children that was not just created is a pruned
        // leaf and gets expanded (children inherit its value); otherwise create the child.
        if (!tree.nodeHasChildren(node) && !just_created) {
          tree.expandNode(node);
          just_created = false;
        } else {
          tree.createNodeChild(node, idx);
          just_created = true;
        }
      } else {
        just_created = false;
      }
      node = tree.getNodeChild(node, idx);
      ++depth;
      path[depth] = node;
    }
    valid = kLevels;
    tree.updateNodeLogOdds(node, update);
  }
}

}  // namespace sextant::octree_mapping
