// sextant-localizer-tum: writes the sextant::pose2d_t messages of one channel of an LCM event
// log as a TUM trajectory (t x y z qx qy qz qw; z = 0, yaw-only quaternion), the format that
// sextant-traj-eval score and evo read. For scoring the localizer's POSE_ESTIMATE output.
#include <cmath>
#include <cstdio>
#include <sextant/pose2d_t.hpp>
#include <string>

#include "sextant/io/lcm_log_reader.hpp"
#include "sextant/io/params.hpp"

namespace {

constexpr const char* kAbout =
    "Writes the pose2d_t messages of one channel of the LCM event log <in> as TUM lines\n"
    "'t x y z qx qy qz qw' (t = utime in seconds) to <out>. Exit status: 0 done, 1 bad input\n"
    "(undecodable message, truncated or corrupt log event: reported with its byte offset) or\n"
    "unwritable output, 2 bad command line.";

struct Args {
  std::string channel = "POSE_ESTIMATE";
  std::string in, out;
};

}  // namespace

int main(int argc, char** argv) {
  Args a;
  sextant::io::ParamTable params;
  params.add("channel", "the pose2d_t channel to write (matched exactly)", &a.channel);
  params.add_positional("in", "LCM event log to read", &a.in);
  params.add_positional("out", "TUM file to write", &a.out);
  sextant::io::parse_command_line_or_exit(params, argc, argv, "sextant-localizer-tum", kAbout);
  sextant::io::LcmLogReader log;
  if (const std::string err = log.open(a.in); !err.empty()) {
    std::fprintf(stderr, "sextant-localizer-tum: %s\n", err.c_str());
    return 1;
  }
  std::FILE* f = std::fopen(a.out.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "sextant-localizer-tum: %s: cannot write\n", a.out.c_str());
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
    if (ev.channel == a.channel) {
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
               written, a.channel.c_str(), a.out.c_str(), bad, corrupt);
  return ok && bad == 0 && corrupt == 0 ? 0 : 1;
}
