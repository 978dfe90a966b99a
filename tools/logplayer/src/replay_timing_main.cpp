// sextant-replay-timing: subscribes to LCM and measures how far each message's receipt is from
// its schedule  t0 + (utime - utime0) / speed, where (t0, utime0) are the first message's
// receive time and utime. utime is read from the payload: every sextant type starts with
// int64_t utime right after the 8-byte fingerprint (big-endian, LCM encoding).
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <string>
#include <vector>

#include "sextant/io/params.hpp"
#include "sextant/logplayer/replay_clock.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct Sample {
  std::int64_t recv_ns;
  std::int64_t utime;
};

class Recorder {
 public:
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    const std::int64_t now = sextant::logplayer::monotonic_now_ns();
    ++per_channel[channel];
    if (rbuf->data_size < 16) {
      ++short_payloads;
      return;
    }
    const auto* p = static_cast<const std::uint8_t*>(rbuf->data) + 8;
    std::uint64_t u = 0;
    for (int i = 0; i < 8; ++i) u = (u << 8) | p[i];
    samples.push_back({now, static_cast<std::int64_t>(u)});
  }
  std::vector<Sample> samples;
  std::map<std::string, std::size_t> per_channel;
  std::size_t short_payloads = 0;
};

double pct(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  std::string url, channel = ".*";
  double speed = 1.0, idle_s = 3.0, max_s = 0.0;
  std::int64_t count = 0;
  bool realtime = false;
  sextant::io::ParamTable params;
  params.add("lcm_url", "LCM provider (\"\" = $LCM_DEFAULT_URL, else LCM's udpm default)", &url);
  params.add("channel", "channels to measure (LCM matches it as a regular expression)", &channel);
  params.add("speed", "the player's --speed; 0: only counts and rate", &speed, 0.0, 1e6);
  params.add("count", "stop after this many messages (0 = no limit)", &count, 0, INT64_MAX);
  params.add("idle", "stop after this many seconds without a message, once one came [s]", &idle_s,
             0.0, 86400.0);
  params.add("max_seconds", "stop after this long (0 = no limit) [s]", &max_s, 0.0, 1e7);
  params.add("realtime", "SCHED_FIFO, so the probe's own wake-ups do not add delay", &realtime);
  sextant::io::parse_command_line_or_exit(
      params, argc, argv, "sextant-replay-timing",
      "Measures receive time minus schedule t0 + (utime - utime0)/speed for every message\n"
      "(utime = the int64 after the fingerprint), then prints median/p99/max |error| and the\n"
      "message rate. Stops after --count messages, --idle seconds without messages (after the\n"
      "first), --max-seconds, or SIGINT.");
  if (realtime) {
    std::string why;
    if (!sextant::logplayer::request_realtime_priority(why))
      std::cerr << "sextant-replay-timing: " << why << "\n";
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "sextant-replay-timing: cannot open LCM provider '" << url << "'\n";
    return 1;
  }
  Recorder rec;
  rec.samples.reserve(1 << 20);
  lcm.subscribe(channel, &Recorder::on_message, &rec);
  std::cerr << "sextant-replay-timing: listening on '" << channel << "'\n";
  const std::int64_t start = sextant::logplayer::monotonic_now_ns();
  std::int64_t last = start;
  std::size_t seen = 0;
  while (!g_stop.load()) {
    int rc = lcm.handleTimeout(100);
    if (rc < 0) break;
    const std::int64_t now = sextant::logplayer::monotonic_now_ns();
    std::size_t total = rec.samples.size() + rec.short_payloads;
    if (total != seen) {
      seen = total;
      last = now;
    }
    if (count > 0 && static_cast<std::int64_t>(total) >= count) break;
    if (seen > 0 && static_cast<double>(now - last) * 1e-9 > idle_s) break;
    if (max_s > 0 && static_cast<double>(now - start) * 1e-9 > max_s) break;
  }
  const auto& s = rec.samples;
  std::printf("messages %zu", s.size() + rec.short_payloads);
  for (const auto& [name, n] : rec.per_channel) std::printf("  %s=%zu", name.c_str(), n);
  std::printf("\n");
  if (s.size() < 2) return s.empty() ? 1 : 0;
  const double span = static_cast<double>(s.back().recv_ns - s.front().recv_ns) * 1e-9;
  std::printf("receive span %.3f s, rate %.0f msg/s\n", span,
              static_cast<double>(s.size() - 1) / span);
  if (speed > 0) {
    std::vector<double> err_first, raw;
    err_first.reserve(s.size());
    raw.reserve(s.size());
    for (const auto& m : s) {
      double sched = static_cast<double>(m.utime - s.front().utime) * 1000.0 / speed;
      double e = static_cast<double>(m.recv_ns - s.front().recv_ns) - sched;
      raw.push_back(e);
      err_first.push_back(std::abs(e));
    }
    // Second view: against the median offset, which removes the first message's own latency.
    const double offset = pct(raw, 0.5);
    std::vector<double> err_median(raw.size());
    std::transform(raw.begin(), raw.end(), err_median.begin(),
                   [&](double e) { return std::abs(e - offset); });
    std::printf("|error| vs first message: median %.3f ms, p99 %.3f ms, max %.3f ms\n",
                pct(err_first, 0.5) / 1e6, pct(err_first, 0.99) / 1e6, pct(err_first, 1.0) / 1e6);
    std::printf(
        "|error| vs median offset: median %.3f ms, p99 %.3f ms, max %.3f ms (offset %.3f ms)\n",
        pct(err_median, 0.5) / 1e6, pct(err_median, 0.99) / 1e6, pct(err_median, 1.0) / 1e6,
        offset / 1e6);
  }
  return 0;
}
