#pragma once
// Snapshots of the 3D map: <dir>/map3d.ot (OcTree::write, full log-odds: lossless) and
// <dir>/map3d.bt (OcTree::writeBinaryConst, free/occupied only: what
// octovis and OctoMap's tools open). Both written atomically (write-then-rename). A restart
// restores verified_snapshot.hpp's copy, not these.
#include <octomap/OcTree.h>

#include <memory>
#include <string>

namespace sextant::mapper {

// "" or an error naming the file. `buffer` is reused between calls.
[[nodiscard]] std::string save_octree_snapshot(const std::string& dir, const octomap::OcTree& tree,
                                               std::string& buffer);
// The .bt payload of `tree` (what octomap_t carries with binary = true) into `out`.
void serialize_octree_binary(const octomap::OcTree& tree, std::string& out);

// Reads an OcTree from the bytes of a .ot file (OcTree::write: full log-odds) or a .bt file
// (OcTree::writeBinary: maximum-likelihood occupancy). Returns "" and sets `tree`, or an error
// and leaves `tree` as it was. The header's "data" line must end with a newline (the node stream
// starts after it). The node stream is walked here before OctoMap reads it: every
// node record must be present (OctoMap 1.9 keeps reading a truncated stream from bytes it never
// read), no node may lie deeper than the tree's 16 levels, no byte may follow the tree, and the
// header's size must be the number of nodes.
[[nodiscard]] std::string read_octree_ot(const std::string& bytes,
                                         std::unique_ptr<octomap::OcTree>& tree);
[[nodiscard]] std::string read_octree_bt(const std::string& bytes,
                                         std::unique_ptr<octomap::OcTree>& tree);

}  // namespace sextant::mapper
