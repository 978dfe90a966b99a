// The blocked, clamped likelihood-field loop against an independent per-beam implementation
// with an explicit bounds check (the pre-vectorisation loop): identical fixed-point sums for
// every particle count (block tails), poses and endpoints off every side of the map, NaN and
// huge coordinates.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sextant/particle_filter/measurement_model.hpp"

namespace pf = sextant::particle_filter;

namespace {

// Same float arithmetic as the filter, bounds checked per endpoint.
double oracle(const pf::MeasurementModel& m, double x, double y, double th,
              const std::vector<pf::BeamEndpoint>& beams) {
  const float inv_res = static_cast<float>(1.0 / m.resolution());
  const float c = static_cast<float>(std::cos(th)), s = static_cast<float>(std::sin(th));
  const float gx = static_cast<float>((x - m.origin_x()) / m.resolution()) + 1.0f;
  const float gy = static_cast<float>((y - m.origin_y()) / m.resolution()) + 1.0f;
  const auto fixed = [](float v) { return std::lround(v * pf::MeasurementModel::kLogScale); };
  long sum = 0;
  for (const auto& b : beams) {
    const float ex = b.x * inv_res, ey = b.y * inv_res;
    const float px = gx + c * ex - s * ey, py = gy + s * ex + c * ey;
    const bool inside = px >= 1.0f && px < static_cast<float>(m.width() + 1) && py >= 1.0f &&
                        py < static_cast<float>(m.height() + 1);
    sum += inside ? fixed(m.log_hit_at(static_cast<int>(px) - 1, static_cast<int>(py) - 1))
                  : fixed(m.log_p_outside());
  }
  return static_cast<double>(sum) / pf::MeasurementModel::kLogScale;
}

TEST(LocalizerLikelihoodLanes, MatchesBoundsCheckedLoopExactly) {
  const int w = 53, h = 41;  // odd sizes: no accidental alignment with the 16-particle blocks
  std::mt19937_64 rng(77);
  std::vector<std::int8_t> cells(static_cast<std::size_t>(w * h), 0);
  for (auto& v : cells) v = (rng() % 10 == 0) ? 100 : ((rng() % 7 == 0) ? -1 : 0);
  const pf::MeasurementModel model({}, {w, h, 0.1, -1.3, 2.7, cells.data()});
  std::uniform_real_distribution<double> ux(-2.5, 5.5), uy(1.5, 8.0), ut(-M_PI, M_PI);
  std::uniform_real_distribution<float> ub(-6.0f, 6.0f);
  std::vector<pf::BeamEndpoint> beams;
  for (int b = 0; b < 45; ++b) beams.push_back({ub(rng), ub(rng)});
  beams.push_back({80.0f, 0.0f});  // far off the map
  beams.push_back({-1e6f, 3e5f});  // huge
  for (const std::size_t n : {1u, 15u, 16u, 17u, 37u, 256u}) {
    std::vector<double> x(n), y(n), th(n), out(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = ux(rng);  // about a third of the poses lie off the map on some side
      y[i] = uy(rng);
      th[i] = ut(rng);
    }
    if (n >= 16) {
      x[3] = std::numeric_limits<double>::quiet_NaN();
      y[5] = 1e12;
      x[7] = -1e12;
      th[9] = std::numeric_limits<double>::quiet_NaN();
    }
    model.log_likelihood(x, y, th, beams, 0.0f, 0.0f, out);
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(x[i]) || !std::isfinite(th[i]) || std::abs(x[i]) > 1e9 ||
          std::abs(y[i]) > 1e9) {
        // Undefined pose: every endpoint lands on the border (outside value), nothing crashes.
        EXPECT_DOUBLE_EQ(out[i],
                         static_cast<double>(beams.size()) *
                             std::lround(model.log_p_outside() * pf::MeasurementModel::kLogScale) /
                             pf::MeasurementModel::kLogScale)
            << "n " << n << " i " << i;
        continue;
      }
      EXPECT_DOUBLE_EQ(out[i], oracle(model, x[i], y[i], th[i], beams)) << "n " << n << " i " << i;
    }
  }
}

}  // namespace
