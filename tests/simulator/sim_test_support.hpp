#pragma once
// Helpers shared by the simulator tests: an in-memory event sink and LCM log reading.
#include <lcm/lcm-cpp.hpp>
#include <sextant/laser_scan_t.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "sextant/sim/simulation.hpp"

namespace sim_test {

struct Event {
  std::int64_t utime;
  std::string channel;
  std::vector<std::uint8_t> payload;
};

class MemorySink final : public sextant::sim::EventSink {
 public:
  std::string write(std::int64_t utime, const std::string& channel,
                    const std::vector<std::uint8_t>& payload) override {
    events.push_back({utime, channel, payload});
    return "";
  }
  std::vector<Event> events;
};

inline std::vector<Event> read_log(const std::string& path) {
  std::vector<Event> out;
  lcm::LogFile log(path, "r");
  if (!log.good()) return out;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    const auto* p = static_cast<const std::uint8_t*>(ev->data);
    out.push_back({ev->timestamp, ev->channel, std::vector<std::uint8_t>(p, p + ev->datalen)});
  }
  return out;
}

// lcm-gen's C++ decode resizes arrays to the count it reads before checking that the payload
// holds them, and throws on a string length of 0 or below: a garbled count could ask for
// gigabytes. So counts are bounds-checked here first (laser_scan_t layout: fingerprint 8,
// utime 8, frame length 4 + bytes, 4 floats, nranges 4 + 4n, nintensities 4 + 4m), and any
// exception is a failed decode.
inline bool read_i32(const std::vector<std::uint8_t>& p, std::size_t at, std::int64_t& v) {
  if (at + 4 > p.size()) return false;
  v = static_cast<std::int32_t>((std::uint32_t{p[at]} << 24) | (std::uint32_t{p[at + 1]} << 16) |
                                (std::uint32_t{p[at + 2]} << 8) | std::uint32_t{p[at + 3]});
  return true;
}
inline bool scan_counts_fit(const std::vector<std::uint8_t>& p) {
  std::int64_t len = 0, n = 0, m = 0;
  std::size_t at = 16;
  if (!read_i32(p, at, len) || len < 1 || at + 4 + static_cast<std::size_t>(len) > p.size())
    return false;
  at += 4 + static_cast<std::size_t>(len) + 16;
  if (!read_i32(p, at, n) || n < 0 || at + 4 + 4 * static_cast<std::size_t>(n) > p.size())
    return false;
  at += 4 + 4 * static_cast<std::size_t>(n);
  if (!read_i32(p, at, m) || m < 0 || at + 4 + 4 * static_cast<std::size_t>(m) > p.size())
    return false;
  return true;
}

template <typename Msg>
bool decode(const Event& e, Msg& msg) {
  if constexpr (std::is_same_v<Msg, sextant::laser_scan_t>) {
    if (!scan_counts_fit(e.payload)) return false;
  }
  try {
    return msg.decode(e.payload.data(), 0, static_cast<int>(e.payload.size())) ==
           static_cast<int>(e.payload.size());
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace sim_test
