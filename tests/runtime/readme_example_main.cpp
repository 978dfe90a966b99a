// The example daemon of daemons/runtime/README.md, compiled so that the README cannot rot.
// Republishes laser scans with ranges scaled by a factor.
#include <cmath>
#include <sextant/laser_scan_t.hpp>
#include <sextant/runtime/daemon.hpp>
#include <string>

namespace {
struct Config {
  std::string scan_in = "LASER_SCAN";          // input channel (tools/ log player default)
  std::string scan_out = "LASER_SCAN_SCALED";  // output channel
  double scale = 1.0;                          // identity by default
  int max_beams = 4096;                        // preallocation bound; 4x the densest lidar we log
  std::string validate() const {               // core-style validation naming the field
    return scan_in == scan_out ? "scan_out: must differ from scan_in" : "";
  }
};
}  // namespace

int main(int argc, char** argv) {
  Config cfg;  // declare before the table: it binds pointers
  sextant::io::ParamTable params;
  params.add_channel("scan_in", "input laser scans (sextant::laser_scan_t)", &cfg.scan_in);
  params.add_channel("scan_out", "scaled scans", &cfg.scan_out);
  params.add("scale", "factor applied to every range", &cfg.scale, 0.0, 100.0);
  params.add("max_beams", "largest scan expected [beams]", &cfg.max_beams, 1, 1 << 20);

  sextant::runtime::Daemon daemon("scan_scaler", params);
  if (auto rc = daemon.configure(argc, argv, [&] { return cfg.validate(); })) return *rc;

  sextant::laser_scan_t out{};  // reused output message (value-initialised)
  out.ranges.reserve(cfg.max_beams);
  auto pub = daemon.publisher<sextant::laser_scan_t>(cfg.scan_out);
  long scans = 0;

  daemon.subscribe<sextant::laser_scan_t>(
      cfg.scan_in, [&](const sextant::laser_scan_t& scan) -> sextant::runtime::Outcome {
        if (scan.nranges > cfg.max_beams) {
          daemon.report_error("scan larger than max_beams");
          return sextant::runtime::Outcome::kDropped;  // counted, never fatal
        }
        out = scan;  // copy-assign keeps out's capacity
        for (float& r : out.ranges) r = std::isfinite(r) ? r * float(cfg.scale) : r;
        pub.publish(out);
        ++scans;
        return sextant::runtime::Outcome::kProcessed;
      });
  daemon.set_detail([&](std::string& d) {
    d += "scans=";
    d += std::to_string(scans);
  });
  daemon.every(10.0, [&](int64_t /*now_utime*/) { /* e.g. periodic map save */ });
  daemon.on_shutdown([&] { /* final save: runs on SIGINT/SIGTERM and at end of replay */ });
  return daemon.run();  // 0 on SIGINT/SIGTERM or end of replay
}
