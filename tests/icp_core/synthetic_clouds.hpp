#pragma once
// Seeded synthetic clouds for the ICP tests: points on the walls of an irregular room (2D) or
// on the faces of boxes and a sphere (3D), so both point-to-point and point-to-plane are
// well constrained.
#include <random>
#include <vector>

#include "sextant/icp/rigid_types.hpp"

namespace sextant::icp::test {

inline std::vector<Vec<2>> room_2d(std::size_t n, std::mt19937_64& rng) {
  // Closed polygon with non-parallel walls of different lengths [m].
  const std::vector<Vec<2>> corners = {{0, 0}, {6, 0}, {7, 3}, {4, 5}, {1, 4.5}, {-1, 2}};
  std::uniform_int_distribution<std::size_t> wall(0, corners.size() - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec<2>> out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t w = wall(rng);
    const Vec<2>& a = corners[w];
    const Vec<2>& b = corners[(w + 1) % corners.size()];
    out.push_back(a + u(rng) * (b - a) - Vec<2>(3, 2));
  }
  return out;
}

inline std::vector<Vec<3>> scene_3d(std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 6);
  std::vector<Vec<3>> out;
  for (std::size_t i = 0; i < n; ++i) {
    const int k = kind(rng);
    const double a = u(rng), b = u(rng);
    switch (k) {
      case 0:
        out.emplace_back(2.0 * a, 2.0 * b, -1.0);
        break;  // floor
      case 1:
        out.emplace_back(-2.0, 2.0 * a, 0.5 * b);
        break;  // wall x
      case 2:
        out.emplace_back(2.0 * a, 2.0, 0.5 * b);
        break;  // wall y
      case 3:
        out.emplace_back(0.5 + 0.3 * a, -0.5 + 0.3 * b, 0.2);
        break;  // box top
      case 4:
        out.emplace_back(0.2, -0.5 + 0.3 * a, -0.5 + 0.7 * b);
        break;    // box side
      default: {  // sphere
        Vec<3> d(u(rng), u(rng), u(rng));
        if (d.norm() < 1e-3) d = Vec<3>(1, 0, 0);
        out.push_back(Vec<3>(-0.8, 0.8, -0.4) + 0.4 * d.normalized());
      }
    }
  }
  return out;
}

template <int D>
Isometry<D> random_motion(std::mt19937_64& rng, double max_translation, double max_angle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Isometry<D> t = Isometry<D>::Identity();
  if constexpr (D == 2) {
    t.linear() = Eigen::Rotation2D<double>(max_angle * u(rng)).toRotationMatrix();
    t.translation() = Vec<2>(u(rng), u(rng)) * max_translation / std::sqrt(2.0);
  } else {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    t.linear() = Eigen::AngleAxisd(max_angle * u(rng), axis).toRotationMatrix();
    t.translation() = Vec<3>(u(rng), u(rng), u(rng)) * max_translation / std::sqrt(3.0);
  }
  return t;
}

}  // namespace sextant::icp::test
