#pragma once
// Configuration of the 3D OctoMap mapper.
#include <cstddef>
#include <cstdint>
#include <string>

namespace sextant::octree_mapping {

enum class InsertMode : std::uint8_t {
  // Same free / occupied key sets as OcTree::insertPointCloud (computeUpdate) and the same
  // per-key updates, so the tree equals OctoMap's leaf for leaf. Ray keys are computed on
  // `threads` threads and deduplicated in flat hash sets instead of std::unordered_set.
  kExact = 0,
  // kExact plus: endpoints voxel-filtered (one ray per endpoint voxel, to the first point in it)
  // and lazy inner-node updates (inner occupancy and pruning once per finalize() instead of
  // after every key). Same occupied voxels, fewer free ones (rays dropped); the agreement with
  // kExact is measured in tests/mapper_octree and tests/bench/mapper.
  kFast = 1,
};

struct OctreeConfig {
  // [m] leaf size. octomap_server's default `resolution` 0.05.
  double resolution = 0.05;
  // Sensor model: octomap_server defaults sensor_model/hit 0.7, /miss 0.4, /min 0.12, /max 0.97.
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamp_min = 0.12;
  double clamp_max = 0.97;
  // [m] points farther than this from the sensor mark free space up to it, no endpoint.
  // octomap_server's sensor_model/max_range default -1 = unlimited. Limit: a ray may cross at
  // most 100000 voxels (OctoMap's KeyRay capacity); longer rays are skipped and counted.
  double max_range = -1.0;
  InsertMode mode = InsertMode::kExact;
  // Threads computing ray keys (a fixed pool started at construction; 2 = this machine's cores).
  int threads = 2;
  // Capacity hints sized at construction (buffers grow only if a cloud exceeds them).
  std::size_t max_points = 131072;                 // points per cloud
  std::size_t expected_keys_per_cloud = 1u << 18;  // distinct free keys per cloud

  // "" when valid, else a message naming the first bad field.
  [[nodiscard]] std::string validate() const;
};

}  // namespace sextant::octree_mapping
