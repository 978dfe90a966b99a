#pragma once
// Command line of sextant-sim: one option table drives parsing, validation and --help.
#include <string>

#include "sextant/sim/simulation.hpp"

namespace sextant::sim {

struct SimCli {
  SimConfig config;
  std::string out;             // LCM log to write (required)
  std::string map_yaml;        // ROS map_server YAML; "" = built-in floor plan
  std::string waypoints_file;  // "" = built-in loop (built-in map only)
  std::string write_map;       // write the ground-truth map here as YAML + PGM
  std::string write_map_png;   // and/or as a PNG picture
  std::string truth_tum;       // ground-truth trajectory in TUM format
  double resolution = 0.05;    // [m] of the built-in floor plan
  bool quiet = false;
  bool help = false;
};

// Parses argv[1..]. "" on success, else "option --name: problem". Accepts "--name value" and
// "--name=value". Cross-field checks (config.validate(), --waypoints with --map) run here too.
[[nodiscard]] std::string parse_sim_cli(int argc, const char* const* argv, SimCli& out);

// Usage text with every option, its meaning and default.
[[nodiscard]] std::string sim_cli_help();

}  // namespace sextant::sim
