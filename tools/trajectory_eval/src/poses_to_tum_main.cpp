// sextant-localizer-tum: writes the sextant::pose2d_t messages of one channel of an LCM event
// log as a TUM trajectory (t x y z qx qy qz qw; z = 0, yaw-only quaternion), the format that
// sextant-traj-eval score and evo read. For scoring the localizer's POSE_ESTIMATE output.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sextant/pose2d_t.hpp>
#include <string>

#include "sextant/io/lcm_log_reader.hpp"

int main(int argc, char** argv) {
  std::string channel = "POSE_ESTIMATE";
  std::string in, out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: sextant-localizer-tum [--channel NAME] IN.lcm OUT.tum\n"
          "Writes the pose2d_t messages of NAME (default POSE_ESTIMATE) as TUM lines\n"
          "'t x y z qx qy qz qw' (t = utime in seconds). Exit 0 ok, 1 bad input (undecodable\n"
          "message, truncated or corrupt log event: reported with its byte offset), 2 bad "
          "usage.\n");
      return 0;
    }
    if (a == "--channel" && i + 1 < argc) {
      channel = argv[++i];
      continue;
    }
    if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "sextant-localizer-tum: unknown option '%s'\n", a.c_str());
      return 2;
    }
    if (in.empty())
      in = a;
    else if (out.empty())
      out = a;
    else {
      std::fprintf(stderr, "sextant-localizer-tum: too many arguments\n");
      return 2;
    }
  }
  if (in.empty() || out.empty()) {
    std::fprintf(stderr, "usage: sextant-localizer-tum [--channel NAME] IN.lcm OUT.tum\n");
    return 2;
  }
  sextant::io::LcmLogReader log;
  if (const std::string err = log.open(in); !err.empty()) {
    std::fprintf(stderr, "sextant-localizer-tum: %s\n", err.c_str());
    return 1;
  }
  std::FILE* f = std::fopen(out.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "sextant-localizer-tum: %s: cannot write\n", out.c_str());
    return 1;
  }
  long written = 0, bad = 0, corrupt = 0;
  sextant::pose2d_t p;
  sextant::io::LcmLogEvent ev;
  for (sextant::io::LcmLogStatus st; (st = log.next(ev)) != sextant::io::LcmLogStatus::kEnd;) {
    if (st == sextant::io::LcmLogStatus::kCorrupt) {
      // Reported and skipped (the reader resynchronises on the next event); exit code 1.
      std::fprintf(stderr, "sextant-localizer-tum: %s\n", log.error().c_str());
      ++corrupt;
      continue;
    }
    if (ev.channel == channel) {
      const int size = static_cast<int>(ev.data.size());
      if (p.decode(ev.data.data(), 0, size) == size) {
        std::fprintf(f, "%.6f %.9g %.9g 0 0 0 %.9g %.9g\n", static_cast<double>(p.utime) * 1e-6,
                     p.x, p.y, std::sin(0.5 * p.theta), std::cos(0.5 * p.theta));
        ++written;
      } else {
        ++bad;
      }
    }
  }
  const bool ok = std::fclose(f) == 0;
  std::fprintf(stderr,
               "sextant-localizer-tum: %ld poses of %s written to %s (%ld undecodable, %ld corrupt "
               "log events)\n",
               written, channel.c_str(), out.c_str(), bad, corrupt);
  return ok && bad == 0 && corrupt == 0 ? 0 : 1;
}
