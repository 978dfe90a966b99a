#pragma once
// Pre-decode structural check of LCM payloads, so that a garbled payload with a valid
// fingerprint can never crash or bloat a daemon.
//
// Why: LCM 1.3's generated decoders resize a vector to the array count read from the wire
// *before* checking that the payload holds that many elements, and compute the byte count in
// `int` (sizeof(T) * count overflows for count >= 2^31 / sizeof(T)). One flipped bit in a count
// field therefore means a multi-GiB allocation (kept as capacity by a reused message) or an
// out-of-bounds read. The check below walks the wire format (LCM type specification: big-endian
// scalars, strings as int32 length incl. NUL + bytes, arrays without per-element headers) and
// accepts a payload only if every count is >= 0, every string length is in [1, remaining] with
// its one NUL as the last byte, and the walk ends exactly at the payload's end. It allocates
// nothing.
//
// Layout language, one token per field in .lcm order, separated by spaces:
//   i8 i16 i32 i64 f32 f64 bool byte   scalars (bool and byte are 1 byte)
//   str                                 string
//   i32:n                               an int32 remembered as count `n` (any name)
//   T[3] T[n] T[n][3]                   arrays of T with literal or count dimensions
//   {...}[n]                            an array of a nested struct given inline
// The layouts of the sextant lcmtypes are generated from the .lcm files (WireLayout
// specialisations, one per type); the tests check each against real encodings, and
// Daemon::subscribe() checks it against the encoding of a value-initialised message. Types
// without a layout are decoded without the pre-check.
#include <string_view>

#include "sextant/runtime/lcm_types.inc"  // class declarations of every sextant lcmtype

namespace sextant::runtime {

// Bytes the payload's fields occupy after the 8-byte fingerprint, walked per `layout`, plus 8;
// -1 if the payload does not fit the layout (a count < 0, a string length outside
// [1, remaining], a string whose NUL is not its last byte, or fewer bytes than the fields need) or
// the layout itself is malformed.
[[nodiscard]] long wire_walk(std::string_view layout, const void* data, long size) noexcept;

// True if `size` bytes at `data` are exactly one message of `layout` (after the fingerprint).
[[nodiscard]] inline bool wire_ok(std::string_view layout, const void* data, long size) noexcept {
  return wire_walk(layout, data, size) == size;
}

// The layout of an lcm-gen type; nullptr = unknown (no pre-check).
template <class Msg>
struct WireLayout {
  static constexpr const char* value = nullptr;
};

#define SEXTANT_WIRE_LAYOUT(type, text)        \
  template <>                                  \
  struct WireLayout<sextant::type> {           \
    static constexpr const char* value = text; \
  }

// Generated from lcmtypes/*.lcm at build time (cmake/lcm_wire_tables.cmake).
#include "sextant/runtime/wire_layouts.inc"

#undef SEXTANT_WIRE_LAYOUT

}  // namespace sextant::runtime
