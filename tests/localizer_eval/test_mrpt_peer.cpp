// The MRPT peer (trajectory_eval/mrpt_localization.hpp, -DSEXTANT_WITH_MRPT=ON only) against our
// filter's own models in the drawn world of tests/localizer_core: the same per-scan
// log-likelihood as our likelihood field (so the parameter mapping and the scan geometry are
// right), the motion noise of the Thrun model with and without the weight normalisation, and
// tracking along the drawn tour.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "../localizer_core/synthetic_world.hpp"
#include "sextant/particle_filter/measurement_model.hpp"
#include "sextant/particle_filter/particle_filter.hpp"
#include "sextant/trajectory_eval/mrpt_localization.hpp"

namespace lt = sextant::localizer_test;
namespace pf = sextant::particle_filter;
namespace te = sextant::trajectory_eval;

namespace {

const lt::World& world() {
  static const lt::World w = lt::make_world();
  return w;
}

// The world with its origin moved, so the peer's frame shift is exercised.
constexpr double kOx = -3.3, kOy = 1.7;
pf::GridView shifted_view() {
  pf::GridView v = world().view();
  v.origin_x = kOx;
  v.origin_y = kOy;
  return v;
}
pf::Pose2 shifted(pf::Pose2 p) { return {p.x + kOx, p.y + kOy, p.theta}; }

te::MrptLocalizerConfig config(int particles, int beams, te::MrptMotionModel model) {
  pf::ParticleFilterConfig c;
  c.max_particles = particles;
  c.max_beams = beams;
  return te::mrpt_config_from(c, model);
}

double heading_std(const std::vector<pf::Pose2>& ps, double mean) {
  double s = 0.0;
  for (const auto& p : ps) s += std::pow(pf::wrap_angle(p.theta - mean), 2);
  return std::sqrt(s / static_cast<double>(ps.size()));
}

}  // namespace

// 60 beams, at the true pose and three wrong ones: the sums of the per-beam log-likelihoods
// agree to our table's fixed-point rounding (1/1000 nat per beam) and MRPT's float arithmetic.
// Beams ending within a cell of the map's border are left out: MRPT's x2idx() truncates toward
// zero, so an endpoint up to a cell outside the map scores as the border cell (an outer wall
// here), ours as outside (at max_distance).
TEST(MrptPeer, LogLikelihoodMatchesOurLikelihoodField) {
  std::mt19937_64 rng(5);
  const pf::Pose2 truth{2.0, 2.0, 0.3};
  const lt::Scan scan = lt::simulate_scan(world(), truth, rng, 60);
  const te::MrptLocalizer peer(config(10, 60, te::MrptMotionModel::kThrun), shifted_view());
  const pf::MeasurementModel ours(pf::MeasurementModelConfig{}, shifted_view(), 60);
  const double res = world().resolution, w = world().width * res, h = world().height * res;
  double at_truth = 0.0;
  for (const pf::Pose2& p :
       {truth, pf::Pose2{2.1, 1.95, 0.3}, pf::Pose2{2.0, 2.0, 0.36}, pf::Pose2{1.7, 2.3, 0.1}}) {
    std::vector<pf::BeamEndpoint> beams;
    std::vector<float> ranges = scan.ranges;
    for (std::size_t i = 0; i < ranges.size(); ++i) {
      const float r = ranges[i];
      const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
      const double ex = p.x + r * std::cos(p.theta + a), ey = p.y + r * std::sin(p.theta + a);
      if (!(r < scan.range_max) || ex < res || ey < res || ex > w - res || ey > h - res) {
        ranges[i] = scan.range_max;  // invalid for the peer
        continue;
      }
      beams.push_back({static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a))});
    }
    ASSERT_GE(beams.size(), 45u);
    const pf::Pose2 q = shifted(p);
    double l_ours = 0.0;
    ours.log_likelihood({&q.x, 1}, {&q.y, 1}, {&q.theta, 1}, beams, 0.0f, 0.0f, {&l_ours, 1});
    const double l_mrpt =
        peer.log_likelihood(q, ranges, scan.angle_min, scan.angle_increment, 0.0, scan.range_max);
    EXPECT_NEAR(l_mrpt, l_ours, 0.05)
        << "pose " << p.x << " " << p.y << " " << p.theta << ", " << beams.size() << " beams";
    if (p.x == truth.x && p.y == truth.y && p.theta == truth.theta)
      at_truth = l_mrpt;
    else
      EXPECT_LT(l_mrpt, at_truth - 1.0);  // the wrong poses score clearly lower
  }
}

// One step of 0.5 m forward and 0.1 rad from a set concentrated on one pose, no scan: MRPT
// draws rot1, trans, rot2 with std alfa1 |rot| + alfa2 trans ..., alfa = sqrt(0.1), so the
// heading spreads with std sqrt((a2 0.5)^2 + (a1 0.1 + a2 0.5)^2 + 0.02^2) = 0.248 rad. As
// shipped, every particle receives the action's first sample.
TEST(MrptPeer, ThrunModelSpreadsOnlyWithNormalisedSampleWeights) {
  const double a = std::sqrt(0.1);
  const double expected =
      std::sqrt(std::pow(a * 0.5, 2) + std::pow(a * 0.1 + a * 0.5, 2) + 0.02 * 0.02);
  const pf::Pose2 start = shifted({4.0, 6.0, 0.0});
  for (const te::MrptMotionModel model :
       {te::MrptMotionModel::kThrun, te::MrptMotionModel::kThrunAsShipped}) {
    te::MrptLocalizer peer(config(2000, 30, model), shifted_view());
    peer.init_gaussian(start, Eigen::Matrix3d::Zero());
    peer.update({0.5, 0.0, 0.1}, {}, -1.57, 0.0175, 0.0, 30.0);
    const std::vector<pf::Pose2> ps = peer.particles();
    ASSERT_EQ(ps.size(), 2000u);
    const double s = heading_std(ps, 0.1);
    if (model == te::MrptMotionModel::kThrun) {
      EXPECT_GT(s, 0.8 * expected);
      EXPECT_LT(s, 1.25 * expected);
    } else {
      for (const auto& p : ps) {
        EXPECT_EQ(p.x, ps[0].x);
        EXPECT_EQ(p.theta, ps[0].theta);
      }
    }
  }
}

// The drawn tour (drifting odometry, 180-beam scans every 0.25 m), tracked from the true start
// with both motion models: the peer's mean stays within 0.15 m RMSE of the truth with 1,000
// particles and 30 beams.
TEST(MrptPeer, TracksTheDrawnTour) {
  const lt::SimRun run = lt::make_sim_run(world(), 2024, {10.0, -3.0, 1.0});
  for (const te::MrptMotionModel model :
       {te::MrptMotionModel::kThrun, te::MrptMotionModel::kGaussian}) {
    te::MrptLocalizer peer(config(1000, 30, model), shifted_view());
    peer.init_gaussian(shifted(run.truth[0]),
                       Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.03 * 0.03).asDiagonal());
    double se = 0.0;
    for (std::size_t k = 1; k < run.truth.size(); ++k) {
      const lt::Scan& s = run.scans[k];
      peer.update(pf::between(run.odom[k - 1], run.odom[k]), s.ranges, s.angle_min,
                  s.angle_increment, 0.05, s.range_max);
      EXPECT_EQ(peer.last_scored_points(), 30);
      const pf::Pose2 m = peer.mean(), t = shifted(run.truth[k]);
      se += std::pow(m.x - t.x, 2) + std::pow(m.y - t.y, 2);
    }
    EXPECT_LT(std::sqrt(se / static_cast<double>(run.truth.size() - 1)), 0.15)
        << (model == te::MrptMotionModel::kThrun ? "Thrun" : "Gaussian");
  }
}
