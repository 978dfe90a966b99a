// sextant-localizer-tum: writes the sextant::pose2d_t messages of one channel of an LCM event
// log as a TUM trajectory (t x y z qx qy qz qw; z = 0, yaw-only quaternion), the format that
// sextant-traj-eval score and evo read. For scoring the localizer's POSE_ESTIMATE output.
#include <lcm/eventlog.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sextant/pose2d_t.hpp>
#include <string>

int main(int argc, char** argv) {
  std::string channel = "POSE_ESTIMATE";
  std::string in, out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: sextant-localizer-tum [--channel NAME] IN.lcm OUT.tum\n"
                  "Writes the pose2d_t messages of NAME (default POSE_ESTIMATE) as TUM lines\n"
                  "'t x y z qx qy qz qw' (t = utime in seconds). Exit 0 ok, 1 bad input, 2 bad usage.\n");
      return 0;
    }
    if (a == "--channel" && i + 1 < argc) { channel = argv[++i]; continue; }
    if (!a.empty() && a[0] == '-') { std::fprintf(stderr, "sextant-localizer-tum: unknown option '%s'\n", a.c_str()); return 2; }
    if (in.empty()) in = a; else if (out.empty()) out = a; else { std::fprintf(stderr, "sextant-localizer-tum: too many arguments\n"); return 2; }
  }
  if (in.empty() || out.empty()) { std::fprintf(stderr, "usage: sextant-localizer-tum [--channel NAME] IN.lcm OUT.tum\n"); return 2; }
  lcm_eventlog_t* log = lcm_eventlog_create(in.c_str(), "r");
  if (log == nullptr) { std::fprintf(stderr, "sextant-localizer-tum: %s: cannot open\n", in.c_str()); return 1; }
  std::FILE* f = std::fopen(out.c_str(), "w");
  if (f == nullptr) { std::fprintf(stderr, "sextant-localizer-tum: %s: cannot write\n", out.c_str()); lcm_eventlog_destroy(log); return 1; }
  long written = 0, bad = 0;
  sextant::pose2d_t p;
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    if (channel == std::string(ev->channel, static_cast<std::size_t>(ev->channellen))) {
      if (p.decode(ev->data, 0, ev->datalen) == ev->datalen) {
        std::fprintf(f, "%.6f %.9g %.9g 0 0 0 %.9g %.9g\n", static_cast<double>(p.utime) * 1e-6, p.x, p.y,
                     std::sin(0.5 * p.theta), std::cos(0.5 * p.theta));
        ++written;
      } else {
        ++bad;
      }
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  const bool ok = std::fclose(f) == 0;
  std::fprintf(stderr, "sextant-localizer-tum: %ld poses of %s written to %s (%ld undecodable)\n", written,
               channel.c_str(), out.c_str(), bad);
  return ok && bad == 0 ? 0 : 1;
}
