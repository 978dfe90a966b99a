#pragma once
// Batched leaf updates of an OcTree in Morton (Z-order) key order.
//
// OcTree::updateNode descends from the root for every key (a search() for the early abort plus
// the recursive update: ~2 x 16 levels). Keys sorted in Morton order share their path prefix
// with the previous key, so a stack of the current path lets each update descend only from
// the deepest common ancestor. Node creation / expansion follows updateNodeRecurs exactly
// (expand a pruned leaf, create a missing child otherwise) and leaf values are changed with
// updateNodeLogOdds (add + clamp), so every leaf sees the same update sequence as with
// updateNode. Inner nodes are left stale (as lazy_eval = true); finish with
// updateInnerOccupancy() + prune() to obtain the same tree as eager updateNode calls.
#include <octomap/OcTree.h>

#include <cstdint>
#include <span>

namespace sextant::octree_mapping {

// Morton code of a packed key (x | y << 16 | z << 32): level l (bit l of each coordinate)
// becomes bits 3l..3l+2 = x_l | y_l << 1 | z_l << 2, i.e. OctoMap's child index at that level.
[[nodiscard]] std::uint64_t morton_of_packed(std::uint64_t packed) noexcept;
// Inverse of morton_of_packed, as an OcTreeKey.
[[nodiscard]] octomap::OcTreeKey key_of_morton(std::uint64_t code) noexcept;

// Applies `log_odds_update` once to the leaf of every code in `codes`, which must be sorted
// ascending and distinct. The tree must have a root (insert one key with updateNode first).
void batch_update_sorted(octomap::OcTree& tree, std::span<const std::uint64_t> codes,
                         float log_odds_update);

}  // namespace sextant::octree_mapping
