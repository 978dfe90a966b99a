// kd-tree and voxel filter against brute-force oracles on seeded random clouds.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/icp/kd_tree.hpp"
#include "sextant/icp/voxel_filter.hpp"

namespace sextant::icp {
namespace {

template <int D>
std::vector<Vec<D>> random_cloud(std::size_t n, std::mt19937_64& rng, double dup_fraction) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::uniform_real_distribution<double> c(0.0, 1.0);
  std::vector<Vec<D>> pts;
  for (std::size_t i = 0; i < n; ++i) {
    if (!pts.empty() && c(rng) < dup_fraction) {
      pts.push_back(pts[static_cast<std::size_t>(c(rng) * static_cast<double>(pts.size()))]);
      continue;
    }
    Vec<D> p;
    for (int d = 0; d < D; ++d) p[d] = u(rng);
    pts.push_back(p);
  }
  return pts;
}

template <int D>
void check_against_brute_force(std::size_t leaf) {
  std::mt19937_64 rng(42 + leaf);
  const auto pts = random_cloud<D>(2000, rng, 0.1);
  KdTree<D> tree(pts.size(), leaf);
  ASSERT_TRUE(tree.build(pts));
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  std::array<Neighbor, KdTree<D>::kMaxK> out{};
  for (int q = 0; q < 500; ++q) {
    Vec<D> x;
    for (int d = 0; d < D; ++d) x[d] = u(rng);
    std::vector<double> d2(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) d2[i] = (pts[i] - x).squaredNorm();
    std::vector<double> sorted = d2;
    std::sort(sorted.begin(), sorted.end());
    // Unbounded and radius-limited nearest.
    const Neighbor nn = tree.nearest(x, std::numeric_limits<double>::infinity());
    ASSERT_GE(nn.index, 0);
    EXPECT_DOUBLE_EQ(nn.distance2, sorted[0]);
    EXPECT_DOUBLE_EQ(d2[static_cast<std::size_t>(nn.index)], sorted[0]);
    const double radius2 = 0.25;
    const Neighbor nr = tree.nearest(x, radius2);
    if (sorted[0] < radius2) {
      EXPECT_DOUBLE_EQ(nr.distance2, sorted[0]);
    } else {
      EXPECT_EQ(nr.index, -1);
    }
    // Seeded with a random candidate (near or far, inside or outside the gate, or invalid):
    // still the exact nearest within the gate.
    const auto hint =
        static_cast<std::int32_t>(q % 7 == 0 ? -1 : (q * 7919) % static_cast<int>(pts.size() + 3));
    const Neighbor nh = tree.nearest(x, radius2, hint);
    if (sorted[0] < radius2) {
      EXPECT_DOUBLE_EQ(nh.distance2, sorted[0]) << "hint " << hint;
      EXPECT_DOUBLE_EQ(d2[static_cast<std::size_t>(nh.index)], sorted[0]);
    } else {
      EXPECT_EQ(nh.index, -1) << "hint " << hint;
    }
    const Neighbor nhu = tree.nearest(x, std::numeric_limits<double>::infinity(), nn.index);
    EXPECT_DOUBLE_EQ(nhu.distance2, sorted[0]);
    // Radius-bounded k-nearest seeded with two hints (sometimes equal, invalid or outside the
    // radius): the exact k nearest inside the radius, each point once.
    const std::size_t kr = 1 + static_cast<std::size_t>(q % 5);
    const auto hint_b =
        static_cast<std::int32_t>(q % 3 == 0 ? hint : (q * 31) % static_cast<int>(pts.size()));
    const std::size_t inside = static_cast<std::size_t>(
        std::lower_bound(sorted.begin(), sorted.end(), radius2) - sorted.begin());
    const std::size_t got_r = tree.knn(x, kr, radius2, out, hint, hint_b);
    ASSERT_EQ(got_r, std::min(kr, inside)) << "hints " << hint << " " << hint_b;
    for (std::size_t i = 0; i < got_r; ++i) {
      EXPECT_DOUBLE_EQ(out[i].distance2, sorted[i]) << "rank " << i;
      EXPECT_DOUBLE_EQ(d2[static_cast<std::size_t>(out[i].index)], sorted[i]);
      for (std::size_t j = 0; j < i; ++j) EXPECT_NE(out[i].index, out[j].index);
    }
    const std::size_t k = 1 + static_cast<std::size_t>(q % 20);
    const std::size_t got = tree.knn(x, k, out);
    ASSERT_EQ(got, k);
    for (std::size_t i = 0; i < k; ++i) {
      EXPECT_DOUBLE_EQ(out[i].distance2, sorted[i]) << "rank " << i;
      EXPECT_DOUBLE_EQ(d2[static_cast<std::size_t>(out[i].index)], sorted[i]);
    }
  }
}

TEST(IcpKdTree, NearestAndKnnMatchBruteForce2D) {
  check_against_brute_force<2>(1);
  check_against_brute_force<2>(10);
}
TEST(IcpKdTree, NearestAndKnnMatchBruteForce3D) {
  check_against_brute_force<3>(3);
  check_against_brute_force<3>(10);
}

TEST(IcpKdTree, CapacityAndEmpty) {
  KdTree<3> tree(4, 2);
  std::vector<Vec<3>> five(5, Vec<3>::Zero());
  EXPECT_FALSE(tree.build(five));
  EXPECT_EQ(tree.nearest(Vec<3>::Zero(), 1.0).index, -1);
  EXPECT_TRUE(tree.build({}));
  EXPECT_EQ(tree.nearest(Vec<3>::Zero(), 1.0).index, -1);
  // All-identical points (deep duplicate runs) still answer.
  std::vector<Vec<3>> same(4, Vec<3>(1, 2, 3));
  ASSERT_TRUE(tree.build(same));
  EXPECT_DOUBLE_EQ(tree.nearest(Vec<3>(1, 2, 4), 10.0).distance2, 1.0);
}

TEST(IcpKdTree, RebuildDoesNotAllocate) {
  std::mt19937_64 rng(7);
  const auto pts = random_cloud<3>(3000, rng, 0.0);
  KdTree<3> tree(pts.size(), 10);
  ASSERT_TRUE(tree.build(pts));
  AllocationScope scope;
  ASSERT_TRUE(tree.build(pts));
  std::array<Neighbor, 10> out{};
  (void)tree.knn(Vec<3>::Zero(), 10, out);
  (void)tree.nearest(Vec<3>::Ones(), 1.0);
  EXPECT_EQ(scope.count(), 0u);
}

template <int D>
void check_voxel_filter(double scale, double voxel) {
  std::mt19937_64 rng(11);
  auto pts = random_cloud<D>(5000, rng, 0.05);
  for (auto& p : pts) p *= scale;
  // Oracle: std::map from voxel key to sum and count.
  std::map<std::array<long long, D>, std::pair<Vec<D>, int>> cells;
  for (const auto& p : pts) {
    std::array<long long, D> key{};
    for (int d = 0; d < D; ++d)
      key[static_cast<std::size_t>(d)] = static_cast<long long>(std::floor(p[d] / voxel));
    auto [it, inserted] = cells.try_emplace(key, Vec<D>::Zero(), 0);
    it->second.first += p;
    it->second.second += 1;
  }
  VoxelFilter<D> filter(pts.size());
  std::vector<Vec<D>> out(pts.size());
  AllocationScope scope;
  const std::size_t n = filter.apply(pts, voxel, out);
  EXPECT_EQ(scope.count(), 0u);
  ASSERT_EQ(n, cells.size());
  std::size_t i = 0;
  for (const auto& [key, sc] : cells) {  // both are in lexicographic key order
    const Vec<D> mean = sc.first / sc.second;
    EXPECT_LT((out[i] - mean).norm(), 1e-12) << "voxel " << i;
    ++i;
  }
  EXPECT_EQ(filter.apply(pts, 0.0, out), pts.size());
  EXPECT_EQ(filter.apply(pts, voxel, std::span<Vec<D>>(out.data(), 10)), 0u);
}

TEST(IcpVoxelFilter, CentroidsMatchMapOracle2D) { check_voxel_filter<2>(1.0, 0.7); }
TEST(IcpVoxelFilter, CentroidsMatchMapOracle3D) { check_voxel_filter<3>(1.0, 0.7); }
// Extents beyond 2^(64/D - 1) voxels per axis take the unpacked (lexicographic) sort path.
TEST(IcpVoxelFilter, WideExtentUnpackedPath) {
  check_voxel_filter<2>(1e9, 1e-3);
  check_voxel_filter<3>(1e5, 1e-3);
}

}  // namespace
}  // namespace sextant::icp
