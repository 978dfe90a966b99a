#include "sextant/sim/sim_cli.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string_view>
#include <vector>

namespace sextant::sim {

namespace {

constexpr double kDeg = M_PI / 180.0;

struct OptionSpec {
  const char* name;   // without the leading "--"
  const char* value;  // placeholder, nullptr for a flag
  const char* doc;
  std::function<std::string(SimCli&, std::string_view)> set;  // "" or the problem
  std::function<std::string(const SimCli&)> show;             // current value, for --help
};

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

bool parse_num(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}
template <typename Int>
bool parse_int(std::string_view s, Int& v) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && !s.empty();
}

// A floating option bound to a member reached by `ref`, shown and set in user units (x scale).
OptionSpec real(const char* name, const char* value, const char* doc,
                std::function<double&(SimCli&)> ref, double user_per_internal = 1.0) {
  return {name, value, doc,
          [ref, user_per_internal](SimCli& c, std::string_view s) -> std::string {
            double v = 0;
            if (!parse_num(s, v)) return "expected a number, got '" + std::string(s) + "'";
            ref(c) = v / user_per_internal;
            return "";
          },
          [ref, user_per_internal](const SimCli& c) {
            return fmt(ref(const_cast<SimCli&>(c)) * user_per_internal);
          }};
}

OptionSpec text(const char* name, const char* value, const char* doc,
                std::function<std::string&(SimCli&)> ref) {
  return {name, value, doc,
          [ref](SimCli& c, std::string_view s) -> std::string {
            if (s.empty()) return "expected a value";
            ref(c) = std::string(s);
            return "";
          },
          [ref](const SimCli& c) {
            const std::string& v = ref(const_cast<SimCli&>(c));
            return v.empty() ? std::string("(none)") : v;
          }};
}

std::vector<OptionSpec> option_table() {
  std::vector<OptionSpec> t;
  t.push_back(text("out", "FILE", "LCM event log to write (required)",
                   [](SimCli& c) -> std::string& { return c.out; }));
  t.push_back(text("map", "YAML",
                   "ROS map_server map (YAML + PGM/PNG) as the world; default: built-in floor plan",
                   [](SimCli& c) -> std::string& { return c.map_yaml; }));
  t.push_back(text("waypoints", "FILE",
                   "waypoint loop, one 'x y' [m] per line; required with --map",
                   [](SimCli& c) -> std::string& { return c.waypoints_file; }));
  t.push_back(text("write-map", "YAML", "write the ground-truth map as map_server YAML + PGM",
                   [](SimCli& c) -> std::string& { return c.write_map; }));
  t.push_back(text("write-map-png", "FILE", "write a PNG picture of the ground-truth map",
                   [](SimCli& c) -> std::string& { return c.write_map_png; }));
  t.push_back(text("truth-tum", "FILE",
                   "write the ground truth as a TUM trajectory (t x y z qx qy qz qw) for evo",
                   [](SimCli& c) -> std::string& { return c.truth_tum; }));
  t.push_back(real("resolution", "M", "cell size of the built-in floor plan [m]",
                   [](SimCli& c) -> double& { return c.resolution; }));
  t.push_back({"seed", "N", "random seed: same seed and options give a byte-identical log",
               [](SimCli& c, std::string_view s) -> std::string {
                 return parse_int(s, c.config.seed)
                            ? ""
                            : "expected an unsigned integer, got '" + std::string(s) + "'";
               },
               [](const SimCli& c) { return std::to_string(c.config.seed); }});
  t.push_back({"start-utime", "US", "utime of the first message [us since the Unix epoch]",
               [](SimCli& c, std::string_view s) -> std::string {
                 return parse_int(s, c.config.start_utime) && c.config.start_utime >= 0
                            ? ""
                            : "expected an integer >= 0, got '" + std::string(s) + "'";
               },
               [](const SimCli& c) { return std::to_string(c.config.start_utime); }});
  t.push_back(real("duration", "S", "stop after this much simulated time [s] (0 = no limit)",
                   [](SimCli& c) -> double& { return c.config.duration; }));
  t.push_back({"laps", "N", "stop after this many laps of the waypoint loop (0 = no limit)",
               [](SimCli& c, std::string_view s) -> std::string {
                 return parse_int(s, c.config.laps)
                            ? ""
                            : "expected an integer, got '" + std::string(s) + "'";
               },
               [](const SimCli& c) { return std::to_string(c.config.laps); }});
  t.push_back(real("distance", "M", "stop after driving this far [m] (0 = no limit)",
                   [](SimCli& c) -> double& { return c.config.distance; }));
  t.push_back(real("speed", "M/S", "cruise speed",
                   [](SimCli& c) -> double& { return c.config.driver.speed; }));
  t.push_back(real("max-turn-rate", "RAD/S", "maximum yaw rate",
                   [](SimCli& c) -> double& { return c.config.driver.max_turn_rate; }));
  t.push_back(real("start-still", "S",
                   "stand still this long before driving (e.g. for a gyro bias estimate)",
                   [](SimCli& c) -> double& { return c.config.start_still; }));
  t.push_back(real("odom-rate", "HZ", "odometry message rate",
                   [](SimCli& c) -> double& { return c.config.odom_rate; }));
  t.push_back(real("scan-rate", "HZ", "lidar scan rate",
                   [](SimCli& c) -> double& { return c.config.scan_rate; }));
  t.push_back(real("alpha1", "A",
                   "odometry noise: rotation variance per rotation^2 (Thrun Table 5.6)",
                   [](SimCli& c) -> double& { return c.config.odom_noise.alpha1; }));
  t.push_back(real("alpha2", "A", "odometry noise: rotation variance per translation^2 [rad^2/m^2]",
                   [](SimCli& c) -> double& { return c.config.odom_noise.alpha2; }));
  t.push_back(real("alpha3", "A", "odometry noise: translation variance per translation^2",
                   [](SimCli& c) -> double& { return c.config.odom_noise.alpha3; }));
  t.push_back(real("alpha4", "A", "odometry noise: translation variance per rotation^2 [m^2/rad^2]",
                   [](SimCli& c) -> double& { return c.config.odom_noise.alpha4; }));
  t.push_back({"beams", "N", "beams per scan",
               [](SimCli& c, std::string_view s) -> std::string {
                 return parse_int(s, c.config.lidar.beams)
                            ? ""
                            : "expected an integer, got '" + std::string(s) + "'";
               },
               [](const SimCli& c) { return std::to_string(c.config.lidar.beams); }});
  t.push_back(real(
      "fov-deg", "DEG", "field of view [deg]; 360 = full turn without a duplicated beam",
      [](SimCli& c) -> double& { return c.config.lidar.fov; }, 1.0 / kDeg));
  t.push_back(real("range-min", "M", "minimum valid range",
                   [](SimCli& c) -> double& { return c.config.lidar.range_min; }));
  t.push_back(real("range-max", "M", "maximum range; no return reads range-max",
                   [](SimCli& c) -> double& { return c.config.lidar.range_max; }));
  t.push_back(real("range-sigma", "M", "range noise standard deviation",
                   [](SimCli& c) -> double& { return c.config.lidar.sigma; }));
  t.push_back(real("dropout-prob", "P", "per-beam probability of no return",
                   [](SimCli& c) -> double& { return c.config.lidar.dropout_prob; }));
  t.push_back(real("garbage-prob", "P",
                   "per-beam probability of a garbage value (NaN, inf, -1, 1e9, random)",
                   [](SimCli& c) -> double& { return c.config.lidar.garbage_prob; }));
  t.push_back(real("corrupt-prob", "P",
                   "per-message probability that an odometry/scan payload is garbled",
                   [](SimCli& c) -> double& { return c.config.corrupt_prob; }));
  t.push_back(real("laser-x", "M", "lidar position in base_link, forward",
                   [](SimCli& c) -> double& { return c.config.lidar.mount.x(); }));
  t.push_back(real("laser-y", "M", "lidar position in base_link, left",
                   [](SimCli& c) -> double& { return c.config.lidar.mount.y(); }));
  t.push_back(real(
      "laser-yaw-deg", "DEG", "lidar yaw in base_link",
      [](SimCli& c) -> double& { return c.config.lidar.mount.z(); }, 1.0 / kDeg));
  t.push_back(text("lidar-channel", "NAME", "channel of the scans",
                   [](SimCli& c) -> std::string& { return c.config.lidar_channel; }));
  t.push_back(text("odom-channel", "NAME", "channel of the odometry",
                   [](SimCli& c) -> std::string& { return c.config.odom_channel; }));
  t.push_back(text("truth-channel", "NAME", "channel of the ground-truth pose",
                   [](SimCli& c) -> std::string& { return c.config.truth_channel; }));
  t.push_back({"wheel-ticks", nullptr,
               "also write wheel encoder counts (sextant::wheel_ticks_t) on --ticks-channel",
               [](SimCli& c, std::string_view) -> std::string {
                 c.config.encoders.enabled = true;
                 return "";
               },
               [](const SimCli&) { return std::string("off"); }});
  t.push_back(real("ticks-rate", "HZ", "wheel tick message rate",
                   [](SimCli& c) -> double& { return c.config.encoders.rate; }));
  t.push_back(real("ticks-per-revolution", "N", "encoder counts per wheel revolution",
                   [](SimCli& c) -> double& { return c.config.encoders.ticks_per_revolution; }));
  t.push_back(real("left-wheel-radius", "M", "true left wheel radius",
                   [](SimCli& c) -> double& { return c.config.encoders.left_wheel_radius; }));
  t.push_back(real("right-wheel-radius", "M", "true right wheel radius",
                   [](SimCli& c) -> double& { return c.config.encoders.right_wheel_radius; }));
  t.push_back(real("track-width", "M", "true distance between the wheels",
                   [](SimCli& c) -> double& { return c.config.encoders.track_width; }));
  t.push_back({"counter-bits", "N", "encoder counter width; counts wrap modulo 2^N (8..64)",
               [](SimCli& c, std::string_view s) -> std::string {
                 return parse_int(s, c.config.encoders.counter_bits)
                            ? ""
                            : "expected an integer, got '" + std::string(s) + "'";
               },
               [](const SimCli& c) { return std::to_string(c.config.encoders.counter_bits); }});
  t.push_back(real("wheel-variance-per-metre", "M2/M",
                   "wheel slip noise: travel variance per metre, each wheel",
                   [](SimCli& c) -> double& { return c.config.encoders.variance_per_metre; }));
  t.push_back({"gyro", nullptr,
               "also write a gyro (sextant::imu_rates_t, yaw rate in gyro[2]) on --imu-channel",
               [](SimCli& c, std::string_view) -> std::string {
                 c.config.gyro.enabled = true;
                 return "";
               },
               [](const SimCli&) { return std::string("off"); }});
  t.push_back(real("imu-rate", "HZ", "gyro sample rate",
                   [](SimCli& c) -> double& { return c.config.gyro.rate; }));
  t.push_back(real("gyro-bias", "RAD/S", "constant gyro yaw-rate bias",
                   [](SimCli& c) -> double& { return c.config.gyro.bias; }));
  t.push_back(real("gyro-noise-density", "RAD/S/SQRT(HZ)", "gyro white noise density",
                   [](SimCli& c) -> double& { return c.config.gyro.noise_density; }));
  t.push_back(text("ticks-channel", "NAME", "channel of the wheel ticks",
                   [](SimCli& c) -> std::string& { return c.config.ticks_channel; }));
  t.push_back(text("imu-channel", "NAME", "channel of the gyro samples",
                   [](SimCli& c) -> std::string& { return c.config.imu_channel; }));
  t.push_back({"no-noise", nullptr,
               "exact sensors: alpha1..4, range-sigma, dropout, garbage, corrupt, wheel slip, gyro "
               "bias and noise all 0",
               [](SimCli& c, std::string_view) -> std::string {
                 c.config.odom_noise = OdometryNoise{0, 0, 0, 0};
                 c.config.lidar.sigma = 0;
                 c.config.lidar.dropout_prob = 0;
                 c.config.lidar.garbage_prob = 0;
                 c.config.corrupt_prob = 0;
                 c.config.encoders.variance_per_metre = 0;
                 c.config.gyro.bias = 0;
                 c.config.gyro.noise_density = 0;
                 return "";
               },
               [](const SimCli&) { return std::string("off"); }});
  t.push_back({"quiet", nullptr, "no progress lines",
               [](SimCli& c, std::string_view) -> std::string {
                 c.quiet = true;
                 return "";
               },
               [](const SimCli&) { return std::string("off"); }});
  t.push_back({"help", nullptr, "this text",
               [](SimCli& c, std::string_view) -> std::string {
                 c.help = true;
                 return "";
               },
               [](const SimCli&) { return std::string(""); }});
  return t;
}

}  // namespace

std::string parse_sim_cli(int argc, const char* const* argv, SimCli& out) {
  const std::vector<OptionSpec> table = option_table();
  SimCli cli;
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg.size() < 3 || arg.substr(0, 2) != "--")
      return "unexpected argument '" + std::string(arg) + "' (options start with --)";
    arg.remove_prefix(2);
    std::string_view value;
    bool has_value = false;
    if (const std::size_t eq = arg.find('='); eq != std::string_view::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_value = true;
    }
    const OptionSpec* spec = nullptr;
    for (const OptionSpec& o : table)
      if (arg == o.name) spec = &o;
    if (!spec) return "unknown option --" + std::string(arg) + " (see --help)";
    if (spec->value == nullptr) {
      if (has_value) return "option --" + std::string(arg) + ": takes no value";
    } else if (!has_value) {
      if (i + 1 >= argc) return "option --" + std::string(arg) + ": missing value " + spec->value;
      value = argv[++i];
    }
    if (std::string e = spec->set(cli, value); !e.empty())
      return "option --" + std::string(arg) + ": " + e;
  }
  if (cli.help) {
    out = std::move(cli);
    return "";
  }
  if (cli.out.empty()) return "option --out: required (the LCM log to write)";
  if (!cli.map_yaml.empty() && cli.waypoints_file.empty())
    return "option --waypoints: required with --map (the built-in loop only fits the built-in "
           "floor plan)";
  if (!(cli.resolution >= 0.01 && cli.resolution <= 1.0))
    return "option --resolution: must be in [0.01, 1] m";
  if (std::string e = cli.config.validate(); !e.empty()) {
    return "invalid options: " + e;
  }
  out = std::move(cli);
  return "";
}

std::string sim_cli_help() {
  const SimCli defaults;
  std::string s =
      "sextant-sim: simulate a robot with wheel odometry and a 2D lidar in a floor plan and write\n"
      "a standard LCM event log with ground truth.\n\n"
      "Usage: sextant-sim --out sim.lcmlog [options]\n\n"
      "Channels: scans sextant::laser_scan_t on LIDAR_FRONT, odometry sextant::odometry2d_t on "
      "ODOMETRY,\n"
      "ground-truth pose sextant::pose2d_t (frame \"map\") on GROUND_TRUTH at every odometry/scan "
      "time.\n"
      "Odometry starts at (0,0,0) in frame \"odom\" = the robot's start pose in \"map\".\n\n"
      "Options (default in brackets):\n";
  for (const OptionSpec& o : option_table()) {
    std::string head =
        std::string("  --") + o.name + (o.value ? std::string(" ") + o.value : std::string());
    if (head.size() < 26)
      head.resize(26, ' ');
    else
      head += "  ";
    const std::string def = o.show(defaults);
    s += head + o.doc + (def.empty() ? "" : " [" + def + "]") + "\n";
  }
  s += "\nExit status: 0 on success, 2 on bad options or input files, 1 on a failed write.\n";
  return s;
}

}  // namespace sextant::sim
