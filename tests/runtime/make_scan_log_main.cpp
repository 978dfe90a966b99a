// runtime_make_scan_log: writes a synthetic LCM event log of laser scans (for measuring the
// lockstep replay throughput of runtime_echo_daemon; see daemons/runtime/README.md).
//   runtime_make_scan_log OUT.lcm [SCANS=10000] [BEAMS=360] [RATE_HZ=40]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "runtime_test_support.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: %s OUT.lcm [SCANS=10000] [BEAMS=360] [RATE_HZ=40]\n", argv[0]);
    return argc < 2 ? 2 : 0;
  }
  const long scans = argc > 2 ? std::strtol(argv[2], nullptr, 10) : 10000;
  const int beams = argc > 3 ? static_cast<int>(std::strtol(argv[3], nullptr, 10)) : 360;
  const double rate = argc > 4 ? std::strtod(argv[4], nullptr) : 40.0;
  if (scans <= 0 || beams <= 0 || !(rate > 0.0)) {
    std::fprintf(stderr, "%s: SCANS, BEAMS and RATE_HZ must be positive\n", argv[0]);
    return 2;
  }
  lcm::LogFile log(argv[1], "w");
  if (!log.good()) {
    std::fprintf(stderr, "%s: cannot create '%s'\n", argv[0], argv[1]);
    return 1;
  }
  const auto period = static_cast<std::int64_t>(1e6 / rate);
  for (long i = 0; i < scans; ++i) {
    const std::int64_t t = 1'000'000'000'000'000 + i * period;
    const auto payload = sextant::runtime::testing::encode(
        sextant::runtime::testing::make_scan(beams, static_cast<std::uint64_t>(i), t));
    lcm::LogEvent ev{};
    ev.eventnum = i;
    ev.timestamp = t;
    ev.channel = "LASER_SCAN";
    ev.datalen = static_cast<std::int32_t>(payload.size());
    ev.data = const_cast<std::uint8_t*>(payload.data());
    if (log.writeEvent(&ev) != 0) {
      std::fprintf(stderr, "%s: write error on '%s'\n", argv[0], argv[1]);
      return 1;
    }
  }
  return 0;
}
