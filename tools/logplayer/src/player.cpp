#include "sextant/logplayer/player.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sextant/logplayer/replay_clock.hpp"
#include "sextant/logplayer/terminal_keys.hpp"

namespace sextant::logplayer {
namespace {

constexpr std::int64_t kProgressPeriodNs = 250'000'000;   // terminal progress refresh
constexpr std::int64_t kProgressLineNs = 10'000'000'000;  // non-terminal: one line per 10 s
constexpr std::int64_t kKeyPollNs = 50'000'000;           // longest wait between key checks
constexpr std::size_t kMaxLatenessSamples = 10'000'000;   // bounds memory on --loop

// Publishes on LCM or appends to an LCM event log.
class Sink {
 public:
  Sink(const PlayerOptions& o) {
    if (!o.write_path.empty()) {
      path_ = o.write_path;
      log_ = std::make_unique<lcm::LogFile>(o.write_path, "w");
      if (!log_->good()) error_ = o.write_path + ": cannot create the LCM log";
    } else {
      lcm_ = std::make_unique<lcm::LCM>(o.lcm_url);
      if (!lcm_->good())
        error_ = "cannot open LCM provider '" +
                 (o.lcm_url.empty() ? std::string("default") : o.lcm_url) + "'";
    }
  }
  [[nodiscard]] const std::string& error() const { return error_; }
  bool put(const std::string& channel, const Event& ev) {
    if (lcm_)
      return lcm_->publish(channel, ev.data.data(), static_cast<unsigned>(ev.data.size())) == 0;
    lcm::LogEvent le;
    le.eventnum = 0;  // assigned by the writer
    le.timestamp = ev.utime;
    le.channel = channel;
    le.datalen = static_cast<int32_t>(ev.data.size());
    le.data = const_cast<std::uint8_t*>(ev.data.data());
    return log_->writeEvent(&le) == 0;
  }
  void discard_output() {
    log_.reset();
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove(path_, ec);
  }

 private:
  std::string path_;
  std::string error_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::unique_ptr<lcm::LogFile> log_;
};

double percentile(std::vector<std::int64_t>& v, double q) {
  if (v.empty()) return 0.0;
  auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]);
}

}  // namespace

int run_player(const PlayerOptions& o, const std::atomic<bool>& stop, std::ostream& log) {
  Sink sink(o);
  if (!sink.error().empty()) {
    log << o.program << ": " << sink.error() << "\n";
    return 1;
  }
  const bool paced = o.write_path.empty();
  if (paced && o.realtime) {
    std::string why;
    if (!request_realtime_priority(why))
      log << o.program << ": " << why << "; running at normal priority\n";
  }
  TerminalKeys keys(STDIN_FILENO, paced && o.keyboard);
  const bool tty_progress = isatty(STDERR_FILENO) == 1;
  const double spin_us = o.spin_us >= 0.0 ? o.spin_us : (o.realtime ? 2000.0 : 200.0);
  const auto spin_ns = static_cast<std::int64_t>(spin_us * 1000.0);

  ReplayClock clock(o.speed);
  bool paused = false, step = false, quit = false;
  std::map<std::string, std::size_t> per_channel;
  std::size_t published = 0, failed = 0, out_of_order = 0, skipped = 0, stamps_repaired = 0;
  std::string notice;
  std::vector<std::int64_t> lateness;  // [ns] publish time - deadline, paced replays only
  const std::int64_t t_begin = monotonic_now_ns();
  std::int64_t next_progress = t_begin + (tty_progress ? kProgressPeriodNs : kProgressLineNs);
  double log_time_s = 0.0;
  int exit_code = 0;
  bool announced = false;  // the source's no-return code, printed once

  auto handle_key = [&](int key) {
    switch (key) {
      case ' ':
      case 'p':
        paused = !paused;
        clock.unanchor();
        break;
      case 's':
      case '.':
        if (!paused) {
          paused = true;
        } else {
          step = true;
        }
        clock.unanchor();
        break;
      case '+':
        clock.set_speed(std::max(clock.speed(), 1.0 / 1024) * 2.0);
        break;
      case '-':
        if (clock.speed() > 0.0) clock.set_speed(clock.speed() / 2.0);
        break;
      case 'q':
        quit = true;
        break;
      default:
        break;
    }
  };
  auto progress = [&](bool final_line) {
    if (o.quiet) return;
    char buf[200];
    std::snprintf(buf, sizeof(buf), "log t %9.2f s  %s %9zu  speed %g%s", log_time_s,
                  paced ? "published" : "written", published, clock.speed(),
                  paused ? "  [PAUSED: space resume, s step]" : "");
    if (tty_progress) {
      log << "\r" << buf << "\x1b[K" << (final_line ? "\n" : "") << std::flush;
    } else {
      log << buf << "\n" << std::flush;
    }
  };

  do {
    std::string err;
    std::unique_ptr<EventSource> src = open_event_source(o.input, o.source, err);
    if (!src) {
      log << o.program << ": " << err << "\n";
      exit_code = 1;
      break;
    }
    if (!o.quiet && !announced && !src->no_return().empty()) {
      log << o.program << ": " << o.input << ": " << src->no_return() << "\n";
    }
    announced = true;
    clock.unanchor();
    bool have_first = false;
    std::int64_t first_utime = 0;
    Event ev;
    while (!stop.load() && !quit && src->next(ev)) {
      if (!have_first) {
        first_utime = ev.utime;
        have_first = true;
      }
      // In double: a hostile log's stamps may be any int64 values.
      const double rel = (static_cast<double>(ev.utime) - static_cast<double>(first_utime)) * 1e-6;
      // A message released after newer ones (stamped earlier than the reorder window reaches,
      // even before the first message) is sent late and counted as out-of-order, not skipped:
      // only --start skips messages, those earlier than first + start.
      if (o.start_s > 0.0 && rel < o.start_s) continue;
      if (o.end_s >= 0.0 && rel > o.end_s) break;
      if (!o.channels.empty() && o.channels.count(ev.channel) == 0) continue;
      auto rn = o.rename.find(ev.channel);
      const std::string& channel = rn == o.rename.end() ? ev.channel : rn->second;
      if (rel >= 0.0) log_time_s = rel;  // a late message before the first is not "log time"

      if (paced) {
        for (;;) {
          if (keys.active()) {
            for (int k = keys.wait_key(0); k >= 0; k = keys.wait_key(0)) handle_key(k);
          }
          if (stop.load() || quit) break;
          if (paused) {
            if (step) {
              step = false;
              break;  // publish this one now, stay paused
            }
            std::int64_t now = monotonic_now_ns();
            if (now >= next_progress) {
              progress(false);
              next_progress = now + kProgressPeriodNs;
            }
            if (keys.active()) {
              int k = keys.wait_key(kKeyPollNs);
              if (k >= 0) handle_key(k);
            } else {
              paused = false;  // cannot happen without a terminal; be safe
            }
            continue;
          }
          if (!clock.anchored()) clock.anchor(ev.utime, monotonic_now_ns());
          const std::int64_t deadline = clock.deadline_ns(ev.utime);
          const std::int64_t now = monotonic_now_ns();
          if (keys.active() && now < deadline - spin_ns) {
            int k = keys.wait_key(std::min(deadline - spin_ns - now, kKeyPollNs));
            if (k >= 0) handle_key(k);
            continue;  // re-check pause / speed before the deadline
          }
          if (!sleep_until(deadline, spin_ns, stop)) break;
          if (clock.speed() > 0.0 && lateness.size() < kMaxLatenessSamples) {
            lateness.push_back(monotonic_now_ns() - deadline);
          }
          break;
        }
        if (stop.load() || quit) break;
      }
      if (sink.put(channel, ev)) {
        ++published;
        ++per_channel[channel];
      } else {
        ++failed;
      }
      if (!o.quiet) {
        std::int64_t now = monotonic_now_ns();
        if (now >= next_progress) {
          progress(false);
          next_progress = now + (tty_progress ? kProgressPeriodNs : kProgressLineNs);
        }
      }
    }
    out_of_order += src->out_of_order();
    stamps_repaired += src->stamps_repaired();
    notice = src->notice();
    skipped += src->skipped();
    if (!src->error().empty()) {
      if (tty_progress && !o.quiet) log << "\n";
      log << o.program << ": " << src->error() << "\n";
      exit_code = 1;
      break;
    }
  } while (o.loop && !stop.load() && !quit);

  if (exit_code != 0 && !o.write_path.empty()) {
    sink.discard_output();
    log << o.program << ": removed the incomplete output " << o.write_path << "\n";
  }
  if (failed > 0) {
    log << o.program << ": " << failed << " messages could not be "
        << (o.write_path.empty() ? "published" : "written to " + o.write_path) << "\n";
    if (exit_code == 0) exit_code = 1;
  }
  if (!o.quiet && (exit_code == 0 || published > 0)) {
    progress(true);
    const double wall = static_cast<double>(monotonic_now_ns() - t_begin) * 1e-9;
    char buf[300];
    std::snprintf(buf, sizeof(buf),
                  "%s %zu messages in %.3f s (%.0f msg/s); out-of-order %zu; skipped lines %zu",
                  o.write_path.empty() ? "published" : "wrote", published, wall,
                  wall > 0 ? static_cast<double>(published) / wall : 0.0, out_of_order, skipped);
    log << buf << "\n";
    if (!notice.empty()) log << "  " << notice << "\n";
    if (stamps_repaired > 0) {
      log << "  repaired " << stamps_repaired
          << " CARMEN stamps that had lost their leading microsecond zeros (--stamp-repair off "
             "keeps them)\n";
    }
    for (const auto& [name, n] : per_channel) log << "  " << name << ": " << n << "\n";
    if (!lateness.empty()) {
      std::vector<std::int64_t> abs_late(lateness.size());
      std::transform(lateness.begin(), lateness.end(), abs_late.begin(),
                     [](std::int64_t v) { return v < 0 ? -v : v; });
      std::snprintf(buf, sizeof(buf),
                    "publish lateness vs schedule: median %.1f us, p99 %.1f us, max %.1f us",
                    percentile(abs_late, 0.5) / 1e3, percentile(abs_late, 0.99) / 1e3,
                    percentile(abs_late, 1.0) / 1e3);
      log << buf << "\n";
    }
  }
  return exit_code;
}

}  // namespace sextant::logplayer
