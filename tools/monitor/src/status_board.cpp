#include "sextant/monitor/status_board.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

namespace sextant::monitor {
namespace {

std::string state_name(std::int8_t s) {
  switch (s) {
    case daemon_status_t::STATE_STARTING:
      return "starting";
    case daemon_status_t::STATE_RUNNING:
      return "running";
    case daemon_status_t::STATE_DEGRADED:
      return "degraded";
    case daemon_status_t::STATE_STOPPING:
      return "stopping";
    default:
      return "state-" + std::to_string(static_cast<int>(s));
  }
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// h:mm:ss; "-" for a value no daemon can have been up for (negative, NaN, over 10^9 s).
std::string hms(double s) {
  if (!(s >= 0.0 && s < 1e9)) return "-";
  const long t = static_cast<long>(s);
  char b[48];
  std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  return b;
}

std::string pad(std::string s, std::size_t w, bool right = false) {
  if (s.size() >= w) return s + " ";
  return right ? std::string(w - s.size(), ' ') + s + " "
               : s + std::string(w - s.size(), ' ') + " ";
}

// Cuts at `width` display columns, counting UTF-8 continuation bytes as no column.
std::string cut(const std::string& s, std::size_t width) {
  if (width == 0) return s;
  std::size_t cols = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80 && cols++ == width) return s.substr(0, i);
  }
  return s;
}

std::int32_t be32(const unsigned char* p) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(p[0]) << 24 |
                                   static_cast<std::uint32_t>(p[1]) << 16 |
                                   static_cast<std::uint32_t>(p[2]) << 8 | p[3]);
}

std::string json_number(double v) { return std::isfinite(v) ? fmt("%.6g", v) : "null"; }

}  // namespace

// The prefix of daemon_status_t (lcmtypes/daemon_status_t.lcm) is hash
// (8), utime (8), name (int32 length incl. NUL + bytes), pid (4), uptime (8), state (1), then
// nchannels (4); each channel_stats_t takes at least 54 bytes (an empty string is 5, boolean 1,
// six int64 48).
bool channel_count_fits(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  if (n < 20) return false;
  const std::int32_t name_len = be32(p + 16);
  if (name_len < 1 || static_cast<std::size_t>(name_len) > n - 20) return false;
  const std::size_t at = 20 + static_cast<std::size_t>(name_len) + 4 + 8 + 1;
  if (n < at + 4) return false;
  const std::int32_t count = be32(p + at);
  return count >= 0 && static_cast<std::size_t>(count) <= (n - at - 4) / 54;
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '"' || c == '\\') {
      o += '\\';
      o += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7F) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else if (c >= 0x80) {
      // A valid UTF-8 sequence passes through; anything else becomes U+FFFD.
      const std::size_t n = c >= 0xF0 && c <= 0xF4  ? 4
                            : c >= 0xE0             ? 3
                            : c >= 0xC2 && c < 0xE0 ? 2
                                                    : 0;
      bool ok = n != 0 && i + n <= s.size();
      for (std::size_t k = 1; ok && k < n; ++k)
        ok = (static_cast<unsigned char>(s[i + k]) & 0xC0) == 0x80;
      if (ok) {
        o.append(s, i, n);
        i += n;
        continue;
      }
      o += "\xEF\xBF\xBD";
    } else {
      o += static_cast<char>(c);
    }
    ++i;
  }
  return o + "\"";
}

bool StatusBoard::ingest(const void* data, std::size_t size, double now) {
  daemon_status_t m;
  bool ok = size <= static_cast<std::size_t>(INT32_MAX) && channel_count_fits(data, size);
  try {
    // A zero string length on the wire makes the generated decoder throw (length_error).
    ok = ok && m.decode(data, 0, static_cast<int>(size)) == static_cast<int>(size);
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok || m.name.empty()) {
    ++bad_;
    return false;
  }
  auto [it, fresh] = entries_.try_emplace(m.name);
  Entry& e = it->second;
  if (!fresh) {
    const daemon_status_t& p = e.last;
    if (m.pid != p.pid || m.uptime < p.uptime) {
      ++e.restarts;
      e.rate.clear();
    } else if (m.uptime > p.uptime) {
      const double dt = m.uptime - p.uptime;
      for (const auto& c : m.channels)
        for (const auto& q : p.channels)
          if (q.channel == c.channel && q.subscribed == c.subscribed)
            e.rate[(c.subscribed ? "i:" : "o:") + c.channel] =
                static_cast<double>(c.messages - q.messages) / dt;
    }
  }
  e.last = std::move(m);
  e.received = now;
  return true;
}

std::vector<DaemonRow> StatusBoard::rows(double now) const {
  std::vector<DaemonRow> out;
  for (const auto& [name, e] : entries_) {
    DaemonRow r;
    r.name = name;
    r.last = &e.last;
    r.age = now - e.received;
    r.stale = r.age > stale_after_;
    r.state = r.stale ? "stale" : state_name(e.last.state);
    r.restarts = e.restarts;
    for (const auto& c : e.last.channels) {
      ChannelRow cr;
      cr.channel = c.channel;
      cr.input = c.subscribed;
      cr.messages = c.messages;
      cr.dropped = c.dropped;
      cr.decode_errors = c.decode_errors;
      cr.bytes = c.bytes;
      cr.queue_lost = c.queue_lost;
      cr.stamp_gaps = c.stamp_gaps;
      if (auto f = e.rate.find((c.subscribed ? "i:" : "o:") + c.channel); f != e.rate.end())
        cr.rate = f->second;
      if (c.subscribed) {
        r.drops += c.dropped;
        r.decode_errors += c.decode_errors;
        r.lost += c.queue_lost + c.stamp_gaps;
      }
      r.channels.push_back(std::move(cr));
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::string StatusBoard::table(double now, std::size_t width) const {
  std::string t =
      cut(pad("DAEMON", 13) + pad("PID", 8, true) + pad("STATE", 9) + pad("UPTIME", 10, true) +
              pad("P50 ms", 8, true) + pad("P99 ms", 8, true) + pad("DROPS", 7, true) +
              pad("LOST", 7, true) + pad("ALLOC", 6, true) + pad("RESTARTS", 8, true) +
              pad("LAST ERROR", 32) + "INPUTS msg/s",
          width) +
      "\n";
  for (const auto& r : rows(now)) {
    const auto& m = *r.last;
    std::string inputs;
    for (const auto& c : r.channels) {
      if (!c.input) continue;
      if (!inputs.empty()) inputs += ' ';
      inputs += c.channel + ' ' + (c.rate ? fmt("%.1f", *c.rate) : std::string("-"));
    }
    if (inputs.empty()) inputs = "-";
    std::string line =
        pad(r.name, 13) + pad(std::to_string(m.pid), 8, true) + pad(r.state, 9) +
        pad(hms(m.uptime), 10, true) + pad(fmt("%.2f", m.latency_p50 / 1e3), 8, true) +
        pad(fmt("%.2f", m.latency_p99 / 1e3), 8, true) + pad(std::to_string(r.drops), 7, true) +
        pad(std::to_string(r.lost), 7, true) +
        pad(std::to_string(m.steady_state_allocations), 6, true) +
        pad(std::to_string(r.restarts), 8, true) +
        pad(m.last_error.empty() ? "-" : cut(m.last_error, 32), 32) + inputs;
    for (char& ch : line)
      if (ch == '\n' || ch == '\r' || ch == '\t') ch = ' ';
    t += cut(line, width) + "\n";
  }
  if (bad_ > 0) t += cut("undecodable status messages: " + std::to_string(bad_), width) + "\n";
  return t;
}

std::string StatusBoard::report(double now, double (*cpu_seconds)(int pid)) const {
  std::string t;
  for (const auto& r : rows(now)) {
    const auto& m = *r.last;
    t += "== " + r.name + "  pid " + std::to_string(m.pid) + "  " + r.state + "  uptime " +
         fmt("%.1f", m.uptime) + " s  processed " + std::to_string(m.processed) + "\n";
    t += pad("  channel", 22) + pad("dir", 4) + pad("messages", 10, true) +
         pad("dropped", 8, true) + pad("decode", 7, true) + pad("q_lost", 8, true) +
         pad("gaps", 6, true) + "\n";
    for (const auto& c : r.channels)
      t += pad("  " + c.channel, 22) + pad(c.input ? "in" : "out", 4) +
           pad(std::to_string(c.messages), 10, true) + pad(std::to_string(c.dropped), 8, true) +
           pad(std::to_string(c.decode_errors), 7, true) +
           pad(std::to_string(c.queue_lost), 8, true) + pad(std::to_string(c.stamp_gaps), 6, true) +
           "\n";
    t += "  latency p50 " + fmt("%.3f", m.latency_p50 / 1e3) + " ms  p99 " +
         fmt("%.3f", m.latency_p99 / 1e3) + " ms  max " + fmt("%.3f", m.latency_max / 1e3) +
         " ms  steady-state allocations " + std::to_string(m.steady_state_allocations);
    const double cpu = cpu_seconds != nullptr ? cpu_seconds(m.pid) : std::nan("");
    if (std::isfinite(cpu) && m.uptime > 0.0)
      t += "  cpu " + fmt("%.2f", cpu) + " s = " + fmt("%.2f", 100.0 * cpu / m.uptime) +
           " % of one core";
    t += "\n";
  }
  return t;
}

std::string StatusBoard::json(double now) const {
  std::string j = "{\"bad_messages\":" + std::to_string(bad_) + ",\"daemons\":[";
  bool first = true;
  for (const auto& r : rows(now)) {
    const auto& m = *r.last;
    if (!first) j += ',';
    first = false;
    j += "{\"name\":" + json_string(r.name) + ",\"pid\":" + std::to_string(m.pid) +
         ",\"state\":" + json_string(r.state) + ",\"stale\":" + (r.stale ? "true" : "false") +
         ",\"age_s\":" + json_number(r.age) + ",\"uptime_s\":" + json_number(m.uptime) +
         ",\"processed\":" + std::to_string(m.processed) +
         ",\"latency_p50_us\":" + json_number(m.latency_p50) +
         ",\"latency_p99_us\":" + json_number(m.latency_p99) +
         ",\"latency_max_us\":" + json_number(m.latency_max) +
         ",\"drops\":" + std::to_string(r.drops) +
         ",\"decode_errors\":" + std::to_string(r.decode_errors) +
         ",\"lost\":" + std::to_string(r.lost) +
         ",\"steady_state_allocations\":" + std::to_string(m.steady_state_allocations) +
         ",\"restarts\":" + std::to_string(r.restarts) +
         ",\"last_error\":" + json_string(m.last_error) + ",\"detail\":" + json_string(m.detail) +
         ",\"channels\":[";
    for (std::size_t i = 0; i < r.channels.size(); ++i) {
      const auto& c = r.channels[i];
      j += std::string(i ? "," : "") + "{\"channel\":" + json_string(c.channel) +
           ",\"input\":" + (c.input ? "true" : "false") +
           ",\"rate_hz\":" + (c.rate ? json_number(*c.rate) : "null") +
           ",\"messages\":" + std::to_string(c.messages) +
           ",\"dropped\":" + std::to_string(c.dropped) +
           ",\"decode_errors\":" + std::to_string(c.decode_errors) +
           ",\"queue_lost\":" + std::to_string(c.queue_lost) +
           ",\"stamp_gaps\":" + std::to_string(c.stamp_gaps) +
           ",\"bytes\":" + std::to_string(c.bytes) + "}";
    }
    j += "]}";
  }
  return j + "]}";
}

}  // namespace sextant::monitor
