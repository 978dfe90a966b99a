#pragma once
// The built-in world: a 30 m x 20 m single-storey building drawn at `resolution`.
//   - a 3 m wide corridor ring (the loop) around a central block of two rooms (A, B),
//     which connect to each other and to the corridor through 1 m doors;
//   - three rooms along the bottom, three along the top, one left, one right, each with a door
//     onto the corridor; two pillars in the central rooms for structure.
// Walls are 0.15 m thick; inside the building is free (0), walls occupied (100), the 1 m margin
// outside the outer wall unknown (-1). Map frame: building corner at (0, 0), map origin (-1, -1).
// builtin_waypoints() is a collision-free loop through the corridor ring that visits six rooms.
#include <Eigen/Core>
#include <vector>

#include "sextant/io/grid_map.hpp"

namespace sextant::sim {

[[nodiscard]] map_io::GridMap builtin_floor_plan(double resolution = 0.05);

// [m] map frame. The robot starts on the first, heading to the second, and returns to the
// first at the end of each lap.
[[nodiscard]] std::vector<Eigen::Vector2d> builtin_waypoints();

}  // namespace sextant::sim
