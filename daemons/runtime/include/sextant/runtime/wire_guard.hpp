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
// accepts a payload only if every count is >= 0, every string length is in [1, remaining], and
// the walk ends exactly at the payload's end. It allocates nothing.
//
// Layout language, one token per field in .lcm order, separated by spaces:
//   i8 i16 i32 i64 f32 f64 bool byte   scalars (bool and byte are 1 byte)
//   str                                 string
//   i32:n                               an int32 remembered as count `n` (any name)
//   T[3] T[n] T[n][3]                   arrays of T with literal or count dimensions
//   {...}[n]                            an array of a nested struct given inline
// The layouts of the sextant lcmtypes are given below (WireLayout specialisations); the tests
// check each against real encodings, and Daemon::subscribe() checks it against the encoding of
// a value-initialised message. Types without a layout are decoded without the pre-check.
#include <string_view>

namespace sextant {
class ball_detection_t;
class ball_detections_t;
class channel_stats_t;
class daemon_status_t;
class image_t;
class imu_rates_t;
class laser_scan_t;
class occupancy_grid_t;
class octomap_t;
class odometry2d_t;
class particle_set_t;
class point_cloud_t;
class pose2d_t;
class pose3d_t;
class scan_registration_t;
class track_state_t;
class wheel_ticks_t;
}  // namespace sextant

namespace sextant::runtime {

// Bytes the payload's fields occupy after the 8-byte fingerprint, walked per `layout`, plus 8;
// -1 if the payload does not fit the layout (a count < 0, a string length outside
// [1, remaining], or fewer bytes than the fields need) or the layout itself is malformed.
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

#define SEXTANT_WIRE_LAYOUT(type, text)          \
  template <>                                    \
  struct WireLayout<sextant::type> {             \
    static constexpr const char* value = text;   \
  }

// Transcribed from lcmtypes/*.lcm (field order and types).
SEXTANT_WIRE_LAYOUT(ball_detection_t, "f32 f32 f32 f32 f32");
SEXTANT_WIRE_LAYOUT(ball_detections_t, "i64 str i32 i32 i32:n {f32 f32 f32 f32 f32}[n]");
SEXTANT_WIRE_LAYOUT(channel_stats_t, "str bool i64 i64 i64 i64 i64 i64");
SEXTANT_WIRE_LAYOUT(daemon_status_t,
                    "i64 str i32 f64 i8 i32:n {str bool i64 i64 i64 i64 i64 i64}[n] "
                    "i64 f64 f64 f64 i64 str str");
SEXTANT_WIRE_LAYOUT(image_t, "i64 str i32 i32 i32 i8 i32:n byte[n]");
SEXTANT_WIRE_LAYOUT(imu_rates_t, "i64 str f64[3] bool f64[3]");
SEXTANT_WIRE_LAYOUT(laser_scan_t, "i64 str f32 f32 f32 f32 i32:n f32[n] i32:m f32[m]");
SEXTANT_WIRE_LAYOUT(occupancy_grid_t,
                    "i64 i64 str f32 f64 f64 f64 i32 i32 i32 i32 i32 i32 i32 i32 i8 i32:n byte[n]");
SEXTANT_WIRE_LAYOUT(octomap_t, "i64 str f64 bool i32:n byte[n]");
SEXTANT_WIRE_LAYOUT(odometry2d_t, "i64 str str f64 f64 f64 f64 f64 f64[9]");
SEXTANT_WIRE_LAYOUT(particle_set_t, "i64 str i32 i32:n f32[n] f32[n] f32[n] f32[n]");
SEXTANT_WIRE_LAYOUT(point_cloud_t, "i64 str i32:n f32[n][3] i32:m f32[m]");
SEXTANT_WIRE_LAYOUT(pose2d_t, "i64 str str f64 f64 f64 f64[9]");
SEXTANT_WIRE_LAYOUT(pose3d_t, "i64 str str f64[3] f64[4] f64[36]");
SEXTANT_WIRE_LAYOUT(scan_registration_t,
                    "i64 i64 str i8 f64[3] f64[4] f64[36] i8 bool i32 i32 f32 f32");
SEXTANT_WIRE_LAYOUT(track_state_t,
                    "i64 str str i32 i8 i32 i32 f64[4] f64[16] f64 f64 f64[2] f64[4] i8");
SEXTANT_WIRE_LAYOUT(wheel_ticks_t, "i64 str i64 i64 i8");

#undef SEXTANT_WIRE_LAYOUT

}  // namespace sextant::runtime
