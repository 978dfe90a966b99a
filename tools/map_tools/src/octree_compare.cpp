#include "sextant/map_tools/octree_compare.hpp"

#include <cmath>

namespace sextant::map_tools {

OctreeComparison compare_octrees(const octomap::OcTree& a_in, const octomap::OcTree& b_in,
                                 float tol) {
  OctreeComparison c;
  c.same_resolution = a_in.getResolution() == b_in.getResolution();
  if (!c.same_resolution) return c;
  octomap::OcTree a(a_in);
  octomap::OcTree b(b_in);
  a.expand();
  b.expand();
  for (auto it = a.begin_leafs(), end = a.end_leafs(); it != end; ++it) {
    const octomap::OcTreeNode* nb = b.search(it.getKey());
    const bool oa = a.isNodeOccupied(*it);
    if (nb == nullptr) {
      ++c.only_a;
      continue;
    }
    const bool ob = b.isNodeOccupied(nb);
    if (oa && ob)
      ++c.both_occupied;
    else if (!oa && !ob)
      ++c.both_free;
    else if (oa)
      ++c.a_occupied_b_free;
    else
      ++c.a_free_b_occupied;
    const float d = std::abs(it->getLogOdds() - nb->getLogOdds());
    if (d > tol) ++c.log_odds_mismatch;
    if (d > c.max_log_odds_difference) c.max_log_odds_difference = d;
  }
  for (auto it = b.begin_leafs(), end = b.end_leafs(); it != end; ++it) {
    if (a.search(it.getKey()) == nullptr) ++c.only_b;
  }
  return c;
}

}  // namespace sextant::map_tools
