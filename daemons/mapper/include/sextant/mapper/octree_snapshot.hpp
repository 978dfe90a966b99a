#pragma once
// Snapshots of the 3D map: <dir>/map3d.ot (OcTree::write, full log-odds: lossless, what a
// restart restores) and <dir>/map3d.bt (OcTree::writeBinaryConst, free/occupied only: what
// octovis and OctoMap's tools open). Both written atomically (write-then-rename).
#include <octomap/OcTree.h>

#include <memory>
#include <string>

namespace sextant::mapper {

// "" or an error naming the file. `buffer` is reused between calls.
[[nodiscard]] std::string save_octree_snapshot(const std::string& dir, const octomap::OcTree& tree,
                                               std::string& buffer);
// Reads <dir>/map3d.ot (else map3d.bt) into `out`. "" when loaded, "absent" when neither file
// exists, else an error naming the file (then `out` is untouched).
[[nodiscard]] std::string load_octree_snapshot(const std::string& dir, std::unique_ptr<octomap::OcTree>& out);
// The .bt payload of `tree` (what octomap_t carries with binary = true) into `out`.
void serialize_octree_binary(const octomap::OcTree& tree, std::string& out);

}  // namespace sextant::mapper
