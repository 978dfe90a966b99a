#include "sextant/runtime/array_sizes.hpp"

#include <cstddef>
#include <cstdint>
#include <sextant/point_cloud_t.hpp>
#include <utility>
#include <vector>

namespace sextant::runtime {

void DecodePool<sextant::point_cloud_t>::before_decode(sextant::point_cloud_t& m, const void* data,
                                                       int size) noexcept {
  // Layout (lcmtypes/point_cloud_t.lcm): 8-byte fingerprint, int64 utime, string frame (int32
  // length including the NUL, then the bytes), int32 npoints; all big-endian.
  const auto* b = static_cast<const std::uint8_t*>(data);
  auto be32 = [&](std::size_t at) {
    return static_cast<std::int32_t>(
        static_cast<std::uint32_t>(b[at]) << 24 | static_cast<std::uint32_t>(b[at + 1]) << 16 |
        static_cast<std::uint32_t>(b[at + 2]) << 8 | static_cast<std::uint32_t>(b[at + 3]));
  };
  const std::size_t n = size < 0 ? 0 : static_cast<std::size_t>(size);
  if (b == nullptr || n < 24) return;
  const std::int32_t len = be32(16);
  if (len < 0 || static_cast<std::size_t>(len) > n - 24) return;
  const std::int32_t want = be32(20 + static_cast<std::size_t>(len));
  if (want < 0) return;
  const auto w = static_cast<std::size_t>(want);
  try {
    while (m.points.size() > w) {
      spare.push_back(std::move(m.points.back()));  // amortised: capacity stays once grown
      m.points.pop_back();                          // a moved-from vector frees nothing
    }
    while (m.points.size() < w && !spare.empty()) {
      m.points.push_back(std::move(spare.back()));
      spare.pop_back();
    }
  } catch (...) {
    // Out of memory while growing the spare list: decode() then simply allocates as before.
  }
}

}  // namespace sextant::runtime
