// 3D map files (daemons/mapper: read_octree_ot, what a restarted mapper restores after its
// checksums pass, and read_octree_bt): map3d.ot (AbstractOcTree::read) or map3d.bt
// (OcTree::readBinary), each behind the mapper's own walk of the header and node stream.
// Input: [selector][file bytes]; selector bit 0 clear: .ot, set: .bt.
// Checks: a tree that loads has a finite positive resolution and as many nodes as its size()
// says; written back (.ot) and read again, the same resolution (to the 6 digits OctoMap writes)
// and size.
#include <cmath>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>

#include "fuzz_support.hpp"
#include "sextant/mapper/octree_snapshot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::unique_ptr<octomap::OcTree> tree;
  const std::string err = (data[0] & 1) ? sextant::mapper::read_octree_bt(bytes, tree)
                                        : sextant::mapper::read_octree_ot(bytes, tree);
  if (!err.empty()) {
    SEXTANT_FUZZ_CHECK(tree == nullptr, "an error left a tree: " + err);
    return 0;
  }
  SEXTANT_FUZZ_CHECK(tree != nullptr, "loaded without a tree");
  const double res = tree->getResolution();
  SEXTANT_FUZZ_CHECK(std::isfinite(res) && res > 0, "resolution " + std::to_string(res));
  SEXTANT_FUZZ_CHECK(tree->calcNumNodes() == tree->size(),
                     "size() differs from the nodes it holds");

  std::ostringstream out(std::ios::binary);
  SEXTANT_FUZZ_CHECK(static_cast<bool>(tree->write(out)), "cannot write back a tree it loaded");
  std::unique_ptr<octomap::OcTree> back;
  const std::string rerr = sextant::mapper::read_octree_ot(out.str(), back);
  SEXTANT_FUZZ_CHECK(rerr.empty(), "cannot read a tree it wrote: " + rerr);
  // OcTree::write prints the resolution with the stream's default 6 significant digits.
  SEXTANT_FUZZ_CHECK(
      std::abs(back->getResolution() - res) <= 1e-5 * res && back->size() == tree->size(),
      "round trip changed the tree");
  return 0;
}
