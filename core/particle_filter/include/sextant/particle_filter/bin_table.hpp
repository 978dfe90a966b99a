#pragma once
// A fixed-capacity open-addressing hash table of occupied pose-space bins, for KLD-sampling
// (count of non-empty bins k) and for clustering particles. Sized at construction; insert never
// allocates; clear() touches only the slots used since the last clear.
#include <cstdint>
#include <vector>

namespace sextant::particle_filter {

// floor(v) as a bin coordinate without the libm call; non-finite or huge values go to bin 0
// (they only merge into one bin, they cannot corrupt the table).
[[nodiscard]] inline std::int64_t bin_index(double v) noexcept {
  if (!(v > -1e15 && v < 1e15)) return 0;
  const auto i = static_cast<std::int64_t>(v);
  return i - (v < static_cast<double>(i) ? 1 : 0);
}

class BinTable {
 public:
  // capacity: maximum distinct bins (e.g. the particle capacity); slots = next pow2 >= 2*capacity.
  explicit BinTable(std::size_t capacity);

  // Index [0, size()) of the bin with `key`, inserting it; -1 when the table is full.
  [[nodiscard]] std::int32_t insert(std::uint64_t key) noexcept;
  // Index of `key` or -1.
  [[nodiscard]] std::int32_t find(std::uint64_t key) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return used_; }
  [[nodiscard]] std::uint64_t key(std::size_t index) const noexcept {
    return keys_by_index_[index];
  }
  void clear() noexcept;

  // Packs integer bin coordinates (each must fit in 21 bits signed) into a key.
  [[nodiscard]] static std::uint64_t pack(std::int64_t a, std::int64_t b, std::int64_t c) noexcept {
    constexpr std::int64_t kOffset = 1 << 20;
    constexpr std::uint64_t kMask = (1u << 21) - 1u;
    return ((static_cast<std::uint64_t>(a + kOffset) & kMask) << 42) |
           ((static_cast<std::uint64_t>(b + kOffset) & kMask) << 21) |
           (static_cast<std::uint64_t>(c + kOffset) & kMask);
  }

 private:
  std::size_t capacity_;
  std::size_t mask_;
  std::vector<std::uint64_t> slot_keys_;  // kEmpty when unused
  std::vector<std::int32_t> slot_index_;
  std::vector<std::uint64_t> keys_by_index_;
  std::vector<std::uint32_t> used_slots_;
  std::size_t used_ = 0;
};

}  // namespace sextant::particle_filter
