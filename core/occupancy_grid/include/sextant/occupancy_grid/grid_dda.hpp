#pragma once
// 4-connected grid traversal of the exact segment between two points (Amanatides & Woo 1987,
// "A fast voxel traversal algorithm for ray tracing"), the 2D analogue of OctoMap's
// OcTreeBaseImpl::computeRayKeys. Coordinates are in cell units (x / resolution from the grid
// origin): cell (c, r) covers [c, c+1) x [r, r+1).
//
// Visits the cells the segment passes through from the start point's cell, end cell excluded,
// exactly |c1 - c0| + |r1 - r0| cells. Monotone by construction: an axis whose end coordinate is
// reached is never stepped again, so float rounding cannot overshoot the end cell (OctoMap
// guards the same case with a "t > length" check). On an exact corner crossing (tMax equal)
// the y axis steps first, as in OctoMap (x is chosen only when tMax_x < tMax_y strictly).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

namespace sextant::occupancy_grid {

struct DdaSteps {
  int nx = 0;  // x steps to take
  int ny = 0;  // y steps to take
  int sx = 0;  // +-1
  int sy = 0;  // +-1
  double t_max_x = 0.0;
  double t_max_y = 0.0;
  double t_delta_x = 0.0;
  double t_delta_y = 0.0;
};

// (u0, v0) -> (u1, v1) in cell units; (c0, r0), (c1, r1) = their floor cells.
[[nodiscard]] inline DdaSteps make_dda_steps(double u0, double v0, double u1, double v1, int c0,
                                             int r0, int c1, int r1) noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  DdaSteps s;
  const double dx = u1 - u0;
  const double dy = v1 - v0;
  s.nx = std::abs(c1 - c0);
  s.ny = std::abs(r1 - r0);
  s.sx = c1 >= c0 ? 1 : -1;
  s.sy = r1 >= r0 ? 1 : -1;
  if (dx > 0.0) {
    s.t_max_x = (c0 + 1 - u0) / dx;
    s.t_delta_x = 1.0 / dx;
  } else if (dx < 0.0) {
    s.t_max_x = (c0 - u0) / dx;
    s.t_delta_x = -1.0 / dx;
  } else {
    s.t_max_x = s.t_delta_x = kInf;
  }
  if (dy > 0.0) {
    s.t_max_y = (r0 + 1 - v0) / dy;
    s.t_delta_y = 1.0 / dy;
  } else if (dy < 0.0) {
    s.t_max_y = (r0 - v0) / dy;
    s.t_delta_y = -1.0 / dy;
  } else {
    s.t_max_y = s.t_delta_y = kInf;
  }
  return s;
}

// Calls visit(c, r) for each traversed cell, start cell first, end cell excluded.
template <class Visit>
inline void dda_visit(double u0, double v0, double u1, double v1, Visit&& visit) {
  int c = static_cast<int>(std::floor(u0));
  int r = static_cast<int>(std::floor(v0));
  const int c1 = static_cast<int>(std::floor(u1));
  const int r1 = static_cast<int>(std::floor(v1));
  DdaSteps s = make_dda_steps(u0, v0, u1, v1, c, r, c1, r1);
  int nx = s.nx;
  int ny = s.ny;
  while (nx + ny > 0) {
    visit(c, r);
    // Step x when its border comes strictly first or y is exhausted.
    const bool step_x = ny == 0 || (nx > 0 && s.t_max_x < s.t_max_y);
    if (step_x) {
      c += s.sx;
      s.t_max_x += s.t_delta_x;
      --nx;
    } else {
      r += s.sy;
      s.t_max_y += s.t_delta_y;
      --ny;
    }
  }
}

}  // namespace sextant::occupancy_grid
