// 2D lidar odometry on scans ray-cast in a synthetic polygon world along a known trajectory:
// drift against ground truth, use of the odometry prediction, zero allocations per step,
// empty scans; the fusion with the odometry against its closed form and in a corridor (the
// odometry along the axis, the scan across it); KISS-ICP's adaptive threshold. Segment errors of
// the evaluation tool against an analytic case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "segment_errors.hpp"
#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/lidar_odometry/lidar_odometry.hpp"
#include "sextant/lidar_odometry/odometry_fusion.hpp"

namespace sextant::lidar_odometry {
namespace {

using V2 = Eigen::Vector2d;
struct Segment {
  V2 a, b;
};

std::vector<Segment> polygon(const std::vector<V2>& c) {
  std::vector<Segment> s;
  for (std::size_t i = 0; i < c.size(); ++i) s.push_back({c[i], c[(i + 1) % c.size()]});
  return s;
}

// An irregular room with two pillars: every direction is constrained.
std::vector<Segment> room_world() {
  auto w = polygon({{-6, -4}, {8, -5}, {9, 3}, {3, 6}, {-5, 5}});
  for (const auto& s : polygon({{1, 0}, {1.6, 0.2}, {1.4, 0.9}, {0.8, 0.7}})) w.push_back(s);
  for (const auto& s : polygon({{-3, -1}, {-2.5, -1.2}, {-2.3, -0.5}})) w.push_back(s);
  return w;
}

// Ray-cast a 360-beam scan (1 deg) from pose; range noise sigma [m].
std::vector<V2> cast(const std::vector<Segment>& world, const Eigen::Isometry2d& pose,
                     std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<V2> pts;
  const V2 o = pose.translation();
  for (int i = 0; i < 360; ++i) {
    const double a = -M_PI + i * M_PI / 180.0;
    const V2 d_local(std::cos(a), std::sin(a));
    const V2 d = pose.linear() * d_local;
    double best = 30.0;
    for (const auto& s : world) {
      // Solve o + t d = a + u (b - a).
      const V2 e = s.b - s.a;
      const double den = d.x() * (-e.y()) - d.y() * (-e.x());
      if (std::abs(den) < 1e-12) continue;
      const V2 r = s.a - o;
      const double t = (r.x() * (-e.y()) - r.y() * (-e.x())) / den;
      const double u = (d.x() * r.y() - d.y() * r.x()) / den;
      if (t > 0 && u >= 0 && u <= 1 && t < best) best = t;
    }
    if (best < 30.0) pts.push_back((best + noise(rng)) * d_local);
  }
  return pts;
}

Eigen::Isometry2d pose2(double x, double y, double th) {
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.linear() = Eigen::Rotation2Dd(th).toRotationMatrix();
  t.translation() = V2(x, y);
  return t;
}

// An elliptic loop (3.5 m x 1.5 m semi-axes) clear of the pillars: ~0.1 m and 1.8 deg per scan.
std::vector<Eigen::Isometry2d> trajectory() {
  std::vector<Eigen::Isometry2d> t;
  for (int k = 0; k < 200; ++k) {
    const double s = k * 2.0 * M_PI / 200.0;
    const double dx = -3.5 * std::sin(s), dy = 1.5 * std::cos(s);
    t.push_back(pose2(3.5 * std::cos(s), 2.5 + 1.5 * std::sin(s), std::atan2(dy, dx)));
  }
  return t;
}

TEST(IcpLidarOdometry, TracksSyntheticLoopWithLowDrift) {
  const auto world = room_world();
  const auto truth = trajectory();
  std::mt19937_64 rng(21);
  LidarOdometryConfig cfg;
  cfg.voxel_size = 0.05;
  LidarOdometry<2> lo(cfg);
  std::normal_distribution<double> odo(0.0, 1.0);
  double path = 0.0;
  std::vector<Eigen::Isometry2d> est, wheel;
  Eigen::Isometry2d wheel_pose = truth[0];
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const auto scan = cast(world, truth[k], rng, 0.01);
    Eigen::Isometry2d delta = Eigen::Isometry2d::Identity();
    if (k > 0) {
      // Wheel odometry: true delta with 5% scale error and heading noise.
      const Eigen::Isometry2d d = truth[k - 1].inverse() * truth[k];
      delta = pose2(1.05 * d.translation().x(), 1.05 * d.translation().y(),
                    std::atan2(d.linear()(1, 0), d.linear()(0, 0)) + 0.01 * odo(rng));
      path += d.translation().norm();
    }
    wheel_pose = wheel_pose * delta;
    const auto r = lo.step(scan, k > 0 ? &delta : nullptr);
    EXPECT_NE(r.status, OdometryStatus::kFallback) << "scan " << k;
    est.push_back(truth[0] * r.pose);
    wheel.push_back(wheel_pose);
  }
  const Eigen::Isometry2d err = truth.back().inverse() * est.back();
  EXPECT_LT(err.translation().norm(), 0.01 * path) << "path " << path;  // < 1% drift
  const auto e = icp_tools::segment_errors(truth, est, 1.0);
  const auto w = icp_tools::segment_errors(truth, wheel, 1.0);
  EXPECT_GT(e.segments, 100u);
  EXPECT_LT(e.mean_translation, w.mean_translation / 3.0);
  EXPECT_LT(e.mean_heading, w.mean_heading / 3.0);
  EXPECT_EQ(lo.counters().registered, truth.size() - 1);
}

TEST(IcpLidarOdometry, ConstantVelocityWithoutOdometry) {
  const auto world = room_world();
  const auto truth = trajectory();
  std::mt19937_64 rng(22);
  LidarOdometryConfig cfg;
  cfg.voxel_size = 0.05;
  LidarOdometry<2> lo(cfg);
  OdometryResult<2> r;
  for (std::size_t k = 0; k < 100; ++k) {
    r = lo.step(cast(world, truth[k], rng, 0.01));
  }
  const Eigen::Isometry2d err = (truth[0].inverse() * truth[99]).inverse() * r.pose;
  EXPECT_LT(err.translation().norm(), 0.1);
  EXPECT_LT(std::abs(std::atan2(err.linear()(1, 0), err.linear()(0, 0))), 0.02);
}

TEST(IcpLidarOdometry, StepDoesNotAllocate) {
  const auto world = room_world();
  const auto truth = trajectory();
  std::mt19937_64 rng(23);
  LidarOdometryConfig cfg;
  LidarOdometry<2> lo(cfg);
  std::vector<std::vector<V2>> scans;
  for (std::size_t k = 0; k < 40; ++k) scans.push_back(cast(world, truth[k], rng, 0.01));
  for (std::size_t k = 0; k < 20; ++k) (void)lo.step(scans[k]);
  AllocationScope scope;
  for (std::size_t k = 20; k < 40; ++k) (void)lo.step(scans[k]);
  EXPECT_EQ(scope.count(), 0u);
}

TEST(IcpLidarOdometry, FusedStepDoesNotAllocate) {
  const auto world = room_world();
  const auto truth = trajectory();
  std::mt19937_64 rng(29);
  LidarOdometry<2> lo(LidarOdometryConfig{});
  std::vector<std::vector<V2>> scans;
  std::vector<Eigen::Isometry2d> deltas;
  for (std::size_t k = 0; k < 40; ++k) {
    scans.push_back(cast(world, truth[k], rng, 0.01));
    deltas.push_back(
        k > 0 ? Eigen::Isometry2d(truth[k - 1].inverse() * truth[k] * pose2(0.01, 0.0, 0.005))
              : Eigen::Isometry2d::Identity());
  }
  for (std::size_t k = 0; k < 20; ++k) (void)lo.step(scans[k], k > 0 ? &deltas[k] : nullptr);
  std::size_t fused = 0;
  AllocationScope scope;
  for (std::size_t k = 20; k < 40; ++k) fused += lo.step(scans[k], &deltas[k]).fused ? 1 : 0;
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(fused, 20u);
}

TEST(IcpLidarOdometry, EmptyScanAndCorridorFallBackWithoutFusion) {
  LidarOdometryConfig cfg;
  cfg.fuse_odometry = false;
  LidarOdometry<2> lo(cfg);
  const std::vector<V2> empty;
  auto r = lo.step(empty);
  EXPECT_EQ(r.status, OdometryStatus::kEmptyScan);
  // Corridor: two long parallel walls, nothing else in range.
  std::vector<Segment> corridor = {{{-100, 1}, {100, 1}}, {{-100, -1}, {100, -1}}};
  std::mt19937_64 rng(24);
  r = lo.step(cast(corridor, pose2(0, 0, 0), rng, 0.0));
  EXPECT_EQ(r.status, OdometryStatus::kInitialized);
  const Eigen::Isometry2d delta = pose2(0.3, 0.0, 0.0);
  r = lo.step(cast(corridor, pose2(0.5, 0, 0), rng, 0.0), &delta);
  EXPECT_EQ(r.status, OdometryStatus::kFallback);
  EXPECT_TRUE(r.degenerate);
  EXPECT_FALSE(r.fused);
  // The prediction is kept along the corridor, with the wheel model's covariance.
  EXPECT_NEAR(r.pose.translation().x(), 0.3, 1e-9);
  EXPECT_TRUE(r.covariance.isApprox(cfg.covariance_scale * wheel_covariance<2>(delta, cfg)));
  EXPECT_EQ(lo.counters().fallbacks, 1u);
  EXPECT_EQ(lo.counters().empty_scans, 1u);
  // NaN points are skipped, not propagated.
  std::vector<V2> with_nan = cast(corridor, pose2(0.6, 0, 0), rng, 0.0);
  with_nan.push_back(V2(std::nan(""), 1.0));
  r = lo.step(with_nan);
  EXPECT_TRUE(r.pose.matrix().allFinite());
}

// The information-weighted combination against its closed form: prior P = diag(p), scan
// information S = diag(s) with s_x = 0 (unobservable axis), scan increment z. Per axis
// x* = s z / (1/p + s), Var = 1 / (1/p + s); along x the prior (0, variance p_x) is kept.
TEST(IcpOdometryFusion, DiagonalCaseMatchesClosedForm) {
  const Eigen::Vector3d p(0.04, 0.01, 0.002), sd(0.0, 1e4, 2e3), z(0.5, -0.03, 0.01);
  const auto f =
      fuse_increment<2>(Eigen::Matrix3d(p.asDiagonal()), z, Eigen::Matrix3d(sd.asDiagonal()));
  for (int i = 0; i < 3; ++i) {
    const double info = 1.0 / p(i) + sd(i);
    EXPECT_NEAR(f.x(i), sd(i) * z(i) / info, 1e-12) << i;
    EXPECT_NEAR(f.covariance(i, i), 1.0 / info, 1e-12) << i;
  }
  EXPECT_EQ(f.x(0), 0.0);
  EXPECT_NEAR(f.covariance(0, 0), p(0), 1e-15);
  // A rotated rank-one scan information constrains only its direction u: x* is the projection
  // of z on u shrunk by s / (1/p + s) (isotropic prior p), nothing along the other direction.
  const Eigen::Vector3d u = Eigen::Vector3d(1.0, 2.0, 0.0).normalized();
  const double s = 500.0, iso = 0.01;
  const auto g = fuse_increment<2>(Eigen::Matrix3d::Identity() * iso, z,
                                   Eigen::Matrix3d(s * u * u.transpose()));
  const Eigen::Vector3d expect = u * (s * u.dot(z) / (1.0 / iso + s));
  EXPECT_LT((g.x - expect).norm(), 1e-12);
}

// A corridor (two parallel walls, nothing else within max_range): the registration's Hessian is
// rank-deficient along the axis. The odometry says 0.3 m along and 0 across with a 0.02 rad
// heading error; the truth is 0.5 m along, 0.05 m across, heading 0. The fused motion keeps the
// odometry along the axis (0.3 m, variance that of the wheel model) and takes the scan across it
// and in heading (0.05 m, 0 rad, variances far below the wheel model's). Noise-free ranges, so
// the line normals are exact and the Hessian's axis row is zero.
TEST(IcpOdometryFusion, CorridorAxisFollowsOdometryCrossAxisFollowsScan) {
  LidarOdometryConfig cfg;
  // Beyond ~5 m the 1-degree beams hit the walls metres apart, and a 6-neighbour normal fit
  // there mixes both walls (a tilted normal that constrains the axis): keep the walls dense.
  cfg.max_range = 4.0;
  LidarOdometry<2> lo(cfg);
  const std::vector<Segment> corridor = {{{-100, 1}, {100, 1}}, {{-100, -1}, {100, -1}}};
  std::mt19937_64 rng(27);
  (void)lo.step(cast(corridor, pose2(0, 0, 0), rng, 0.0));
  const Eigen::Isometry2d delta = pose2(0.3, 0.0, 0.02);
  const auto r = lo.step(cast(corridor, pose2(0.5, 0.05, 0.0), rng, 0.0), &delta);
  ASSERT_EQ(r.status, OdometryStatus::kRegistered) << icp::to_string(r.registration) << " inliers "
                                                   << r.inlier_ratio << " jump " << r.jump_rejected;
  EXPECT_TRUE(r.fused);
  EXPECT_TRUE(r.degenerate);
  EXPECT_NEAR(r.delta.translation().x(), 0.3, 0.01);    // odometry along the axis
  EXPECT_NEAR(r.delta.translation().y(), 0.05, 0.005);  // scan across it
  EXPECT_NEAR(std::atan2(r.delta.linear()(1, 0), r.delta.linear()(0, 0)), 0.0,
              0.003);  // scan heading
  const Eigen::Matrix3d w = cfg.covariance_scale * wheel_covariance<2>(delta, cfg);
  EXPECT_NEAR(r.covariance(0, 0), w(0, 0), 0.05 * w(0, 0));
  EXPECT_LT(r.covariance(1, 1), 0.01 * w(1, 1));
  EXPECT_LT(r.covariance(2, 2), 0.01 * w(2, 2));
  // Without fusion the same registration is degenerate and falls back to the odometry entirely
  // (across the axis too).
  LidarOdometryConfig off = cfg;
  off.fuse_odometry = false;
  LidarOdometry<2> plain(off);
  std::mt19937_64 rng2(27);
  (void)plain.step(cast(corridor, pose2(0, 0, 0), rng2, 0.0));
  const auto q = plain.step(cast(corridor, pose2(0.5, 0.05, 0.0), rng2, 0.0), &delta);
  EXPECT_EQ(q.status, OdometryStatus::kFallback);
  EXPECT_NEAR(q.delta.translation().y(), 0.0, 1e-9);
}

// The wheel model's diagonal: translation variance (a |t|)^2 + f_t^2 per axis, heading
// (b theta)^2 + (c |t|)^2 + f_r^2.
TEST(IcpOdometryFusion, WheelCovarianceModel) {
  LidarOdometryConfig c;
  c.odometry_translation_noise = 0.1;
  c.odometry_rotation_noise = 0.2;
  c.odometry_rotation_per_metre = 0.05;
  c.odometry_translation_floor = 0.01;
  c.odometry_rotation_floor = 0.002;
  const auto w = wheel_covariance<2>(pose2(0.3, 0.4, -0.1), c);
  EXPECT_NEAR(w(0, 0), 0.05 * 0.05 + 1e-4, 1e-15);
  EXPECT_NEAR(w(1, 1), w(0, 0), 0.0);
  EXPECT_NEAR(w(2, 2), 0.02 * 0.02 + 0.025 * 0.025 + 4e-6, 1e-15);
  EXPECT_EQ(w(0, 1), 0.0);
  EXPECT_EQ(w(0, 2), 0.0);
}

// KISS-ICP's adaptive threshold: delta = 2 r_max sin(theta / 2) + |t| of each model deviation,
// sigma = RMS of delta over the samples whose predicted motion reached min_motion.
TEST(IcpAdaptiveThreshold, SigmaIsTheRmsOfTheModelDeviation) {
  AdaptiveThreshold th(2.0, 0.1, 10.0);
  EXPECT_NEAR(th.sigma(), 2.0 / 3.0, 1e-15);  // gate at the initial threshold before samples
  const Eigen::Isometry2d moving = pose2(0.2, 0.0, 0.0), parked = pose2(0.05, 0.0, 0.0);
  th.update<2>(parked, pose2(1.0, 0.0, 0.5));  // below min_motion: ignored
  EXPECT_EQ(th.samples(), 0u);
  th.update<2>(moving, pose2(0.03, 0.04, 0.0));   // delta = 0.05
  th.update<2>(moving, pose2(0.0, 0.0, 0.01));    // delta = 20 sin(0.005)
  th.update<2>(moving, pose2(0.0, -0.1, -0.02));  // delta = 20 sin(0.01) + 0.1
  EXPECT_EQ(th.samples(), 3u);
  const double d1 = 0.05, d2 = 20.0 * std::sin(0.005), d3 = 20.0 * std::sin(0.01) + 0.1;
  EXPECT_NEAR(th.sigma(), std::sqrt((d1 * d1 + d2 * d2 + d3 * d3) / 3.0), 1e-12);
}

// The gate used by step() is 3 sigma of the adaptive threshold (floored at min_threshold): a
// prediction that is consistently 0.15 m short makes it grow to 3 * 0.15 m.
TEST(IcpAdaptiveThreshold, StepGatesAtThreeSigmaOfTheModelDeviation) {
  const auto world = room_world();
  const auto truth = trajectory();
  std::mt19937_64 rng(28);
  LidarOdometryConfig cfg;
  cfg.voxel_size = 0.05;
  cfg.fuse_odometry = false;
  LidarOdometry<2> lo(cfg);
  AdaptiveThreshold expect(cfg.initial_threshold, cfg.min_motion, cfg.max_range);
  OdometryResult<2> r;
  for (std::size_t k = 0; k < 30; ++k) {
    const Eigen::Isometry2d d = k > 0 ? Eigen::Isometry2d(truth[k - 1].inverse() * truth[k])
                                      : Eigen::Isometry2d::Identity();
    const Eigen::Isometry2d predicted = d * pose2(-0.15, 0.0, 0.0);
    r = lo.step(cast(world, truth[k], rng, 0.0), k > 0 ? &predicted : nullptr);
    if (k > 1) {
      EXPECT_NEAR(r.threshold, std::max(3.0 * expect.sigma(), cfg.min_threshold), 1e-12) << k;
    }
    if (r.status == OdometryStatus::kRegistered)
      expect.update<2>(predicted, Eigen::Isometry2d(predicted.inverse() * r.delta));
  }
  EXPECT_NEAR(r.threshold, 3.0 * 0.15, 0.05);
}

// The sanity gate: a prediction 0.6 m off that ICP corrects (the initial gate of 2 m reaches the
// true walls) is accepted without the gate, and rejected (fallback to the prediction, counted)
// with max_correction 0.3 m. The reported correction is the same in both cases and equals the
// distance between the prediction and the truth.
TEST(IcpLidarOdometry, CorrectionGateRejectsJumpsFromThePrediction) {
  const auto world = room_world();
  const Eigen::Isometry2d p0 = pose2(0.0, 2.5, 0.0), p1 = pose2(0.1, 2.5, 0.02);
  const Eigen::Isometry2d wrong = pose2(0.1 + 0.6, 2.5, 0.02);  // 0.6 m ahead of the truth
  const Eigen::Isometry2d predicted = p0.inverse() * wrong;
  double corrections[2] = {0.0, 0.0};
  for (int gated = 0; gated < 2; ++gated) {
    std::mt19937_64 rng(25);
    LidarOdometryConfig cfg;
    cfg.voxel_size = 0.05;
    cfg.max_correction = gated ? 0.3 : 0.0;
    LidarOdometry<2> lo(cfg);
    (void)lo.step(cast(world, p0, rng, 0.0));
    const auto r = lo.step(cast(world, p1, rng, 0.0), &predicted);
    const Eigen::Isometry2d truth = p0.inverse() * p1;
    corrections[gated] = r.correction;
    EXPECT_NEAR(r.correction, 0.6,
                0.05);  // ICP stops within a few cm of the truth (epsilon 1e-4 per step)
    EXPECT_EQ(r.jump_rejected, gated == 1);
    if (gated) {
      EXPECT_EQ(r.status, OdometryStatus::kFallback);
      EXPECT_LT((r.delta.translation() - predicted.translation()).norm(), 1e-9);
      EXPECT_EQ(lo.counters().rejected_jumps, 1u);
      EXPECT_EQ(lo.counters().fallbacks, 1u);
    } else {
      EXPECT_EQ(r.status, OdometryStatus::kRegistered);
      EXPECT_LT((r.delta.translation() - truth.translation()).norm(), 0.05);
      EXPECT_EQ(lo.counters().rejected_jumps, 0u);
    }
  }
  EXPECT_NEAR(corrections[0], corrections[1], 1e-12);
  // A rotation beyond max_correction_angle is rejected the same way.
  std::mt19937_64 rng(26);
  LidarOdometryConfig cfg;
  cfg.voxel_size = 0.05;
  cfg.max_correction_angle = 0.1;
  LidarOdometry<2> lo(cfg);
  (void)lo.step(cast(world, p0, rng, 0.0));
  const Eigen::Isometry2d turned = p0.inverse() * pose2(0.1, 2.5, 0.02 + 0.25);
  const auto r = lo.step(cast(world, p1, rng, 0.0), &turned);
  EXPECT_NEAR(r.correction_angle, 0.25, 0.01);
  EXPECT_TRUE(r.jump_rejected);
  EXPECT_EQ(r.status, OdometryStatus::kFallback);
}

TEST(IcpLidarOdometry, ConfigValidation) {
  EXPECT_EQ(LidarOdometryConfig{}.validate(), "");
  LidarOdometryConfig c;
  c.voxel_size = 0.0;
  EXPECT_NE(c.validate().find("voxel_size"), std::string::npos);
  EXPECT_THROW(LidarOdometry<2>{c}, std::invalid_argument);
  c = LidarOdometryConfig{};
  c.max_range = 0.05;
  EXPECT_NE(c.validate().find("max_range"), std::string::npos);
  c = LidarOdometryConfig{};
  c.max_correction = std::nan("");
  EXPECT_NE(c.validate().find("max_correction"), std::string::npos);
  c = LidarOdometryConfig{};
  c.source_voxel_ratio = 0.0;
  EXPECT_NE(c.validate().find("source_voxel_ratio"), std::string::npos);
}

TEST(IcpLidarOdometry, MethodDefaultsPerDimension) {
  // Unset method: point-to-line in 2D (measured default, tools/icp_tools/README.md), the
  // KISS-ICP point-to-point in 3D; an explicit method wins in both.
  const LidarOdometryConfig c;
  EXPECT_FALSE(c.method.has_value());
  EXPECT_EQ(c.method_for(2), icp::IcpMethod::kPointToPlane);
  EXPECT_EQ(c.method_for(3), icp::IcpMethod::kPointToPoint);
  LidarOdometryConfig p = c, q = c;
  p.method = icp::IcpMethod::kPointToPoint;
  q.method = icp::IcpMethod::kPointToPlane;
  EXPECT_EQ(p.method_for(2), icp::IcpMethod::kPointToPoint);
  EXPECT_EQ(q.method_for(3), icp::IcpMethod::kPointToPlane);
  // The core really runs the default: a default 2D run is bit-identical to an explicit
  // point-to-line run on the same scans and differs from a point-to-point run.
  const auto world = room_world();
  const auto truth = trajectory();
  std::mt19937_64 rng(24);
  std::vector<std::vector<V2>> scans;
  for (std::size_t k = 0; k < 15; ++k) scans.push_back(cast(world, truth[k], rng, 0.01));
  LidarOdometry<2> by_default(c), by_line(q), by_point(p);
  double max_line_diff = 0.0, max_point_diff = 0.0;
  for (const auto& scan : scans) {
    const auto d = by_default.step(scan), l = by_line.step(scan), t = by_point.step(scan);
    max_line_diff =
        std::max(max_line_diff, (d.pose.matrix() - l.pose.matrix()).cwiseAbs().maxCoeff());
    max_point_diff =
        std::max(max_point_diff, (d.pose.matrix() - t.pose.matrix()).cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(max_line_diff, 0.0);
  EXPECT_GT(max_point_diff, 1e-9);
}

TEST(IcpSegmentErrors, AnalyticHeadingBias) {
  // Reference: straight line, 0.1 m per pose. Estimate: same steps with a heading bias of
  // b rad per step. Over a segment of n steps the relative heading error is n b exactly.
  const double b = 0.001;
  std::vector<Eigen::Isometry2d> ref, est;
  Eigen::Isometry2d e = Eigen::Isometry2d::Identity();
  for (int k = 0; k < 200; ++k) {
    ref.push_back(pose2(0.1 * k, 0, 0));
    est.push_back(e);
    e = e * pose2(0.1, 0, b);
  }
  const auto s = icp_tools::segment_errors(ref, est, 1.0);
  // Path length reaches 1.0 m after 10 steps (up to rounding: 10 or 11 steps).
  EXPECT_GT(s.segments, 180u);
  EXPECT_NEAR(s.mean_heading, 10 * b, 1.01 * b);
  const auto zero = icp_tools::segment_errors(ref, ref, 1.0);
  EXPECT_DOUBLE_EQ(zero.mean_translation, 0.0);
  EXPECT_DOUBLE_EQ(zero.mean_heading, 0.0);
}

TEST(IcpSegmentErrors, Analytic3DScaleAndRotationBias) {
  // Reference: 0.1 m steps along a line tilted out of the plane. Estimate: steps 2% too long
  // with a rotation bias of b rad per step about a fixed axis. Over a segment of n steps the
  // relative rotation error is n b exactly; with b = 0 the translation error is 0.02 * n * 0.1.
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 0.5, 0.2).normalized();
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  for (const double b : {0.0, 0.002}) {
    std::vector<Eigen::Isometry3d> ref, est;
    Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.translation() = 0.102 * dir;
    step.linear() = Eigen::AngleAxisd(b, axis).toRotationMatrix();
    for (int k = 0; k < 200; ++k) {
      Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
      g.translation() = 0.1 * k * dir;
      ref.push_back(g);
      est.push_back(e);
      e = e * step;
    }
    const auto s = icp_tools::segment_errors(ref, est, 1.0);
    ASSERT_GT(s.segments, 180u);
    // 1.0 m is reached after 10 steps (11 when rounding puts the 10-step path just below 1.0).
    EXPECT_NEAR(s.mean_heading, 10.0 * b, 1.01 * b + 1e-12);
    if (b == 0.0) {
      EXPECT_NEAR(s.mean_translation, 0.02, 0.0021);
    }
  }
  std::vector<Eigen::Isometry3d> same(50, Eigen::Isometry3d::Identity());
  for (int k = 0; k < 50; ++k) same[static_cast<std::size_t>(k)].translation().x() = 0.1 * k;
  const auto zero = icp_tools::segment_errors(same, same, 1.0);
  EXPECT_GT(zero.segments, 30u);
  EXPECT_DOUBLE_EQ(zero.mean_translation, 0.0);
  EXPECT_NEAR(zero.mean_heading, 0.0, 1e-7);
}

TEST(IcpSegmentErrors, ParseSegmentLengths) {
  std::vector<double> l;
  EXPECT_EQ(icp_tools::parse_segment_lengths("1,10", l), "");
  EXPECT_EQ(l, (std::vector<double>{1.0, 10.0}));
  EXPECT_EQ(icp_tools::parse_segment_lengths("2.5", l), "");
  EXPECT_EQ(l, (std::vector<double>{2.5}));
  EXPECT_EQ(icp_tools::parse_segment_lengths("1,x", l), "'x' is not a positive number");
  EXPECT_EQ(icp_tools::parse_segment_lengths("1,,10", l), "'' is not a positive number");
  EXPECT_EQ(icp_tools::parse_segment_lengths("10,", l), "'' is not a positive number");
  EXPECT_EQ(icp_tools::parse_segment_lengths("0", l), "'0' is not a positive number");
  EXPECT_EQ(icp_tools::parse_segment_lengths("-1", l), "'-1' is not a positive number");
  EXPECT_EQ(icp_tools::parse_segment_lengths("inf", l), "'inf' is not a positive number");
  EXPECT_EQ(icp_tools::parse_segment_lengths("", l), "'' is not a positive number");
}

}  // namespace
}  // namespace sextant::lidar_odometry
