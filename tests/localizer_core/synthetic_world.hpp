#pragma once
// A small drawn world for the localizer tests: an asymmetric floor plan, a ray-casting laser
// simulation and a drifting odometry, all deterministic from a seed.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "sextant/particle_filter/grid_view.hpp"
#include "sextant/particle_filter/pose2.hpp"
#include "sextant/particle_filter/scan_view.hpp"

namespace sextant::localizer_test {

using particle_filter::Pose2;

struct World {
  int width = 0, height = 0;
  double resolution = 0.05;
  std::vector<std::int8_t> cells;  // 0 free, 100 occupied
  [[nodiscard]] particle_filter::GridView view() const {
    return {width, height, resolution, 0.0, 0.0, cells.data()};
  }
  [[nodiscard]] bool occupied(double x, double y) const {
    const int c = static_cast<int>(std::floor(x / resolution)),
              r = static_cast<int>(std::floor(y / resolution));
    if (c < 0 || r < 0 || c >= width || r >= height) return true;
    return cells[static_cast<std::size_t>(r * width + c)] >= 50;
  }
  void box(double x0, double y0, double x1, double y1) {
    for (int r = 0; r < height; ++r) {
      for (int c = 0; c < width; ++c) {
        const double x = (c + 0.5) * resolution, y = (r + 0.5) * resolution;
        if (x >= x0 && x <= x1 && y >= y0 && y <= y1)
          cells[static_cast<std::size_t>(r * width + c)] = 100;
      }
    }
  }
};

// 16 m x 12 m, 5 cm cells: outer walls, an L-shaped wall, pillars and a couple of rooms, no
// symmetry.
inline World make_world() {
  World w;
  w.width = 320;
  w.height = 240;
  w.cells.assign(static_cast<std::size_t>(w.width * w.height), 0);
  w.box(0.0, 0.0, 16.0, 0.15);
  w.box(0.0, 11.85, 16.0, 12.0);
  w.box(0.0, 0.0, 0.15, 12.0);
  w.box(15.85, 0.0, 16.0, 12.0);
  w.box(5.0, 0.0, 5.15, 4.0);     // wall from the bottom
  w.box(5.0, 4.0, 8.0, 4.15);     // L
  w.box(11.0, 7.0, 11.15, 12.0);  // wall from the top
  w.box(2.0, 8.0, 2.6, 8.6);      // pillars
  w.box(8.5, 8.5, 8.8, 8.8);
  w.box(13.0, 2.0, 14.2, 2.4);
  w.box(3.0, 5.5, 3.3, 6.6);
  return w;
}

// Ray cast by small steps (the world's cells are 5 cm; 1 cm steps lose at most 1 cm).
inline double cast(const World& w, const Pose2& p, double angle, double max_range) {
  const double c = std::cos(p.theta + angle), s = std::sin(p.theta + angle);
  for (double r = 0.0; r < max_range; r += 0.01) {
    if (w.occupied(p.x + r * c, p.y + r * s)) return r;
  }
  return max_range;
}

struct Scan {
  std::vector<float> ranges;
  float angle_min = -1.5707963f, angle_increment = 0.0174533f, range_max = 30.0f;
};

inline Scan simulate_scan(const World& w, const Pose2& p, std::mt19937_64& rng, int beams = 180,
                          double sigma = 0.02) {
  Scan s;
  s.angle_increment = static_cast<float>(3.14159265358979 / beams);
  std::normal_distribution<double> n(0.0, sigma);
  s.ranges.resize(static_cast<std::size_t>(beams));
  for (int i = 0; i < beams; ++i) {
    const double r = cast(w, p, s.angle_min + i * s.angle_increment, s.range_max);
    s.ranges[static_cast<std::size_t>(i)] =
        r >= s.range_max ? s.range_max : static_cast<float>(r + n(rng));
  }
  return s;
}

// A closed tour through the free space: waypoints visited in order at 0.25 m per step.
inline std::vector<Pose2> make_trajectory() {
  const double wp[][2] = {{2.0, 2.0},  {4.0, 2.0},  {4.0, 6.5},  {9.0, 6.0},  {9.5, 2.0},
                          {14.0, 4.5}, {14.0, 9.5}, {12.5, 9.5}, {12.0, 6.0}, {9.5, 6.5},
                          {9.5, 10.0}, {6.5, 9.5},  {1.5, 10.5}, {1.2, 5.0},  {2.0, 2.0}};
  std::vector<Pose2> t;
  for (std::size_t k = 0; k + 1 < std::size(wp); ++k) {
    const double dx = wp[k + 1][0] - wp[k][0], dy = wp[k + 1][1] - wp[k][1];
    const double len = std::hypot(dx, dy), th = std::atan2(dy, dx);
    const int steps = static_cast<int>(std::ceil(len / 0.25));
    for (int i = 0; i < steps; ++i) {
      t.push_back({wp[k][0] + dx * i / steps, wp[k][1] + dy * i / steps, th});
    }
  }
  return t;
}

// Odometry: the true increments with multiplicative noise, integrated from `start` (drifts).
inline std::vector<Pose2> make_odometry(const std::vector<Pose2>& truth, std::mt19937_64& rng,
                                        Pose2 start) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Pose2> odom{start};
  for (std::size_t k = 1; k < truth.size(); ++k) {
    Pose2 d = particle_filter::between(truth[k - 1], truth[k]);
    d.x *= 1.0 + 0.03 * n(rng);
    d.y += 0.01 * n(rng) * std::abs(d.x);
    d.theta += 0.02 * n(rng) * (std::abs(d.theta) + 0.1 * std::abs(d.x));
    odom.push_back(particle_filter::compose(odom.back(), d));
  }
  return odom;
}

// One drive through the world: the true poses, odometry starting at `odom_start` (an odom frame
// other than the map frame) and a simulated scan at every true pose, all from `seed`.
struct SimRun {
  std::vector<Pose2> truth, odom;
  std::vector<Scan> scans;
};

inline SimRun make_sim_run(const World& w, std::uint64_t seed, Pose2 odom_start) {
  SimRun out;
  out.truth = make_trajectory();
  std::mt19937_64 rng(seed);
  out.odom = make_odometry(out.truth, rng, odom_start);
  for (const auto& p : out.truth) out.scans.push_back(simulate_scan(w, p, rng));
  return out;
}

// The filter's view of a simulated scan (range_min 5 cm).
inline particle_filter::ScanView scan_view(const Scan& s, std::int64_t utime) {
  return {utime, s.angle_min, s.angle_increment, 0.05f, s.range_max, s.ranges};
}

}  // namespace sextant::localizer_test
