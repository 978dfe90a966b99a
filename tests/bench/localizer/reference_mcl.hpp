#pragma once
// A straightforward Monte Carlo localization step, written the textbook way, as the baseline
// for the benchmark: array-of-structs particles, fresh std::vectors every update, per-beam
// trigonometry and Gaussian evaluation (no precomputed likelihood table), linear-space
// normalisation through logs, multinomial resampling with std::discrete_distribution.
// It reads the same distance map and computes the same likelihood-field model.
#include <cmath>
#include <random>
#include <vector>

namespace sextant::localizer_bench {

struct RefParticle {
  double x, y, theta, w;
};

struct ReferenceMcl {
  // Distance map [m] per cell, row-major (the same EDT the filter uses).
  std::vector<float> distance;
  int width = 0, height = 0;
  double resolution = 0.05, origin_x = 0.0, origin_y = 0.0;
  double z_hit = 0.95, z_rand = 0.05, z_range = 80.0, sigma = 0.2, max_distance = 2.0;
  double a1 = 0.2, a2 = 0.2, a3 = 0.2, a4 = 0.2;
  std::vector<RefParticle> particles;
  std::mt19937_64 rng{1};

  void update(double rot1, double trans, double rot2, const std::vector<float>& ranges,
              double angle_min, double angle_inc, int max_beams) {
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<RefParticle> moved;
    for (const RefParticle& p : particles) {
      const double r1 = rot1 - std::sqrt(a1 * rot1 * rot1 + a2 * trans * trans) * n(rng);
      const double t =
          trans - std::sqrt(a3 * trans * trans + a4 * (rot1 * rot1 + rot2 * rot2)) * n(rng);
      const double r2 = rot2 - std::sqrt(a1 * rot2 * rot2 + a2 * trans * trans) * n(rng);
      moved.push_back({p.x + t * std::cos(p.theta + r1), p.y + t * std::sin(p.theta + r1),
                       p.theta + r1 + r2, p.w});
    }
    std::vector<int> beams;
    std::vector<int> valid;
    for (int i = 0; i < static_cast<int>(ranges.size()); ++i) {
      if (std::isfinite(ranges[static_cast<std::size_t>(i)]) &&
          ranges[static_cast<std::size_t>(i)] < 81.8f)
        valid.push_back(i);
    }
    const double stride = std::max(1.0, static_cast<double>(valid.size()) / max_beams);
    for (double k = 0;
         k < static_cast<double>(valid.size()) && static_cast<int>(beams.size()) < max_beams;
         k += stride) {
      beams.push_back(valid[static_cast<std::size_t>(k)]);
    }
    std::vector<double> logw;
    for (const RefParticle& p : moved) {
      double lw = 0.0;
      for (int b : beams) {
        const double r = ranges[static_cast<std::size_t>(b)];
        const double a = p.theta + angle_min + b * angle_inc;
        const double x = p.x + r * std::cos(a), y = p.y + r * std::sin(a);
        const int c = static_cast<int>(std::floor((x - origin_x) / resolution));
        const int row = static_cast<int>(std::floor((y - origin_y) / resolution));
        double d = max_distance;
        if (c >= 0 && row >= 0 && c < width && row < height) {
          d = std::min<double>(max_distance, distance[static_cast<std::size_t>(row) * width + c]);
        }
        const double pz =
            z_hit * std::exp(-0.5 * d * d / (sigma * sigma)) / (std::sqrt(2.0 * M_PI) * sigma) +
            z_rand / z_range;
        lw += std::log(pz);
      }
      logw.push_back(lw);
    }
    double mx = -1e300;
    for (double v : logw) mx = std::max(mx, v);
    std::vector<double> w;
    for (double v : logw) w.push_back(std::exp(v - mx));
    std::discrete_distribution<std::size_t> pick(w.begin(), w.end());
    std::vector<RefParticle> next;
    for (std::size_t i = 0; i < moved.size(); ++i) next.push_back(moved[pick(rng)]);
    particles = next;
  }
};

}  // namespace sextant::localizer_bench
