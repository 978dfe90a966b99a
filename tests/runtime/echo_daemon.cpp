#include "echo_daemon.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace sextant::runtime::testing {

EchoDaemon::EchoDaemon() : daemon_("echo", params_) {}

std::optional<int> EchoDaemon::configure(int argc, const char* const* argv) {
  params_.add_channel("scan_in", "input laser scans", &cfg_.scan_in);
  params_.add_channel("scan_out", "echoed scans", &cfg_.scan_out);
  params_.add_channel("checkpoint_channel", "periodic checkpoint poses", &cfg_.checkpoint_channel);
  params_.add("scale", "factor applied to finite ranges", &cfg_.scale, 0.0, 100.0);
  params_.add("save_period", "[s] checkpoint period", &cfg_.save_period, 0.01, 3600.0);
  params_.add("max_beams", "largest scan accepted [beams]", &cfg_.max_beams, 1, 1 << 20);
  params_.add("shutdown_marker", "file written by the shutdown hook", &cfg_.shutdown_marker);
  params_.add("throw_on_empty", "handler throws on an empty scan", &cfg_.throw_on_empty);
  params_.add("work_us", "[us] busy-wait per scan (simulated processing cost)", &cfg_.work_us, 0,
              1000000);
  daemon_.set_description(
      "Test daemon: republishes laser scans with finite ranges multiplied by 'scale'.");
  if (auto rc = daemon_.configure(argc, argv, [&]() -> std::string {
        return cfg_.scan_in == cfg_.scan_out ? "scan_out: must differ from scan_in" : "";
      }))
    return rc;

  out_.ranges.reserve(static_cast<std::size_t>(cfg_.max_beams));
  out_.intensities.reserve(static_cast<std::size_t>(cfg_.max_beams));
  out_.frame.reserve(64);
  scan_pub_ = daemon_.publisher<sextant::laser_scan_t>(cfg_.scan_out);
  checkpoint_pub_ = daemon_.publisher<sextant::pose2d_t>(cfg_.checkpoint_channel);
  checkpoint_.frame = "map";
  checkpoint_.child_frame = "base_link";

  daemon_.subscribe<sextant::laser_scan_t>(
      cfg_.scan_in,
      [this](const sextant::laser_scan_t& scan) -> Outcome {
        if (scan.nranges == 0 && cfg_.throw_on_empty) throw std::runtime_error("empty scan");
        if (scan.nranges > cfg_.max_beams) return Outcome::kDropped;
        for (float r : scan.ranges)
          if (std::isnan(r)) return Outcome::kDropped;
        if (cfg_.work_us > 0) {
          const auto until =
              std::chrono::steady_clock::now() + std::chrono::microseconds(cfg_.work_us);
          while (std::chrono::steady_clock::now() < until) {
          }
        }
        out_ = scan;  // copy-assignment reuses out_'s capacity
        const float k = static_cast<float>(cfg_.scale);
        for (float& r : out_.ranges)
          if (std::isfinite(r)) r *= k;
        scan_pub_.publish(out_);
        ++echoed_;
        return Outcome::kProcessed;
      },
      [this](sextant::laser_scan_t& in) {
        in.ranges.reserve(static_cast<std::size_t>(cfg_.max_beams));
        in.intensities.reserve(static_cast<std::size_t>(cfg_.max_beams));
        in.frame.reserve(64);
      });
  daemon_.every(cfg_.save_period, [this](std::int64_t now_utime) {
    checkpoint_.utime = now_utime;
    checkpoint_.x = static_cast<double>(echoed_);
    checkpoint_pub_.publish(checkpoint_);
    ++checkpoints_;
  });
  daemon_.on_shutdown([this] {
    if (!cfg_.shutdown_marker.empty()) {
      std::ofstream(cfg_.shutdown_marker) << "echoed=" << echoed_ << "\n";
    }
  });
  daemon_.set_detail([this](std::string& d) {
    d += "echoed=";
    d += std::to_string(echoed_);
  });
  return std::nullopt;
}

int echo_daemon_main(int argc, const char* const* argv) {
  EchoDaemon echo;
  if (auto rc = echo.configure(argc, argv)) return *rc;
  return echo.daemon().run();
}

}  // namespace sextant::runtime::testing
