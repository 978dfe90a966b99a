#pragma once
// StatusBoard: the latest sextant::daemon_status_t of every daemon on a status channel, with
// what one message alone does not say: input/output rates (from two consecutive reports),
// restarts (a new pid or a smaller uptime under the same name) and staleness (no report for
// `stale_after` seconds of the caller's clock). No LCM here: the caller feeds payloads.
//
// Rates use the daemon's own clock: (messages[k] - messages[k-1]) / (uptime[k] - uptime[k-1])
// in messages per second, so network jitter does not move them. One process per daemon name is
// assumed (two processes with one name would count as restarts).
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <sextant/daemon_status_t.hpp>
#include <string>
#include <vector>

namespace sextant::monitor {

struct ChannelRow {
  std::string channel;
  bool input = true;
  std::optional<double> rate;  // [msg/s]; empty until two reports of one process
  std::int64_t messages = 0, dropped = 0, decode_errors = 0, bytes = 0;
  std::int64_t queue_lost = 0, stamp_gaps = 0;  // inputs: lost before the handler
};

struct DaemonRow {
  std::string name;
  std::string state;  // starting, running, degraded, stopping, state-N, or stale
  bool stale = false;
  double age = 0.0;  // [s] since the last report was received
  const daemon_status_t* last = nullptr;
  int restarts = 0;        // restarts seen while watching
  std::int64_t drops = 0;  // sum of `dropped` over inputs
  std::int64_t decode_errors = 0;
  std::int64_t lost = 0;  // sum of queue_lost + stamp_gaps over inputs
  std::vector<ChannelRow> channels;
};

class StatusBoard {
 public:
  explicit StatusBoard(double stale_after = 2.5) : stale_after_(stale_after) {}

  // Decodes one payload received at `now` [s, any monotonic clock]. A payload that does not
  // decode as daemon_status_t (or has an empty name) is counted in bad_messages(), nothing else.
  bool ingest(const void* data, std::size_t size, double now);

  // Rows sorted by name, as of `now`.
  [[nodiscard]] std::vector<DaemonRow> rows(double now) const;
  [[nodiscard]] std::int64_t bad_messages() const { return bad_; }
  [[nodiscard]] std::size_t daemons() const { return entries_.size(); }

  // A fixed-width table, each line cut at `width` columns (0 = no limit), '\n' after each.
  [[nodiscard]] std::string table(double now, std::size_t width) const;
  // One JSON object (no newline): {"bad_messages":N,"daemons":[{...}, ...]}.
  [[nodiscard]] std::string json(double now) const;
  // One block per daemon: a header line, one line per channel (messages, dropped, decode
  // errors, queue_lost, stamp_gaps) and a line with latency p50/p99/max, steady-state
  // allocations and, when `cpu_seconds(pid)` is finite (a daemon on this host), its CPU time
  // as a share of one core over its uptime.
  [[nodiscard]] std::string report(double now, double (*cpu_seconds)(int pid)) const;

 private:
  struct Entry {
    daemon_status_t last;
    double received = 0.0;
    int restarts = 0;
    std::map<std::string, double> rate;  // key: "i:" / "o:" + channel
  };
  double stale_after_;
  std::int64_t bad_ = 0;
  std::map<std::string, Entry> entries_;
};

// True when the channel count of an encoded daemon_status_t fits in its `size` bytes. The
// generated decoder resizes `channels` to that count before reading them, so ingest() checks
// it first: a corrupted count cannot make the monitor allocate gigabytes.
[[nodiscard]] bool channel_count_fits(const void* data, std::size_t size);

// `s` as a JSON string literal: quotes, backslash and control characters escaped, invalid UTF-8
// bytes replaced by U+FFFD.
[[nodiscard]] std::string json_string(const std::string& s);

}  // namespace sextant::monitor
