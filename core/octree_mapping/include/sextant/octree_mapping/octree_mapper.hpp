#pragma once
// 3D occupancy mapping into an OctoMap OcTree from point clouds with a known sensor pose.
//
// Frames: points are in the sensor frame (x forward, y left, z up, as sextant::point_cloud_t);
// the pose maps sensor to map frame, p_map = R(q) p_sensor + t. Points are transformed in
// single precision with octomath::Pose6D exactly as OctoMap's ScanNode insertion and
// graph2tree do, so kExact reproduces their trees bit for bit.
// Update semantics = OcTree::insertPointCloud (Hornung et al. 2013, "OctoMap", Sec. III-B/C):
// free keys along every ray (end voxel excluded), occupied end voxels, each key once per
// cloud with occupied winning, then log-odds updates with clamping.
//
// The tree grows as the environment is explored (OctoMap allocates nodes), so unlike the 2D grid
// this mapper cannot be allocation-free; its own scratch buffers are sized at construction.
// Ownership: the mapper owns the tree; callers read it through tree() and write .bt / .ot with
// the OctoMap API (writeBinary / write). Not thread-safe (one caller), uses `threads` internally.
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "sextant/octree_mapping/key_hash_set.hpp"
#include "sextant/octree_mapping/octree_config.hpp"
#include "sextant/worker_pool/worker_pool.hpp"

namespace sextant::octree_mapping {

// Pose of the sensor in the map frame.
struct Pose3 {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // unit quaternion
};

struct CloudStats {
  bool rejected = false;               // bad pose (non-finite, non-unit quaternion), cloud skipped
  std::uint32_t points_used = 0;       // rays cast (after voxel filtering in kFast)
  std::uint32_t points_invalid = 0;    // non-finite points skipped
  std::uint32_t points_max_range = 0;  // beyond max_range: free up to it, no endpoint
  std::uint32_t rays_skipped = 0;      // outside the octree's key range or longer than KeyRay
  std::uint64_t free_keys = 0;         // distinct free voxels updated
  std::uint64_t occupied_keys = 0;     // distinct occupied voxels updated
};

class OctreeMapper {
 public:
  // Precondition: config.validate() == "" (throws std::invalid_argument otherwise).
  explicit OctreeMapper(const OctreeConfig& config);
  ~OctreeMapper();

  // Integrates one cloud. Never throws on bad data (skips and counts).
  [[nodiscard]] CloudStats insert_cloud(std::span<const Eigen::Vector3f> points_sensor,
                                        const Pose3& sensor_pose);

  // Brings inner nodes up to date (kFast defers them) and prunes; call before reading the tree
  // (tree() does it for you).
  void finalize();
  // The map, finalized.
  [[nodiscard]] const octomap::OcTree& tree();
  // Replaces the map (e.g. restored from a snapshot); must have the configured resolution.
  [[nodiscard]] bool reset_tree(std::unique_ptr<octomap::OcTree> tree);
  [[nodiscard]] const OctreeConfig& config() const noexcept { return config_; }

 private:
  struct ThreadScratch;
  static void compute_keys_job(void* self, int worker, int workers);
  static void dedup_job(void* self, int worker, int workers);

  OctreeConfig config_;
  std::unique_ptr<octomap::OcTree> tree_;
  WorkerPool pool_;
  std::vector<std::unique_ptr<ThreadScratch>> scratch_;
  std::vector<octomap::point3d> world_points_;  // transformed (and voxel-filtered) endpoints
  KeyHashSet endpoint_voxels_;                  // kFast voxel filter
  octomap::point3d origin_;
  bool dirty_ = false;  // kFast: inner nodes stale
};

}  // namespace sextant::octree_mapping
