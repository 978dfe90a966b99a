#pragma once
// Command line of sextant-logplayer / sextant-log-convert.
#include <map>
#include <set>
#include <string>

#include "sextant/logplayer/event_source.hpp"

namespace sextant::logplayer {

struct PlayerOptions {
  std::string input;               // CARMEN log, LCM log or image folder
  std::string write_path;          // --write: convert into this LCM log instead of publishing
  std::string lcm_url;             // --lcm-url; "" = LCM's default ($LCM_DEFAULT_URL or udpm)
  double speed = 1.0;              // --speed; 0 = as fast as possible (real time by default)
  double start_s = 0.0;            // --start: skip messages earlier than first + start [s]
  double end_s = -1.0;             // --end: stop after first + end [s]; < 0 = to the end
  bool loop = false;               // --loop
  std::set<std::string> channels;  // --channels A,B: source channels to keep (empty = all)
  std::map<std::string, std::string> rename;  // --rename A=B (applied after --channels)
  SourceOptions source;  // --lenient, --pose-frame, --no-pose, --image-raw, --reorder-window
  // --spin-us: busy-wait before each deadline (replay_clock.hpp). < 0 = automatic: 200 us, or
  // 2000 us with --realtime (a SCHED_FIFO thread that spins is not preempted by time-sharing
  // tasks, so its wake-up latency under load stops mattering; measured in README.md).
  double spin_us = -1.0;
  bool realtime = false;  // --realtime: SCHED_FIFO for tighter publish times (replay_clock.hpp)
  bool keyboard = true;   // --no-keyboard: ignore a terminal on stdin
  bool quiet = false;     // --quiet: no progress line, no summary
  bool help = false;
  std::string program = "sextant-logplayer";  // prefix of messages on stderr
};

// Parses argv (argv[0] excluded). Returns "" or an error naming the option.
// `converter` = sextant-log-convert syntax: IN OUT [options] (OUT becomes write_path).
[[nodiscard]] std::string parse_player_options(int argc, const char* const* argv, bool converter,
                                               PlayerOptions& out);

[[nodiscard]] std::string player_usage(bool converter);

}  // namespace sextant::logplayer
