#pragma once
// The shell script of a live multi-process test, run by `unshare -n sh SCRIPT` in a private
// network namespace (loopback only, multicast routed on lo: no LCM traffic leaves the host):
// lcm-logger records every channel, the daemon starts, playback begins once the recording holds
// the daemon's first status (both are up), then the daemon gets SIGTERM (its exit status goes
// to `rc_file`) and the logger SIGINT.
// Script exit status: 0 ran, 90 the namespace's network could not be set up, 91 the player
// failed.
#include <sstream>
#include <string>

namespace sextant::testing {

struct LiveNetnsRun {
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string recording;  // lcm-logger's output
  std::string daemon;     // the daemon's shell command, with its stderr redirection
  std::string player;     // the playback's shell command
  std::string rc_file;    // receives the daemon's exit status
  int start_polls = 200;  // 50 ms polls waiting for the daemon's first status
  double settle_s = 0.5;  // after playback, before SIGTERM
};

inline std::string live_netns_script(const LiveNetnsRun& r) {
  std::ostringstream s;
  s << "set -u\n"
       "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo || "
       "exit 90\n"
       "export LCM_DEFAULT_URL='"
    << r.lcm_url
    << "'\n"
       "lcm-logger -q -f '"
    << r.recording << "' & L=$!\n"
    << r.daemon << " & D=$!\n"
    << "for i in $(seq " << r.start_polls << "); do [ -s '" << r.recording
    << "' ] && break; sleep 0.05; done\n"
    << r.player << " || exit 91\n"
    << "sleep " << r.settle_s << "\n"
    << "kill -TERM $D; wait $D; echo $? > '" << r.rc_file
    << "'\n"
       "sleep 0.3; kill -INT $L; wait $L\n"
       "exit 0\n";
  return s.str();
}

}  // namespace sextant::testing
