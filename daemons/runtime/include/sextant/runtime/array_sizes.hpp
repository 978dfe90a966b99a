#pragma once
// Makes every variable-length array of a decoded message exactly as long as its count field.
//
// Why: LCM 1.3's generated decode() resizes an array only when its count is non-zero
// (`if (this->n) { v.resize(n); ... }`), so a message object reused across decodes keeps the
// previous message's elements after a message with an empty array. Handlers that iterate
// `.size()` would then see stale data. Shrinking a vector never allocates, so this keeps the
// runtime's decode path allocation-free. Daemon::subscribe() calls it after every decode.

#include <vector>

#include "sextant/runtime/lcm_types.inc"  // class declarations of every sextant lcmtype

namespace sextant::runtime {

// Types without arrays (or without a specialisation) are left as decoded.
template <class Msg>
void fit_array_sizes(Msg&) noexcept {}

// One overload per type with variable-length arrays, generated from lcmtypes/*.lcm
// (cmake/lcm_wire_tables.cmake). Call only on a message that decoded successfully (counts >= 0,
// arrays at least that long).
#include "sextant/runtime/array_sizes.inc"

// Nested arrays. LCM 1.3 generates `float points[npoints][3]` as a vector of 3-float vectors,
// and its decode() resizes the outer vector to the count: a shorter message frees the inner
// vectors of the longer one before it, and the next longer message allocates them again (one
// allocation per point). A DecodePool keeps them: before each decode it moves inner vectors
// between the message and its spare list so that the outer vector already holds the incoming
// count (read from the payload, which wire_guard has checked), and decode's resizes change
// nothing. Types without nested arrays get the empty pool.
template <class Msg>
struct DecodePool {
  void before_decode(Msg&, const void*, int) noexcept {}
};

template <>
struct DecodePool<sextant::point_cloud_t> {
  std::vector<std::vector<float>> spare;  // inner vectors of earlier, longer clouds
  void before_decode(sextant::point_cloud_t& m, const void* data, int size) noexcept;
};

}  // namespace sextant::runtime
