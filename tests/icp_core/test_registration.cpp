// ICP registration: closed form vs Eigen::umeyama, recovery of seeded random motions in 2D and
// 3D, zero allocations per registration, bad clouds, degeneracy, over-limit clouds.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/icp/closed_form_alignment.hpp"
#include "sextant/icp/registration.hpp"
#include "synthetic_clouds.hpp"

namespace sextant::icp {
namespace {

template <int D>
std::vector<Vec<D>> transformed(const std::vector<Vec<D>>& pts, const Isometry<D>& t) {
  std::vector<Vec<D>> out;
  for (const auto& p : pts) out.push_back(t * p);
  return out;
}

template <int D>
void check_umeyama(std::uint64_t seed, bool coplanar) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec<D>> src, dst;
  const Isometry<D> t = test::random_motion<D>(rng, 3.0, 3.0);
  // Dynamic-size oracle input (GCC 12 raises a false -Wstringop-overread on the 2-row fixed form).
  Eigen::MatrixXd ms(D, 50), md(D, 50);
  for (int i = 0; i < 50; ++i) {
    Vec<D> p;
    for (int d = 0; d < D; ++d) p[d] = g(rng);
    if (coplanar) p[D - 1] = 0.0;  // the case where a naive SVD returns a reflection
    const Vec<D> noise = Vec<D>::NullaryExpr([&] { return 0.05 * g(rng); });
    src.push_back(p);
    dst.push_back(t * p + noise);
    ms.col(i) = src.back();
    md.col(i) = dst.back();
  }
  Isometry<D> ours;
  ASSERT_TRUE(align_closed_form<D>(src, dst, {}, ours));
  const Eigen::MatrixXd ref = Eigen::umeyama(ms, md, false);
  EXPECT_LT((ours.matrix() - ref).cwiseAbs().maxCoeff(), 1e-9) << "seed " << seed;
  EXPECT_GT(ours.linear().determinant(), 0.0);
}

TEST(IcpClosedForm, MatchesUmeyamaTo1e9) {
  for (std::uint64_t s = 0; s < 50; ++s) {
    check_umeyama<2>(s, false);
    check_umeyama<3>(s, false);
    check_umeyama<3>(100 + s, true);
  }
}

TEST(IcpClosedForm, WeightsEqualRepetition) {
  // Integer weights must equal repeating the pair that many times (independent formulation).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2, 2);
  std::vector<Vec<3>> s, d, s_rep, d_rep;
  std::vector<double> w;
  const Isometry<3> t = test::random_motion<3>(rng, 1.0, 1.0);
  for (int i = 0; i < 30; ++i) {
    const Vec<3> p(u(rng), u(rng), u(rng));
    const Vec<3> q = t * p + Vec<3>(u(rng), u(rng), u(rng)) * 0.1;
    const int k = 1 + i % 4;
    s.push_back(p);
    d.push_back(q);
    w.push_back(k);
    for (int j = 0; j < k; ++j) {
      s_rep.push_back(p);
      d_rep.push_back(q);
    }
  }
  Isometry<3> a, b;
  ASSERT_TRUE(align_closed_form<3>(s, d, w, a));
  ASSERT_TRUE(align_closed_form<3>(s_rep, d_rep, {}, b));
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

template <int D>
void check_recovery(IcpMethod method, RobustKernel kernel) {
  IcpConfig cfg;
  cfg.method = method;
  cfg.kernel = kernel;
  cfg.max_correspondence_distance = 1.0;
  cfg.max_iterations = 100;
  cfg.translation_epsilon = 1e-10;
  cfg.rotation_epsilon = 1e-10;
  cfg.max_points = 4000;
  Registration<D> reg(cfg);
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    std::mt19937_64 rng(1000 + seed);
    // Target and source sample the same surfaces independently (no exact point pairs).
    const auto target = [&] {
      if constexpr (D == 2)
        return test::room_2d(3000, rng);
      else
        return test::scene_3d(3000, rng);
    }();
    auto surface = [&] {
      if constexpr (D == 2)
        return test::room_2d(1500, rng);
      else
        return test::scene_3d(1500, rng);
    }();
    const Isometry<D> truth = test::random_motion<D>(rng, 0.2, 0.1);  // target_T_source
    const auto source = transformed<D>(surface, truth.inverse());
    ASSERT_EQ(reg.set_target(target), RegistrationStatus::kOk);
    const auto r = reg.align(source, Isometry<D>::Identity());
    ASSERT_EQ(r.status, RegistrationStatus::kOk) << to_string(r.status);
    const Isometry<D> err = truth.inverse() * r.transform;
    // Independent samplings of the surfaces bias point-to-point by the sample spacing (~5 cm
    // here); point-to-plane slides along surfaces and is tighter. Bounds are far below the motion.
    const bool p2p = method == IcpMethod::kPointToPoint;
    EXPECT_LT(err.translation().norm(), p2p ? 0.02 : 0.005) << "seed " << seed;
    EXPECT_LT(rotation_angle<D>(err.linear()), p2p ? 0.01 : 0.003) << "seed " << seed;
    EXPECT_GT(r.inlier_ratio, 0.95);
    EXPECT_FALSE(r.degenerate);
    EXPECT_TRUE(r.covariance.allFinite());
    EXPECT_GT(r.covariance.diagonal().minCoeff(), 0.0);
  }
}

TEST(IcpRegistration, Recovers2DPointToPoint) {
  check_recovery<2>(IcpMethod::kPointToPoint, RobustKernel::kNone);
}
TEST(IcpRegistration, Recovers2DPointToLine) {
  check_recovery<2>(IcpMethod::kPointToPlane, RobustKernel::kHuber);
}
TEST(IcpRegistration, Recovers3DPointToPoint) {
  check_recovery<3>(IcpMethod::kPointToPoint, RobustKernel::kCauchy);
}
TEST(IcpRegistration, Recovers3DPointToPlane) {
  check_recovery<3>(IcpMethod::kPointToPlane, RobustKernel::kGemanMcClure);
}

TEST(IcpRegistration, ExactPairsConvergeToMachinePrecision) {
  // Source = exact copy of the target moved: point-to-point must land on the truth.
  std::mt19937_64 rng(3);
  const auto target = test::scene_3d(2000, rng);
  const Isometry<3> truth = test::random_motion<3>(rng, 0.05, 0.03);
  const auto source = transformed<3>(target, truth.inverse());
  IcpConfig cfg;
  cfg.max_points = 2000;
  cfg.max_iterations = 200;
  cfg.translation_epsilon = 0.0;
  cfg.rotation_epsilon = 0.0;
  Registration<3> reg(cfg);
  ASSERT_EQ(reg.set_target(target), RegistrationStatus::kOk);
  const auto r = reg.align(source, Isometry<3>::Identity());
  ASSERT_EQ(r.status, RegistrationStatus::kOk);
  EXPECT_LT((r.transform.matrix() - truth.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(r.rmse, 1e-9);
  EXPECT_DOUBLE_EQ(r.inlier_ratio, 1.0);
}

TEST(IcpRegistration, InitialGuessIsUsed) {
  // A motion far beyond the correspondence gate is recovered only from a nearby guess.
  std::mt19937_64 rng(8);
  const auto target = test::room_2d(2000, rng);
  Isometry<2> truth = Isometry<2>::Identity();
  truth.translation() = Vec<2>(1.5, -1.0);
  truth.linear() = Eigen::Rotation2D<double>(0.6).toRotationMatrix();
  const auto source = transformed<2>(test::room_2d(1000, rng), truth.inverse());
  IcpConfig cfg;
  cfg.max_points = 2000;
  cfg.max_correspondence_distance = 0.3;
  Registration<2> reg(cfg);
  ASSERT_EQ(reg.set_target(target), RegistrationStatus::kOk);
  Isometry<2> guess = truth;
  guess.translation() += Vec<2>(0.1, 0.05);
  const auto good = reg.align(source, guess);
  ASSERT_EQ(good.status, RegistrationStatus::kOk);
  EXPECT_LT((truth.inverse() * good.transform).translation().norm(), 0.01);
  const auto bad = reg.align(source, Isometry<2>::Identity());
  const bool failed = bad.status != RegistrationStatus::kOk ||
                      (truth.inverse() * bad.transform).translation().norm() > 0.1;
  EXPECT_TRUE(failed);
}

TEST(IcpRegistration, ZeroAllocationsPerRegistration) {
  std::mt19937_64 rng(9);
  IcpConfig cfg;
  cfg.max_points = 3000;
  cfg.voxel_size = 0.05;
  cfg.method = IcpMethod::kPointToPlane;
  Registration<3> reg(cfg);
  const auto target = test::scene_3d(3000, rng);
  const auto source =
      transformed<3>(test::scene_3d(2500, rng), test::random_motion<3>(rng, 0.1, 0.05));
  ASSERT_EQ(reg.set_target(target), RegistrationStatus::kOk);
  (void)reg.align(source, Isometry<3>::Identity());
  AllocationScope scope;
  for (int i = 0; i < 3; ++i) {
    const auto st = reg.set_target(target);
    const auto r = reg.align(source, Isometry<3>::Identity());
    EXPECT_EQ(st, RegistrationStatus::kOk);
    EXPECT_EQ(r.status, RegistrationStatus::kOk);
  }
  EXPECT_EQ(scope.count(), 0u) << "malloc interposed: " << malloc_interposed();

  IcpConfig cfg2 = cfg;
  cfg2.method = IcpMethod::kPointToPoint;
  Registration<2> reg2(cfg2);
  const auto t2 = test::room_2d(2000, rng);
  ASSERT_EQ(reg2.set_target(t2), RegistrationStatus::kOk);
  scope.reset();
  const auto r2 = reg2.align(t2, Isometry<2>::Identity());
  EXPECT_EQ(r2.status, RegistrationStatus::kOk);
  EXPECT_EQ(scope.count(), 0u);
}

TEST(IcpRegistration, BadCloudsGiveClearStatus) {
  IcpConfig cfg;
  cfg.max_points = 1000;
  Registration<3> reg(cfg);
  std::mt19937_64 rng(4);
  const auto good = test::scene_3d(500, rng);
  const std::vector<Vec<3>> empty;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Vec<3>> all_nan(100, Vec<3>(nan, 0, 1));
  const std::vector<Vec<3>> one{Vec<3>(1, 2, 3)};
  const std::vector<Vec<3>> duplicates(200, Vec<3>(1, 2, 3));
  std::vector<Vec<3>> huge;
  for (const auto& p : good) huge.push_back(p * 1e30);
  const std::vector<Vec<3>> infs(50, Vec<3>(std::numeric_limits<double>::infinity(), 0, 0));

  // No target yet.
  EXPECT_EQ(reg.align(good, Isometry<3>::Identity()).status, RegistrationStatus::kNoTarget);
  EXPECT_EQ(reg.set_target(empty), RegistrationStatus::kEmptyTarget);
  EXPECT_EQ(reg.set_target(all_nan), RegistrationStatus::kTooFewTargetPoints);
  EXPECT_EQ(reg.target_stats().invalid, 100u);
  EXPECT_EQ(reg.set_target(one), RegistrationStatus::kTooFewTargetPoints);
  EXPECT_EQ(reg.set_target(huge), RegistrationStatus::kTooFewTargetPoints);
  EXPECT_EQ(reg.align(good, Isometry<3>::Identity()).status,
            RegistrationStatus::kTooFewTargetPoints);

  ASSERT_EQ(reg.set_target(good), RegistrationStatus::kOk);
  EXPECT_EQ(reg.align(empty, Isometry<3>::Identity()).status, RegistrationStatus::kEmptySource);
  EXPECT_EQ(reg.align(all_nan, Isometry<3>::Identity()).status,
            RegistrationStatus::kTooFewSourcePoints);
  EXPECT_EQ(reg.align(one, Isometry<3>::Identity()).status,
            RegistrationStatus::kTooFewSourcePoints);
  EXPECT_EQ(reg.align(huge, Isometry<3>::Identity()).status,
            RegistrationStatus::kTooFewSourcePoints);
  EXPECT_EQ(reg.align(infs, Isometry<3>::Identity()).status,
            RegistrationStatus::kTooFewSourcePoints);
  // 200 copies of one point: 200 pairs on a single point cannot define a rotation, but the
  // result must stay finite and rigid (never NaN) whatever the status.
  const auto dup = reg.align(duplicates, Isometry<3>::Identity());
  EXPECT_TRUE(dup.transform.matrix().allFinite());
  IcpConfig vcfg = cfg;
  vcfg.voxel_size = 0.01;
  Registration<3> vreg(vcfg);
  ASSERT_EQ(vreg.set_target(good), RegistrationStatus::kOk);
  // With a voxel grid, duplicates collapse to one point: too few.
  EXPECT_EQ(vreg.align(duplicates, Isometry<3>::Identity()).status,
            RegistrationStatus::kTooFewSourcePoints);
  EXPECT_EQ(vreg.set_target(duplicates), RegistrationStatus::kTooFewTargetPoints);

  Isometry<3> bad_guess = Isometry<3>::Identity();
  bad_guess.translation().x() = nan;
  EXPECT_EQ(reg.align(good, bad_guess).status, RegistrationStatus::kInvalidInitialGuess);
  Isometry<3> scaled = Isometry<3>::Identity();
  scaled.linear() *= 2.0;
  EXPECT_EQ(reg.align(good, scaled).status, RegistrationStatus::kInvalidInitialGuess);
  // Source far away from the target: nothing within the gate.
  const auto far = transformed<3>(good, Isometry<3>(Eigen::Translation3d(100, 0, 0)));
  EXPECT_EQ(reg.align(far, Isometry<3>::Identity()).status,
            RegistrationStatus::kTooFewCorrespondences);

  // Large but valid coordinates (a cloud 1e4 m from the origin) still register.
  const Isometry<3> offset(Eigen::Translation3d(1e4, -2e4, 5e3));
  const auto t_far = transformed<3>(good, offset);
  // The motion acts about the cloud's own centre (a rotation about the far origin would move
  // it hundreds of metres): motion = offset * local * offset^-1.
  const Isometry<3> motion = offset * test::random_motion<3>(rng, 0.05, 0.02) * offset.inverse();
  const auto s_far = transformed<3>(t_far, motion.inverse());
  ASSERT_EQ(reg.set_target(t_far), RegistrationStatus::kOk);
  const auto rf = reg.align(s_far, Isometry<3>::Identity());
  ASSERT_EQ(rf.status, RegistrationStatus::kOk);
  EXPECT_LT((rf.transform.matrix() - motion.matrix()).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(IcpRegistration, CorridorIsDegenerateRoomIsNot) {
  // Two parallel walls (a corridor): translation along the corridor is unobservable.
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<Vec<2>> corridor;
  for (int i = 0; i < 800; ++i)
    corridor.emplace_back(u(rng), (i % 2 == 0 ? 1.0 : -1.0) + noise(rng));
  IcpConfig cfg;
  cfg.max_points = 2000;
  cfg.method = IcpMethod::kPointToPlane;
  Registration<2> reg(cfg);
  ASSERT_EQ(reg.set_target(corridor), RegistrationStatus::kOk);
  std::vector<Vec<2>> source;
  for (int i = 0; i < 400; ++i)
    source.emplace_back(u(rng) * 0.8, (i % 2 == 0 ? 1.0 : -1.0) + noise(rng));
  const auto r = reg.align(source, Isometry<2>::Identity());
  ASSERT_EQ(r.status, RegistrationStatus::kOk);
  EXPECT_TRUE(r.degenerate);
  EXPECT_LT(r.translation_constraint, 1e-3);
  // The covariance is huge along x (unobservable), small along y.
  EXPECT_GT(r.covariance(0, 0), 1e3 * r.covariance(1, 1));

  const auto room = test::room_2d(2000, rng);
  ASSERT_EQ(reg.set_target(room), RegistrationStatus::kOk);
  const auto rr = reg.align(test::room_2d(800, rng), Isometry<2>::Identity());
  ASSERT_EQ(rr.status, RegistrationStatus::kOk);
  EXPECT_FALSE(rr.degenerate);
  EXPECT_GT(rr.translation_constraint, 0.1);
}

TEST(IcpRegistration, OverLimitCloudsAreDecimatedAndCounted) {
  std::mt19937_64 rng(13);
  IcpConfig cfg;
  cfg.max_points = 1000;
  cfg.max_range = 3.0;
  Registration<3> reg(cfg);
  auto target = test::scene_3d(3500, rng);
  target.emplace_back(50.0, 0.0, 0.0);  // cropped
  const auto st = reg.set_target(target);
  ASSERT_EQ(st, RegistrationStatus::kOk);
  const CloudStats s = reg.target_stats();
  EXPECT_EQ(s.input, 3501u);
  EXPECT_EQ(s.cropped, 1u);
  EXPECT_EQ(s.invalid, 0u);
  EXPECT_LE(s.used, 1000u);
  EXPECT_EQ(s.used + s.over_limit + s.cropped, s.input);  // no voxel grid: nothing merged
  const Isometry<3> truth = test::random_motion<3>(rng, 0.1, 0.05);
  const auto src = transformed<3>(test::scene_3d(5000, rng), truth.inverse());
  const auto r = reg.align(src, Isometry<3>::Identity());
  ASSERT_EQ(r.status, RegistrationStatus::kOk);
  EXPECT_GT(r.source.over_limit, 0u);
  EXPECT_LT((truth.inverse() * r.transform).translation().norm(), 0.02);
}

TEST(IcpConfig, ValidateNamesTheField) {
  EXPECT_EQ(IcpConfig{}.validate(), "");
  IcpConfig c;
  c.max_correspondence_distance = -1.0;
  EXPECT_NE(c.validate().find("max_correspondence_distance"), std::string::npos);
  c = IcpConfig{};
  c.max_range = 1.0;
  c.min_range = 2.0;
  EXPECT_NE(c.validate().find("max_range"), std::string::npos);
  c = IcpConfig{};
  c.normal_neighbors = 64;
  EXPECT_NE(c.validate().find("normal_neighbors"), std::string::npos);
  c = IcpConfig{};
  c.coarse_stride = 0;
  EXPECT_NE(c.validate().find("coarse_stride"), std::string::npos);
  c = IcpConfig{};
  c.coarse_translation = std::nan("");
  EXPECT_NE(c.validate().find("coarse_translation"), std::string::npos);
  c = IcpConfig{};
  c.max_points = 0;
  EXPECT_NE(c.validate().find("max_points"), std::string::npos);
  EXPECT_THROW(Registration<3>{c}, std::invalid_argument);
}

}  // namespace
}  // namespace sextant::icp
