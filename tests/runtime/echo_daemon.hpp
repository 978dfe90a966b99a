#pragma once
// A test-only daemon on the runtime: republishes laser scans with every finite range
// multiplied by `scale`, drops scans holding a NaN range (a content drop), publishes a
// "checkpoint" pose every `save_period` seconds (a time-driven timer, like the mapper's map
// save) and writes `shutdown_marker` from its shutdown hook. Used in-process by the tests and as
// the runtime_echo_daemon executable for the multi-process tests.
#include <cstdint>
#include <sextant/laser_scan_t.hpp>
#include <sextant/pose2d_t.hpp>
#include <sextant/runtime/daemon.hpp>
#include <string>

namespace sextant::runtime::testing {

struct EchoConfig {
  std::string scan_in = "LASER_SCAN";
  std::string scan_out = "LASER_SCAN_ECHO";
  std::string checkpoint_channel = "ECHO_CHECKPOINT";
  double scale = 2.0;           // makes outputs differ visibly from inputs
  double save_period = 0.5;     // [s]
  int max_beams = 4096;         // preallocation bound
  std::string shutdown_marker;  // file written by the shutdown hook ("" = none)
  bool throw_on_empty = false;  // a scan with nranges == 0 makes the handler throw
  int work_us = 0;              // [us] busy-wait per scan: a daemon slower than its input
};

class EchoDaemon {
 public:
  EchoDaemon();
  // As Daemon::configure().
  [[nodiscard]] std::optional<int> configure(int argc, const char* const* argv);
  [[nodiscard]] Daemon& daemon() { return daemon_; }
  [[nodiscard]] const EchoConfig& config() const { return cfg_; }
  [[nodiscard]] std::int64_t checkpoints() const { return checkpoints_; }
  [[nodiscard]] std::int64_t echoed() const { return echoed_; }

 private:
  EchoConfig cfg_;
  io::ParamTable params_;
  Daemon daemon_;
  // Value-initialised: lcm-gen leaves scalar members uninitialised, and an unset field would
  // make the output depend on stack/heap garbage.
  sextant::laser_scan_t out_{};
  sextant::pose2d_t checkpoint_{};
  Publisher<sextant::laser_scan_t> scan_pub_;
  Publisher<sextant::pose2d_t> checkpoint_pub_;
  std::int64_t echoed_ = 0;
  std::int64_t checkpoints_ = 0;
};

// main() of the runtime_echo_daemon executable.
int echo_daemon_main(int argc, const char* const* argv);

}  // namespace sextant::runtime::testing
