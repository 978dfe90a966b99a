#pragma once
// Open-addressing hash set of packed OcTreeKeys (x | y << 16 | z << 32), linear probing.
// Keeps the inserted keys in insertion order for deterministic iteration; clear() is
// O(inserted keys), not O(capacity). Grows (rehash, allocation) only past 50% load.
// OcTreeKey.h alone lacks its own includes, so octomap_types.h goes first.
// clang-format off
#include <octomap/octomap_types.h>
#include <octomap/OcTreeKey.h>
// clang-format on

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sextant::octree_mapping {

[[nodiscard]] inline std::uint64_t pack_key(const octomap::OcTreeKey& k) noexcept {
  return static_cast<std::uint64_t>(k[0]) | (static_cast<std::uint64_t>(k[1]) << 16) |
         (static_cast<std::uint64_t>(k[2]) << 32);
}
[[nodiscard]] inline octomap::OcTreeKey unpack_key(std::uint64_t p) noexcept {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(p & 0xFFFFu),
                            static_cast<octomap::key_type>((p >> 16) & 0xFFFFu),
                            static_cast<octomap::key_type>((p >> 32) & 0xFFFFu));
}
// 64-bit mixer (Steele, Lea, Flood 2014, "Fast splittable pseudorandom number generators",
// SplitMix64 finaliser) so neighbouring keys spread over the table.
[[nodiscard]] inline std::uint64_t mix_key(std::uint64_t x) noexcept {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

class KeyHashSet {
 public:
  explicit KeyHashSet(std::size_t expected = 1024);
  // True if `key` (packed) was not in the set.
  bool insert(std::uint64_t key);
  [[nodiscard]] bool contains(std::uint64_t key) const noexcept;
  void clear() noexcept;
  [[nodiscard]] const std::vector<std::uint64_t>& keys() const noexcept { return keys_; }
  [[nodiscard]] std::size_t size() const noexcept { return keys_.size(); }

 private:
  static constexpr std::uint64_t kEmpty = ~0ULL;  // never a packed key (bits 48..63 are 0)
  void grow();
  std::vector<std::uint64_t> table_;
  std::vector<std::uint32_t> used_slots_;
  std::vector<std::uint64_t> keys_;
  std::uint64_t mask_ = 0;
};

}  // namespace sextant::octree_mapping
