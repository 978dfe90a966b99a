#pragma once
// Plausibility gate on odometry samples: a sample that moves the robot further or turns it more
// than its speed and acceleration limits allow since the last accepted sample is rejected and
// counted. One bad sample (a spike) is dropped and the next good one continues from the last
// accepted pose. When the odometry really jumped (the next sample is plausible from the rejected
// one, not from the last accepted one: an odometry reset or a teleported robot), the gate
// re-bases: poses after the jump are mapped by a rigid transform into the frame before it, so
// the filter sees no motion across the jump (corrected = offset (+) raw), and the measurement
// updates take care of the rest.
//
// Limits over a sample interval dt [s] from the last accepted sample (all configurable):
//   distance <= min(max_speed * dt, v_prev * dt + max_accel * dt^2 / 2) + slack_xy
//   |turn|   <= max_turn_rate * dt + slack_theta
// v_prev: the speed over the last accepted interval (<= max_speed). The slack absorbs stamp
// jitter (CARMEN odometry stamps come bunched: Intel has 0.12 m between two ODOM samples 0.9 ms
// apart). Exact repeats of a position or heading (odometry that froze) do not advance the start
// of the interval its bound is taken over.
// Defaults: nothing of the odometry of Intel, FR-079 and MIT CSAIL is rejected
// (OdometryGate.RealRadishOdometryIsNeverRejected), a 3 m jump at 10-50 Hz is.
// Coordinates beyond max_abs_xy or headings beyond max_abs_theta are rejected outright (a finite
// 1e300 is not a position). Frames: odometry (base_link in odom). No allocation, no LCM.
#include <cstdint>
#include <string>

#include "sextant/particle_filter/pose2.hpp"

namespace sextant::localizer {

struct OdometryGateConfig {
  bool enabled = true;
  double max_speed = 5.0;      // [m/s]
  double max_accel = 20.0;     // [m/s^2]
  double max_turn_rate = 6.0;  // [rad/s] ~340 deg/s
  double slack_xy = 0.25;      // [m] added to the distance bound (stamp jitter)
  double slack_theta = 0.3;    // [rad] added to the turn bound
  double max_abs_xy = 1e7;     // [m] |x|, |y| beyond this are absurd
  double max_abs_theta = 1e6;  // [rad] |theta| beyond this is absurd (unwrapped headings allowed)
  // "" or the offending field (gate_* as in the daemon's parameter table).
  [[nodiscard]] std::string validate() const;
};

enum class GateResult {
  kAccepted,  // plausible from the last accepted sample
  kRebased,   // plausible only from the last rejected one: the offset was re-based
  kRejected,  // implausible: not to be used
};

struct OdometryGateCounters {
  std::uint64_t accepted = 0, rebased = 0, rejected = 0, absurd = 0;  // absurd: part of rejected
};

class OdometryGate {
 public:
  explicit OdometryGate(const OdometryGateConfig& config) : config_(config) {}
  // `raw`: a finite pose, utime > the previous sample's (the caller drops the others). On
  // kAccepted / kRebased `corrected` receives the pose to give the filter.
  [[nodiscard]] GateResult check(std::int64_t utime, const particle_filter::Pose2& raw,
                                 particle_filter::Pose2& corrected) noexcept;
  // The transform from raw odometry into the corrected frame (identity until a re-base).
  [[nodiscard]] const particle_filter::Pose2& offset() const noexcept { return offset_; }
  [[nodiscard]] const OdometryGateCounters& counters() const noexcept { return counters_; }

 private:
  [[nodiscard]] bool plausible(std::int64_t t_xy, std::int64_t t_theta,
                               const particle_filter::Pose2& p0, double v0, std::int64_t t1,
                               const particle_filter::Pose2& p1) const noexcept;
  OdometryGateConfig config_;
  OdometryGateCounters counters_;
  particle_filter::Pose2 offset_;
  bool have_last_ = false, have_pending_ = false;
  // When last_raw_'s position / heading first appeared (repeats do not advance them).
  std::int64_t last_xy_utime_ = 0, last_theta_utime_ = 0, pending_utime_ = 0;
  particle_filter::Pose2 last_raw_, last_corrected_, pending_raw_;
  double last_speed_ = 0.0;  // [m/s] over the last accepted interval
};

}  // namespace sextant::localizer
