#include "sextant/particle_filter/bin_table.hpp"

namespace sextant::particle_filter {
namespace {
constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
// Fibonacci hashing spreads the packed coordinates over the slots.
std::size_t hash(std::uint64_t key) noexcept {
  return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20);
}
}  // namespace

BinTable::BinTable(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {
  std::size_t slots = 1;
  while (slots < 2 * capacity_) slots <<= 1;
  mask_ = slots - 1;
  slot_keys_.assign(slots, kEmpty);
  slot_index_.assign(slots, -1);
  keys_by_index_.resize(capacity_);
  used_slots_.resize(capacity_);
}

std::int32_t BinTable::insert(std::uint64_t key) noexcept {
  std::size_t s = hash(key) & mask_;
  while (slot_keys_[s] != kEmpty) {
    if (slot_keys_[s] == key) return slot_index_[s];
    s = (s + 1) & mask_;
  }
  if (used_ >= capacity_) return -1;
  slot_keys_[s] = key;
  slot_index_[s] = static_cast<std::int32_t>(used_);
  keys_by_index_[used_] = key;
  used_slots_[used_] = static_cast<std::uint32_t>(s);
  return static_cast<std::int32_t>(used_++);
}

std::int32_t BinTable::find(std::uint64_t key) const noexcept {
  std::size_t s = hash(key) & mask_;
  while (slot_keys_[s] != kEmpty) {
    if (slot_keys_[s] == key) return slot_index_[s];
    s = (s + 1) & mask_;
  }
  return -1;
}

void BinTable::clear() noexcept {
  for (std::size_t i = 0; i < used_; ++i) {
    slot_keys_[used_slots_[i]] = kEmpty;
    slot_index_[used_slots_[i]] = -1;
  }
  used_ = 0;
}

}  // namespace sextant::particle_filter
