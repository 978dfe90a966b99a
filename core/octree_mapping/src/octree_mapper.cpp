#include "sextant/octree_mapping/octree_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sextant/octree_mapping/batch_update.hpp"

namespace sextant::octree_mapping {

struct OctreeMapper::ThreadScratch {
  explicit ThreadScratch(const OctreeConfig& c, int threads)
      : free_out(static_cast<std::size_t>(threads)),
        occ_out(static_cast<std::size_t>(threads)),
        free_set(c.expected_keys_per_cloud / static_cast<std::size_t>(threads) + 1024),
        occ_set(c.max_points / static_cast<std::size_t>(threads) + 1024) {
    const std::size_t t2 = static_cast<std::size_t>(threads) * static_cast<std::size_t>(threads);
    for (auto& v : free_out) v.reserve(2 * c.expected_keys_per_cloud / t2 + 1024);
    for (auto& v : occ_out) v.reserve(c.max_points / t2 + 1024);
  }
  octomap::KeyRay ray;  // OctoMap's preallocated per-thread ray buffer
  // Packed keys of this thread's rays (with repeats), split by the shard that dedups them.
  std::vector<std::vector<std::uint64_t>> free_out;
  std::vector<std::vector<std::uint64_t>> occ_out;
  KeyHashSet free_set;  // this worker's shard of the distinct free keys, occupied ones removed
  KeyHashSet occ_set;   // this worker's shard of the distinct occupied keys
  std::vector<std::uint64_t> free_codes;  // Morton codes of free_set, sorted
  std::vector<std::uint64_t> occ_codes;   // Morton codes of occ_set, sorted
  std::uint32_t max_range = 0;
  std::uint32_t skipped = 0;
};

namespace {
// Which worker deduplicates a key: high bits of the mixer (the hash tables use the low bits).
inline int shard_of(std::uint64_t key, int workers) noexcept {
  return static_cast<int>((mix_key(key) >> 40) % static_cast<std::uint64_t>(workers));
}
}  // namespace

OctreeMapper::OctreeMapper(const OctreeConfig& config)
    : config_(config), pool_(config.threads), endpoint_voxels_(config.max_points) {
  const std::string err = config.validate();
  if (!err.empty()) throw std::invalid_argument("OctreeConfig: " + err);
  tree_ = std::make_unique<octomap::OcTree>(config.resolution);
  tree_->setProbHit(config.prob_hit);
  tree_->setProbMiss(config.prob_miss);
  tree_->setClampingThresMin(config.clamp_min);
  tree_->setClampingThresMax(config.clamp_max);
  for (int t = 0; t < config.threads; ++t)
    scratch_.push_back(std::make_unique<ThreadScratch>(config, config.threads));
  world_points_.reserve(config.max_points);
}

OctreeMapper::~OctreeMapper() = default;

// Phase 1 (parallel): the rays of this worker's slice of world_points_, as computeUpdate does
// per point (same octomath float arithmetic, same computeRayKeys / coordToKeyChecked).
void OctreeMapper::compute_keys_job(void* self_ptr, int worker, int workers) {
  auto* self = static_cast<OctreeMapper*>(self_ptr);
  ThreadScratch& s = *self->scratch_[static_cast<std::size_t>(worker)];
  for (auto& v : s.free_out) v.clear();
  for (auto& v : s.occ_out) v.clear();
  s.max_range = 0;
  s.skipped = 0;
  const std::size_t n = self->world_points_.size();
  const std::size_t begin =
      n * static_cast<std::size_t>(worker) / static_cast<std::size_t>(workers);
  const std::size_t end =
      n * static_cast<std::size_t>(worker + 1) / static_cast<std::size_t>(workers);
  const octomap::OcTree& tree = *self->tree_;
  const octomap::point3d origin = self->origin_;
  const double maxrange = self->config_.max_range;
  // KeyRay holds at most maxSize keys; a ray crosses at most sqrt(3) * length / res + 4 voxels.
  const double max_len =
      (static_cast<double>(s.ray.sizeMax()) - 8.0) * tree.getResolution() / std::sqrt(3.0);
  for (std::size_t i = begin; i < end; ++i) {
    const octomap::point3d& p = self->world_points_[i];
    const double len = (p - origin).norm();
    if (maxrange < 0.0 || len <= maxrange) {
      if (len > max_len) {
        ++s.skipped;
        continue;
      }
      if (tree.computeRayKeys(origin, p, s.ray)) {
        for (const octomap::OcTreeKey& k : s.ray) {
          const std::uint64_t pk = pack_key(k);
          s.free_out[static_cast<std::size_t>(shard_of(pk, workers))].push_back(pk);
        }
      } else {
        ++s.skipped;
      }
      octomap::OcTreeKey key;
      if (tree.coordToKeyChecked(p, key)) {
        const std::uint64_t pk = pack_key(key);
        s.occ_out[static_cast<std::size_t>(shard_of(pk, workers))].push_back(pk);
      }
    } else {
      ++s.max_range;
      if (maxrange > max_len) {
        ++s.skipped;
        continue;
      }
      const octomap::point3d direction = (p - origin).normalized();
      const octomap::point3d new_end = origin + direction * static_cast<float>(maxrange);
      if (tree.computeRayKeys(origin, new_end, s.ray)) {
        for (const octomap::OcTreeKey& k : s.ray) {
          const std::uint64_t pk = pack_key(k);
          s.free_out[static_cast<std::size_t>(shard_of(pk, workers))].push_back(pk);
        }
      } else {
        ++s.skipped;
      }
    }
  }
}

// Phase 2 (parallel): worker w collects the distinct keys of its shard from all workers' lists;
// a key's free and occupied copies land in the same shard, so "occupied wins" (computeUpdate's
// set difference) is decided here too.
void OctreeMapper::dedup_job(void* self_ptr, int worker, int workers) {
  auto* self = static_cast<OctreeMapper*>(self_ptr);
  ThreadScratch& s = *self->scratch_[static_cast<std::size_t>(worker)];
  s.free_set.clear();
  s.occ_set.clear();
  const std::size_t w = static_cast<std::size_t>(worker);
  for (int t = 0; t < workers; ++t)
    for (std::uint64_t k : self->scratch_[static_cast<std::size_t>(t)]->occ_out[w])
      s.occ_set.insert(k);
  for (int t = 0; t < workers; ++t)
    for (std::uint64_t k : self->scratch_[static_cast<std::size_t>(t)]->free_out[w])
      if (!s.occ_set.contains(k)) s.free_set.insert(k);
  // Morton order for the batched tree update (batch_update.hpp).
  s.free_codes.clear();
  s.occ_codes.clear();
  for (std::uint64_t k : s.free_set.keys()) s.free_codes.push_back(morton_of_packed(k));
  for (std::uint64_t k : s.occ_set.keys()) s.occ_codes.push_back(morton_of_packed(k));
  std::sort(s.free_codes.begin(), s.free_codes.end());
  std::sort(s.occ_codes.begin(), s.occ_codes.end());
}

CloudStats OctreeMapper::insert_cloud(std::span<const Eigen::Vector3f> points_sensor,
                                      const Pose3& sensor_pose) {
  CloudStats st;
  const Eigen::Vector3d& t = sensor_pose.position;
  const Eigen::Quaterniond& q = sensor_pose.orientation;
  if (!t.allFinite() || !q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-3) {
    st.rejected = true;
    return st;
  }
  // Same single-precision pose and origin round trip as ScanNode insertion / graph2tree.
  const octomath::Pose6D frame(
      octomath::Vector3(static_cast<float>(t.x()), static_cast<float>(t.y()),
                        static_cast<float>(t.z())),
      octomath::Quaternion(static_cast<float>(q.w()), static_cast<float>(q.x()),
                           static_cast<float>(q.y()), static_cast<float>(q.z())));
  const octomap::point3d sensor_origin = frame.inv().transform(frame.trans());
  origin_ = frame.transform(sensor_origin);

  const bool fast = config_.mode == InsertMode::kFast;
  if (points_sensor.empty()) return st;
  world_points_.clear();
  endpoint_voxels_.clear();
  for (const Eigen::Vector3f& ps : points_sensor) {
    if (!ps.allFinite()) {
      ++st.points_invalid;
      continue;
    }
    const octomap::point3d p = frame.transform(octomap::point3d(ps.x(), ps.y(), ps.z()));
    if (!fast) {
      world_points_.push_back(p);
      continue;
    }
    // Voxel filter: one ray per endpoint voxel, to the first point that fell in it (keeping the
    // true ray geometry; OctoMap's discretize option casts to the voxel centre instead, which
    // was measured to agree less with the exact map).
    octomap::OcTreeKey key;
    if (!tree_->coordToKeyChecked(p, key)) {
      ++st.rays_skipped;
      continue;
    }
    if (endpoint_voxels_.insert(pack_key(key))) world_points_.push_back(p);
  }
  st.points_used = static_cast<std::uint32_t>(world_points_.size());

  pool_.run(&OctreeMapper::compute_keys_job, this);
  pool_.run(&OctreeMapper::dedup_job, this);

  // Phase 3 (serial, OcTree is single-writer): free keys, then occupied keys (the order
  // insertPointCloud uses; distinct keys, so the order among them does not change any leaf).
  const int workers = pool_.size();
  const float miss = tree_->getProbMissLog();
  const float hit = tree_->getProbHitLog();
  for (int w = 0; w < workers; ++w) {
    const ThreadScratch& s = *scratch_[static_cast<std::size_t>(w)];
    st.points_max_range += s.max_range;
    st.rays_skipped += s.skipped;
    st.free_keys += s.free_codes.size();
    st.occupied_keys += s.occ_codes.size();
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (int w = 0; w < workers; ++w) {
      const ThreadScratch& s = *scratch_[static_cast<std::size_t>(w)];
      std::span<const std::uint64_t> codes(pass == 0 ? s.free_codes : s.occ_codes);
      if (codes.empty()) continue;
      if (tree_->getRoot() == nullptr) {
        // An empty tree has no root to batch from: the first key goes through updateNode.
        tree_->updateNode(key_of_morton(codes.front()), pass == 1, true);
        codes = codes.subspan(1);
      }
      batch_update_sorted(*tree_, codes, pass == 0 ? miss : hit);
    }
  }
  dirty_ = true;
  return st;
}

void OctreeMapper::finalize() {
  if (!dirty_) return;
  tree_->updateInnerOccupancy();
  tree_->prune();
  dirty_ = false;
}

const octomap::OcTree& OctreeMapper::tree() {
  finalize();
  return *tree_;
}

bool OctreeMapper::reset_tree(std::unique_ptr<octomap::OcTree> tree) {
  if (!tree || std::abs(tree->getResolution() - config_.resolution) > 1e-12) return false;
  tree->setProbHit(config_.prob_hit);
  tree->setProbMiss(config_.prob_miss);
  tree->setClampingThresMin(config_.clamp_min);
  tree->setClampingThresMax(config_.clamp_max);
  tree_ = std::move(tree);
  dirty_ = false;
  return true;
}

}  // namespace sextant::octree_mapping
