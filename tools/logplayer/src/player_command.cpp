#include "sextant/logplayer/player_command.hpp"

#include <signal.h>

#include <atomic>
#include <iostream>

#include "sextant/logplayer/player.hpp"
#include "sextant/logplayer/player_options.hpp"

namespace sextant::logplayer {
namespace {
// A signal handler can reach only static storage; this flag is the one process-wide state.
std::atomic<bool> stop_requested{false};
void on_signal(int) { stop_requested.store(true); }
}  // namespace

int player_command(int argc, char** argv, bool converter) {
  const char* name = converter ? "sextant-log-convert" : "sextant-logplayer";
  PlayerOptions options;
  const std::string err = parse_player_options(argc - 1, argv + 1, converter, options);
  if (!err.empty()) {
    std::cerr << name << ": " << err << "\n";
    return 2;
  }
  if (options.help) {
    std::cout << player_usage(converter);
    return 0;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;  // no SA_RESTART: sleeps return EINTR and see the flag
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const int rc = run_player(options, stop_requested, std::cerr);
  if (converter && rc == 0 && stop_requested.load()) {
    std::cerr << name << ": interrupted; " << options.write_path
              << " holds only the messages so far\n";
  }
  return rc;
}

}  // namespace sextant::logplayer
