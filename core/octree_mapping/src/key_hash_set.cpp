#include "sextant/octree_mapping/key_hash_set.hpp"

#include <algorithm>
#include <bit>

namespace sextant::octree_mapping {

KeyHashSet::KeyHashSet(std::size_t expected) {
  const std::size_t cap = std::bit_ceil(std::max<std::size_t>(16, expected * 2));
  table_.assign(cap, kEmpty);
  mask_ = cap - 1;
  used_slots_.reserve(expected);
  keys_.reserve(expected);
}

bool KeyHashSet::insert(std::uint64_t key) {
  if ((keys_.size() + 1) * 2 > table_.size()) grow();
  std::uint64_t i = mix_key(key) & mask_;
  while (true) {
    const std::uint64_t v = table_[i];
    if (v == key) return false;
    if (v == kEmpty) {
      table_[i] = key;
      used_slots_.push_back(static_cast<std::uint32_t>(i));
      keys_.push_back(key);
      return true;
    }
    i = (i + 1) & mask_;
  }
}

bool KeyHashSet::contains(std::uint64_t key) const noexcept {
  std::uint64_t i = mix_key(key) & mask_;
  while (true) {
    const std::uint64_t v = table_[i];
    if (v == key) return true;
    if (v == kEmpty) return false;
    i = (i + 1) & mask_;
  }
}

void KeyHashSet::clear() noexcept {
  if (used_slots_.size() * 4 > table_.size()) {
    std::fill(table_.begin(), table_.end(), kEmpty);
  } else {
    for (std::uint32_t s : used_slots_) table_[s] = kEmpty;
  }
  used_slots_.clear();
  keys_.clear();
}

void KeyHashSet::grow() {
  const std::size_t cap = table_.size() * 2;
  table_.assign(cap, kEmpty);
  mask_ = cap - 1;
  used_slots_.clear();
  for (std::uint64_t key : keys_) {
    std::uint64_t i = mix_key(key) & mask_;
    while (table_[i] != kEmpty) i = (i + 1) & mask_;
    table_[i] = key;
    used_slots_.push_back(static_cast<std::uint32_t>(i));
  }
}

}  // namespace sextant::octree_mapping
