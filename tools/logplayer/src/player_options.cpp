#include "sextant/logplayer/player_options.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <vector>

namespace sextant::logplayer {
namespace {

bool parse_double(std::string_view s, double& v) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}

}  // namespace

std::string player_usage(bool converter) {
  std::string u;
  if (converter) {
    u += "usage: sextant-log-convert [options] INPUT OUTPUT.lcmlog\n"
         "  Converts a CARMEN log (.clf/.log, plain/.gz/.bz2), an LCM log or an image folder into "
         "a\n"
         "  standard LCM event log (replayable by lcm-logplayer), in time order, as fast as "
         "possible.\n";
  } else {
    u +=
        "usage: sextant-logplayer [options] INPUT\n"
        "  Replays a CARMEN log (.clf/.log, plain/.gz/.bz2), a standard LCM event log or an image\n"
        "  folder (frames/*.png + times.csv|ball.csv) on LCM, paced by the recorded timestamps.\n"
        "  Keys when stdin is a terminal: space pause/resume, s single step, + / - speed x2 / /2, "
        "q quit.\n";
  }
  u += "options:\n";
  if (!converter) {
    u += "  --speed X          replay speed factor; 0 = as fast as possible (default 1)\n"
         "  --loop             start again at the end\n"
         "  --lcm-url URL      LCM provider (default: $LCM_DEFAULT_URL, else LCM's udpm default)\n"
         "  --write OUT        write an LCM log instead of publishing (no pacing; same as "
         "sextant-log-convert)\n"
         "  --spin-us N        busy-wait before each deadline, microseconds (default 200; 2000 "
         "with --realtime)\n"
         "  --realtime         run at SCHED_FIFO priority (needs CAP_SYS_NICE) for tighter publish "
         "times\n"
         "  --no-keyboard      do not read keys even if stdin is a terminal\n"
         "  --quiet            no progress line or summary on stderr\n";
  }
  u +=
      "  --start S          skip the first S seconds of log time (default 0)\n"
      "  --end S            stop S seconds of log time after the first message (default: the end)\n"
      "  --channels A,B     keep only these source channels (names before --rename)\n"
      "  --rename A=B       publish source channel A as B (repeatable)\n"
      "  --lenient          skip and count malformed lines instead of stopping at the first "
      "(file:line)\n"
      "  --pose-frame F     frame of POSE_RECORDED (default odom; use map for *-corrected logs)\n"
      "  --no-pose          do not publish the recorded pose\n"
      "  --odometry-source odom|laser|both\n"
      "                     ODOMETRY from the ODOM records (odom, default), or from the robot pose "
      "stored\n"
      "                     on each front scan line at the scan time, sent just before the scan "
      "(laser;\n"
      "                     no ODOM record), or both. laser suits logs without ODOM lines and "
      "intel.clf,\n"
      "                     whose ODOM stamps are bunched and disagree with the scans' odometry\n"
      "  --scan-odometry    same as --odometry-source both\n"
      "  --stamp-repair on|off\n"
      "                     CARMEN: repair stamps whose microseconds lost their leading zeros "
      "(intel.clf,\n"
      "                     found by its signature: no stamp with a fraction below 0.1 s; other "
      "logs are\n"
      "                     untouched; default on)\n"
      "  --no-return-range M\n"
      "                     CARMEN: readings >= M metres are \"no return\" and every scan's "
      "range_max is M\n"
      "                     (default: detected per log: readings >= 81.8 m, else a peak of "
      "readings at\n"
      "                     the top of the range, else PARAM laser_front_laser_max_range or\n"
      "                     robot_front_laser_max, else 81.8; the code used is printed)\n"
      "  --image-raw        image folders: decode to RGB8 instead of passing PNG bytes through\n"
      "  --reorder-window S time-order messages within S seconds of log time (default 2)\n"
      "  --help             this text\n"
      "CARMEN channels: LIDAR_FRONT (FLASER, ROBOTLASER1), LIDAR_REAR (RLASER, ROBOTLASER2),\n"
      "  ODOMETRY (ODOM), POSE_RECORDED (laser pose of each front scan), CAMERA (image folders).\n"
      "Exit status: 0 done (or interrupted by SIGINT/SIGTERM), 1 bad input (message names "
      "file:line),\n"
      "  2 bad command line.\n";
  return u;
}

std::string parse_player_options(int argc, const char* const* argv, bool converter,
                                 PlayerOptions& o) {
  std::vector<std::string> positional;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&](std::string& v) -> bool {
      if (i + 1 >= argc) return false;
      v = argv[++i];
      return true;
    };
    auto number = [&](double& d, double min) -> std::string {
      std::string v;
      if (!value(v)) return a + ": missing value";
      if (!parse_double(v, d) || d < min) {
        char bound[32];
        std::snprintf(bound, sizeof(bound), "%g", min);
        return a + ": '" + v + "' is not a number >= " + bound;
      }
      return {};
    };
    std::string err;
    if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a == "--lenient") {
      o.source.policy = datasets::ReadPolicy::kLenient;
    } else if (a == "--no-pose") {
      o.source.carmen.publish_pose = false;
    } else if (a == "--scan-odometry") {
      o.source.carmen.odometry_source = OdometrySource::kBoth;
    } else if (a == "--odometry-source") {
      std::string v;
      if (!value(v)) {
        err = a + ": missing value";
      } else if (v == "odom") {
        o.source.carmen.odometry_source = OdometrySource::kOdomRecords;
      } else if (v == "laser") {
        o.source.carmen.odometry_source = OdometrySource::kScans;
      } else if (v == "both") {
        o.source.carmen.odometry_source = OdometrySource::kBoth;
      } else {
        err = a + ": expected odom, laser or both, got '" + v + "'";
      }
    } else if (a == "--stamp-repair") {
      std::string v;
      if (!value(v)) {
        err = a + ": missing value";
      } else if (v == "on" || v == "off") {
        o.source.repair_carmen_stamps = v == "on";
      } else {
        err = a + ": expected on or off, got '" + v + "'";
      }
    } else if (a == "--no-return-range") {
      double r = 0.0;
      err = number(r, 0.0);
      if (err.empty() && !(r > 0.0)) err = a + ": must be > 0";
      if (err.empty()) o.source.no_return_range = r;
    } else if (a == "--image-raw") {
      o.source.image_raw_rgb = true;
    } else if (a == "--start") {
      err = number(o.start_s, 0.0);
    } else if (a == "--end") {
      err = number(o.end_s, 0.0);
    } else if (a == "--reorder-window") {
      err = number(o.source.reorder_window_s, 0.0);
    } else if (a == "--pose-frame") {
      if (!value(o.source.carmen.pose_frame)) err = a + ": missing value";
    } else if (a == "--channels") {
      std::string v;
      if (!value(v)) {
        err = a + ": missing value";
      } else {
        std::size_t b = 0;
        while (b <= v.size()) {
          std::size_t c = v.find(',', b);
          if (c == std::string::npos) c = v.size();
          if (c > b) o.channels.insert(v.substr(b, c - b));
          b = c + 1;
        }
        if (o.channels.empty()) err = a + ": empty channel list";
      }
    } else if (a == "--rename") {
      std::string v;
      std::size_t eq = 0;
      if (!value(v)) {
        err = a + ": missing value";
      } else if ((eq = v.find('=')) == std::string::npos || eq == 0 || eq + 1 == v.size()) {
        err = a + ": expected FROM=TO, got '" + v + "'";
      } else {
        o.rename[v.substr(0, eq)] = v.substr(eq + 1);
      }
    } else if (!converter && a == "--speed") {
      err = number(o.speed, 0.0);
    } else if (!converter && a == "--spin-us") {
      err = number(o.spin_us, 0.0);
    } else if (!converter && a == "--loop") {
      o.loop = true;
    } else if (!converter && a == "--realtime") {
      o.realtime = true;
    } else if (!converter && a == "--no-keyboard") {
      o.keyboard = false;
    } else if (!converter && a == "--quiet") {
      o.quiet = true;
    } else if (!converter && a == "--lcm-url") {
      if (!value(o.lcm_url)) err = a + ": missing value";
    } else if (!converter && a == "--write") {
      if (!value(o.write_path)) err = a + ": missing value";
    } else if (a.size() > 1 && a[0] == '-') {
      err = "unknown option '" + a + "' (see --help)";
    } else {
      positional.push_back(a);
    }
    if (!err.empty()) return err;
  }
  if (o.help) return {};
  const std::size_t want = converter ? 2 : 1;
  if (positional.size() != want) {
    return converter ? "expected INPUT and OUTPUT.lcmlog (see --help)"
                     : "expected one INPUT (see --help)";
  }
  o.input = positional[0];
  if (converter) {
    o.write_path = positional[1];
    o.program = "sextant-log-convert";
    o.speed = 0.0;
    o.keyboard = false;
  }
  if (o.end_s >= 0.0 && o.end_s <= o.start_s) return "--end must be greater than --start";
  if (!o.write_path.empty() && o.loop) return "--loop cannot be combined with --write";
  return {};
}

}  // namespace sextant::logplayer
