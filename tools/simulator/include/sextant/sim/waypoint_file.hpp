#pragma once
// Waypoint files: one "x y" pair per line [m, map frame]; blank lines and '#' comments are
// ignored. At least two waypoints. The robot starts on the first, heading to the second, and
// drives back to the first at the end of each lap.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sextant::sim {

// Returns "" on success, else "<name>:<line>: <problem>" (or "<name>: <problem>").
[[nodiscard]] std::string parse_waypoints(std::string_view text, std::string_view name,
                                          std::vector<Eigen::Vector2d>& out);
[[nodiscard]] std::string read_waypoints(const std::filesystem::path& path,
                                         std::vector<Eigen::Vector2d>& out);

}  // namespace sextant::sim
