// sextant-log-convert IN OUT.lcmlog: write a standard LCM event log (see --help).
#include <signal.h>

#include <atomic>
#include <iostream>

#include "sextant/logplayer/player.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  sextant::logplayer::PlayerOptions options;
  const bool converter = true;
  std::string err = sextant::logplayer::parse_player_options(argc - 1, argv + 1, converter, options);
  if (!err.empty()) {
    std::cerr << "sextant-log-convert: " << err << "\n";
    return 2;
  }
  if (options.help) {
    std::cout << sextant::logplayer::player_usage(converter);
    return 0;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  int rc = sextant::logplayer::run_player(options, g_stop, std::cerr);
  if (rc == 0 && g_stop.load()) {
    std::cerr << "sextant-log-convert: interrupted; " << options.write_path << " holds only the messages so far\n";
  }
  return rc;
}
