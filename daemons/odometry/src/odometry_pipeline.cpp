#include "sextant/odometry/odometry_pipeline.hpp"

#include <charconv>
#include <cstdio>

namespace sextant::odometry {

namespace wo = wheel_odometry;

void to_message(const wo::OdometryState& s, sextant::odometry2d_t& out) noexcept {
  out.utime = s.utime;
  out.x = s.x;
  out.y = s.y;
  out.theta = s.theta;
  out.v = s.v;
  out.omega = s.omega;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.cov[3 * r + c] = s.cov(r, c);
}

OdometryPipeline::OdometryPipeline(const OdometryConfig& config)
    : config_(config), core_(config.core) {
  out_.frame = config_.odom_frame;
  out_.child_frame = config_.base_frame;
}

void OdometryPipeline::attach(runtime::Daemon& daemon) {
  daemon_ = &daemon;
  odom_pub_ = daemon.publisher<sextant::odometry2d_t>(config_.odom_out);
  daemon.subscribe<sextant::wheel_ticks_t>(
      config_.ticks_in, [this](const sextant::wheel_ticks_t& m) { return on_ticks(m); });
  if (config_.use_imu)
    daemon.subscribe<sextant::imu_rates_t>(
        config_.imu_in, [this](const sextant::imu_rates_t& m) { return on_imu(m); });
  daemon.set_detail([this](std::string& out) { detail(out); });
  // A clock step the runtime confirmed on the ticks or the gyro (runtime/time_guard.hpp).
  daemon.on_time_jump([this](const runtime::TimeJump& j) {
    if (j.channel == config_.ticks_in || (config_.use_imu && j.channel == config_.imu_in))
      core_.restart_time();
  });
}

runtime::Outcome OdometryPipeline::on_ticks(const sextant::wheel_ticks_t& m) {
  const wo::TickResult r = core_.step_ticks(m.utime, m.left, m.right, m.counter_bits);
  if (r == wo::TickResult::kHeld) return runtime::Outcome::kProcessed;  // decided by the next
  if (r != wo::TickResult::kInitialized && r != wo::TickResult::kIntegrated &&
      r != wo::TickResult::kReanchored)
    return runtime::Outcome::kDropped;
  to_message(core_.state(), out_);
  odom_pub_.publish(out_);
  if (daemon_ != nullptr) daemon_->set_state(sextant::daemon_status_t::STATE_RUNNING);
  return runtime::Outcome::kProcessed;
}

runtime::Outcome OdometryPipeline::on_imu(const sextant::imu_rates_t& m) {
  return core_.add_gyro(m.utime, m.gyro[2]) == wo::GyroResult::kAccepted
             ? runtime::Outcome::kProcessed
             : runtime::Outcome::kDropped;
}

void OdometryPipeline::detail(std::string& out) const {
  const wo::WheelOdometryCounters& n = core_.counters();
  auto kv = [&out](const char* key, std::int64_t v) {
    char buf[24];
    const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
    out += key;
    out += '=';
    out.append(buf, end);
    out += ' ';
  };
  kv("ticks", n.ticks);
  kv("steps", n.steps);
  kv("steps_with_gyro", n.steps_with_gyro);
  kv("rejected_time", n.rejected_time);
  kv("rejected_counter", n.rejected_counter);
  kv("rejected_jump", n.rejected_jump);
  kv("reanchors", n.reanchors);
  kv("held", n.held);
  kv("confirmed_accelerations", n.confirmed_accelerations);
  kv("gyro", n.gyro);
  kv("gyro_rejected_nonfinite", n.gyro_rejected_nonfinite);
  kv("gyro_rejected_spike", n.gyro_rejected_spike);
  kv("gyro_rejected_time", n.gyro_rejected_time);
  kv("bias_updates", n.bias_updates);
  char buf[48];
  const int len = std::snprintf(buf, sizeof buf, "gyro_bias=%.6g", core_.gyro_bias());
  if (len > 0) out.append(buf, static_cast<std::size_t>(len));
}

}  // namespace sextant::odometry
