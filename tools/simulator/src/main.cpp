// sextant-sim: writes an LCM event log of a simulated robot with ground truth (see --help).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sextant/io/ros_map.hpp"
#include "sextant/map_picture/map_picture.hpp"
#include "sextant/sim/floor_plan.hpp"
#include "sextant/sim/lcm_log_sink.hpp"
#include "sextant/sim/sim_cli.hpp"
#include "sextant/sim/simulation.hpp"
#include "sextant/sim/tum_trajectory.hpp"
#include "sextant/sim/unicycle_driver.hpp"
#include "sextant/sim/waypoint_file.hpp"

namespace {
int fail(int code, const std::string& msg) {
  std::fprintf(stderr, "sextant-sim: %s\n", msg.c_str());
  return code;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace sextant;
  sim::SimCli cli;
  if (std::string e = sim::parse_sim_cli(argc, argv, cli); !e.empty())
    return fail(2, e + " (see --help)");
  if (cli.help) {
    std::fputs(sim::sim_cli_help().c_str(), stdout);
    return 0;
  }

  map_io::GridMap map;
  std::vector<Eigen::Vector2d> waypoints;
  if (cli.map_yaml.empty()) {
    map = sim::builtin_floor_plan(cli.resolution);
  } else if (std::string e = map_io::read_ros_map(cli.map_yaml, map); !e.empty()) {
    return fail(2, e);
  }
  if (cli.waypoints_file.empty()) {
    waypoints = sim::builtin_waypoints();
  } else if (std::string e = sim::read_waypoints(cli.waypoints_file, waypoints); !e.empty()) {
    return fail(2, e);
  }
  if (!cli.write_map.empty())
    if (std::string e = map_io::write_ros_map(cli.write_map, map); !e.empty()) return fail(1, e);
  if (!cli.write_map_png.empty())
    if (std::string e = map_picture::write_map_picture(cli.write_map_png, map); !e.empty())
      return fail(1, e);

  sim::LcmLogSink sink(cli.out);
  if (!sink.open_error().empty()) return fail(1, sink.open_error());
  const bool tty = ::isatty(2) != 0;
  sim::ProgressFn progress;
  if (!cli.quiet) {
    progress = [tty](double f, const sim::SimStats& s) {
      std::fprintf(
          stderr,
          "%ssextant-sim: %3.0f%%  %.1f s simulated, %.1f m driven, %lld scans, %lld odometry%s",
          tty ? "\r" : "", 100.0 * f, s.sim_seconds, s.distance,
          static_cast<long long>(s.scan_messages), static_cast<long long>(s.odom_messages),
          tty ? "" : "\n");
      std::fflush(stderr);
    };
  }
  sim::SimStats stats;
  std::vector<sim::TruthSample> truth;
  const std::string err = sim::run_simulation(cli.config, map, waypoints, sink, stats,
                                              cli.truth_tum.empty() ? nullptr : &truth, progress);
  if (tty && !cli.quiet) std::fputc('\n', stderr);
  if (!err.empty()) return fail(err.find(cli.out) == 0 ? 1 : 2, err);
  if (std::string e = sink.finish(); !e.empty()) return fail(1, e);
  if (!cli.truth_tum.empty())
    if (std::string e = sim::write_tum(cli.truth_tum, truth); !e.empty()) return fail(1, e);

  if (stats.poses_in_obstacles > 0)
    std::fprintf(stderr,
                 "sextant-sim: warning: %lld ground-truth poses lie inside occupied cells (check "
                 "the waypoints)\n",
                 static_cast<long long>(stats.poses_in_obstacles));
  if (!cli.quiet) {
    const Eigen::Vector3d& t = stats.final_truth;
    std::fprintf(stderr,
                 "sextant-sim: wrote %s: %.1f s, %.1f m, %d laps; %lld scans, %lld odometry, %lld "
                 "ground truth, "
                 "%lld corrupted; final truth (%.3f, %.3f, %.3f), odometry (%.3f, %.3f, %.3f) in "
                 "its own frame\n",
                 cli.out.c_str(), stats.sim_seconds, stats.distance, stats.laps,
                 static_cast<long long>(stats.scan_messages),
                 static_cast<long long>(stats.odom_messages),
                 static_cast<long long>(stats.truth_messages),
                 static_cast<long long>(stats.corrupted_messages), t.x(), t.y(), t.z(),
                 stats.final_odom.x(), stats.final_odom.y(), stats.final_odom.z());
  }
  return 0;
}
