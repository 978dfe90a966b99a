#include "sextant/localizer/odometry_gate.hpp"

#include <algorithm>
#include <cmath>

namespace sextant::localizer {

namespace pf = sextant::particle_filter;

std::string OdometryGateConfig::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!positive(max_speed)) return "gate_max_speed: must be finite and > 0";
  if (!positive(max_accel)) return "gate_max_accel: must be finite and > 0";
  if (!positive(max_turn_rate)) return "gate_max_turn_rate: must be finite and > 0";
  if (!non_negative(slack_xy)) return "gate_slack_xy: must be finite and >= 0";
  if (!non_negative(slack_theta)) return "gate_slack_theta: must be finite and >= 0";
  if (!positive(max_abs_xy)) return "gate_max_abs_xy: must be finite and > 0";
  if (!positive(max_abs_theta)) return "gate_max_abs_theta: must be finite and > 0";
  return "";
}

bool OdometryGate::plausible(std::int64_t t_xy, std::int64_t t_theta, const pf::Pose2& p0,
                             double v0, std::int64_t t1, const pf::Pose2& p1) const noexcept {
  const double dt = static_cast<double>(t1 - t_xy) * 1e-6;
  const double dt_theta = static_cast<double>(t1 - t_theta) * 1e-6;
  const double d = std::hypot(p1.x - p0.x, p1.y - p0.y);
  const double reach =
      std::min(config_.max_speed * dt, v0 * dt + 0.5 * config_.max_accel * dt * dt);
  const double turn = std::abs(pf::wrap_angle(p1.theta - p0.theta));
  return d <= reach + config_.slack_xy &&
         turn <= config_.max_turn_rate * dt_theta + config_.slack_theta;
}

GateResult OdometryGate::check(std::int64_t utime, const pf::Pose2& raw,
                               pf::Pose2& corrected) noexcept {
  if (!config_.enabled) {
    corrected = raw;
    ++counters_.accepted;
    return GateResult::kAccepted;
  }
  if (std::abs(raw.x) > config_.max_abs_xy || std::abs(raw.y) > config_.max_abs_xy ||
      std::abs(raw.theta) > config_.max_abs_theta) {
    ++counters_.rejected;
    ++counters_.absurd;
    return GateResult::kRejected;
  }
  auto accept = [&](const pf::Pose2& from, std::int64_t from_xy_utime) {
    corrected = pf::compose(offset_, raw);
    // A position (heading) repeated exactly, odometry that froze (MIT CSAIL's scan odometry
    // holds its position for up to ~1 s while the heading still moves), keeps the time it first
    // appeared, so the motion that catches up after the freeze is bounded over the whole interval.
    const bool same_xy = have_last_ && raw.x == from.x && raw.y == from.y;
    const bool same_theta = have_last_ && raw.theta == from.theta;
    if (!same_xy) {
      const double dt = static_cast<double>(utime - from_xy_utime) * 1e-6;
      last_speed_ =
          dt > 0.0 ? std::min(config_.max_speed, std::hypot(raw.x - from.x, raw.y - from.y) / dt)
                   : 0.0;
      last_xy_utime_ = utime;
    }
    if (!same_theta) last_theta_utime_ = utime;
    last_raw_ = raw;
    last_corrected_ = corrected;
    have_last_ = true;
    have_pending_ = false;
  };
  if (!have_last_) {
    accept(raw, utime);
    last_speed_ = 0.0;
    ++counters_.accepted;
    return GateResult::kAccepted;
  }
  if (plausible(last_xy_utime_, last_theta_utime_, last_raw_, last_speed_, utime, raw)) {
    accept(last_raw_, last_xy_utime_);
    ++counters_.accepted;
    return GateResult::kAccepted;
  }
  if (have_pending_ &&
      plausible(pending_utime_, pending_utime_, pending_raw_, config_.max_speed, utime, raw)) {
    // The jump persisted: the rejected sample stands where the last accepted one was.
    offset_ = pf::compose(last_corrected_, pf::between(pending_raw_, pf::Pose2{}));
    have_last_ = false;  // the pending sample is the new base: no repeat test against it
    accept(pending_raw_, pending_utime_);
    have_last_ = true;
    ++counters_.rebased;
    return GateResult::kRebased;
  }
  pending_raw_ = raw;
  pending_utime_ = utime;
  have_pending_ = true;
  ++counters_.rejected;
  return GateResult::kRejected;
}

}  // namespace sextant::localizer
