#include "sextant/sim/floor_plan.hpp"

#include <algorithm>
#include <cmath>

namespace sextant::sim {

namespace {

constexpr double kWallThickness = 0.15;  // [m] typical interior wall
constexpr double kDoorWidth = 1.0;       // [m]

struct Segment {
  Eigen::Vector2d a, b;
};

// A straight wall from a to b with 1 m door gaps centred at `doors` (distances along the wall
// from a): split into the solid pieces between the gaps.
void add_wall(std::vector<Segment>& out, Eigen::Vector2d a, Eigen::Vector2d b,
              std::vector<double> doors = {}) {
  const double len = (b - a).norm();
  const Eigen::Vector2d dir = (b - a) / len;
  std::sort(doors.begin(), doors.end());
  double s = 0.0;
  for (double d : doors) {
    const double gap0 = d - kDoorWidth / 2, gap1 = d + kDoorWidth / 2;
    if (gap0 > s) out.push_back({a + s * dir, a + gap0 * dir});
    s = gap1;
  }
  if (s < len) out.push_back({a + s * dir, b});
}

void add_box(std::vector<Segment>& out, double x0, double y0, double x1, double y1) {
  add_wall(out, {x0, y0}, {x1, y0});
  add_wall(out, {x1, y0}, {x1, y1});
  add_wall(out, {x1, y1}, {x0, y1});
  add_wall(out, {x0, y1}, {x0, y0});
}

double distance_to_segment(const Eigen::Vector2d& p, const Segment& s) {
  const Eigen::Vector2d ab = s.b - s.a;
  const double t = std::clamp((p - s.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (s.a + t * ab)).norm();
}

}  // namespace

map_io::GridMap builtin_floor_plan(double resolution) {
  std::vector<Segment> walls;
  // Outer walls of the 30 x 20 m building.
  add_box(walls, 0, 0, 30, 20);
  // Outer edge of the corridor ring [3,27] x [3,17], with the doors of the outer rooms.
  add_wall(walls, {0, 3}, {30, 3}, {7.5, 15.0, 22.5});  // bottom rooms' doors at x = 7.5, 15, 22.5
  add_wall(walls, {0, 17}, {30, 17}, {7.5, 12.5, 22.5});  // top rooms' doors at x = 7.5, 12.5, 22.5
  add_wall(walls, {3, 3}, {3, 17}, {7.0});                // left room door at y = 10
  add_wall(walls, {27, 3}, {27, 17}, {7.0});              // right room door at y = 10
  add_wall(walls, {10, 0}, {10, 3});                      // bottom rooms split
  add_wall(walls, {20, 0}, {20, 3});
  add_wall(walls, {10, 17}, {10, 20});  // top rooms split
  add_wall(walls, {20, 17}, {20, 20});
  // Central block [6,24] x [6,14]: room A (x < 15) door below at x = 10.5, room B door above at
  // x = 19.5, and a door between them at y = 10 (a second loop).
  add_wall(walls, {6, 6}, {24, 6}, {4.5});
  add_wall(walls, {24, 6}, {24, 14});
  add_wall(walls, {24, 14}, {6, 14}, {4.5});
  add_wall(walls, {6, 14}, {6, 6});
  add_wall(walls, {15, 6}, {15, 14}, {4.0});
  // Pillars (0.6 m square) in rooms A and B.
  add_box(walls, 8.0, 11.0, 8.6, 11.6);
  add_box(walls, 21.4, 7.4, 22.0, 8.0);

  map_io::GridMap map;
  map.resolution = resolution;
  map.origin_x = -1.0;
  map.origin_y = -1.0;
  map.origin_yaw = 0.0;
  map.resize(static_cast<int>(std::lround(32.0 / resolution)),
             static_cast<int>(std::lround(22.0 / resolution)));
  auto centre = [&](int col, int row) {
    return Eigen::Vector2d(map.origin_x + (col + 0.5) * resolution,
                           map.origin_y + (row + 0.5) * resolution);
  };
  for (int row = 0; row < map.height; ++row) {
    for (int col = 0; col < map.width; ++col) {
      const Eigen::Vector2d c = centre(col, row);
      map.at(col, row) =
          (c.x() > 0 && c.x() < 30 && c.y() > 0 && c.y() < 20) ? map_io::kFree : map_io::kUnknown;
    }
  }
  // A cell is wall when its centre is within half a thickness of a wall segment; only the
  // cells in each segment's bounding box can be.
  const double half = kWallThickness / 2;
  for (const Segment& s : walls) {
    const Eigen::Vector2d lo = s.a.cwiseMin(s.b).array() - half,
                          hi = s.a.cwiseMax(s.b).array() + half;
    const int c0 =
        std::max(0, static_cast<int>(std::floor((lo.x() - map.origin_x) / resolution)) - 1);
    const int c1 = std::min(map.width - 1,
                            static_cast<int>(std::ceil((hi.x() - map.origin_x) / resolution)) + 1);
    const int r0 =
        std::max(0, static_cast<int>(std::floor((lo.y() - map.origin_y) / resolution)) - 1);
    const int r1 = std::min(map.height - 1,
                            static_cast<int>(std::ceil((hi.y() - map.origin_y) / resolution)) + 1);
    for (int row = r0; row <= r1; ++row)
      for (int col = c0; col <= c1; ++col)
        if (distance_to_segment(centre(col, row), s) <= half) map.at(col, row) = map_io::kOccupied;
  }
  return map;
}

std::vector<Eigen::Vector2d> builtin_waypoints() {
  // Corridor centre lines: y = 4.5 (bottom), x = 25.5 (right), y = 15.5 (top), x = 4.5 (left).
  // Each detour goes straight through a door centre and back.
  return {
      {4.5, 4.5},                                // start, heading east
      {10.5, 4.5},  {10.5, 9.0},  {10.5, 4.5},   // room A through its bottom door
      {15.0, 4.5},  {15.0, 1.5},  {15.0, 4.5},   // bottom middle room
      {25.5, 4.5},  {25.5, 10.0}, {28.5, 10.0},  // right room
      {25.5, 10.0}, {25.5, 15.5}, {19.5, 15.5},
      {19.5, 10.0}, {19.5, 15.5},                // room B through its top door
      {12.5, 15.5}, {12.5, 18.5}, {12.5, 15.5},  // top middle room
      {4.5, 15.5},  {4.5, 10.0},  {1.5, 10.0},   // left room
      {4.5, 10.0},                               // then back to the start (loop closure)
  };
}

}  // namespace sextant::sim
