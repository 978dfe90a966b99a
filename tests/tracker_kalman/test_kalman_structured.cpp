// The structured fast paths of KalmanFilter (predict_constant_velocity, update_leading) against
// the general predict(F, Q) / update(z, H, R, gate) on seeded random sequences: same states,
// covariances, NIS and gate decisions (to round-off), and no allocation.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "sextant/allocation_counter/allocation_counter.hpp"
#include "sextant/kalman/kalman_filter.hpp"

namespace sk = sextant::kalman;

namespace {

template <int N>
Eigen::Matrix<double, N, N> spd(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> nd;
  Eigen::Matrix<double, N, N> a;
  for (int i = 0; i < N * N; ++i) a(i) = nd(rng);
  return scale * (a * a.transpose() / N + 0.1 * Eigen::Matrix<double, N, N>::Identity());
}

// N states = D positions then D velocities; M <= N leading states measured.
template <int N, int M>
void compare(std::uint64_t seed) {
  constexpr int D = N / 2;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> dts(0.005, 0.2);
  Eigen::Matrix<double, M, N> h = Eigen::Matrix<double, M, N>::Zero();
  for (int i = 0; i < M; ++i) h(i, i) = 1.0;
  const auto r = spd<M>(rng, 0.5);
  Eigen::Matrix<double, N, 1> x0;
  for (int i = 0; i < N; ++i) x0(i) = nd(rng);
  const auto p0 = spd<N>(rng, 2.0);
  sk::KalmanFilter<N, M> general, fast;
  general.reset(x0, p0);
  fast.reset(x0, p0);
  int gated = 0;
  for (int step = 0; step < 200; ++step) {
    const double dt = dts(rng);
    Eigen::Matrix<double, N, N> f = Eigen::Matrix<double, N, N>::Identity();
    for (int i = 0; i < D; ++i) f(i, D + i) = dt;
    const auto q = spd<N>(rng, 0.05 * dt);
    general.predict(f, q);
    fast.predict_constant_velocity(dt, q);
    Eigen::Matrix<double, M, 1> z = h * general.state();
    for (int i = 0; i < M; ++i) z(i) += (step % 17 == 5 ? 40.0 : 1.0) * nd(rng);  // some outliers
    const double gate = 12.0;
    const auto a = general.update(z, h, r, gate);
    const auto b = fast.update_leading(z, r, gate);
    ASSERT_EQ(a.status, b.status) << "seed " << seed << " step " << step;
    gated += a.status == sk::UpdateStatus::kGated;
    ASSERT_NEAR(a.nis, b.nis, 1e-10 * (1 + a.nis));
    const double xs = 1 + general.state().norm(), ps = 1 + general.covariance().norm();
    ASSERT_LT((general.state() - fast.state()).norm(), 1e-12 * xs)
        << "seed " << seed << " step " << step;
    ASSERT_LT((general.covariance() - fast.covariance()).norm(), 1e-12 * ps)
        << "seed " << seed << " step " << step;
  }
  EXPECT_GT(gated, 0) << "the outliers never reached the gate";
}

}  // namespace

TEST(TrackerKalmanStructured, MatchesTheGeneralPredictAndJosephUpdate) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    compare<4, 2>(seed);
    compare<6, 3>(seed + 50);
    compare<2, 1>(seed + 100);  // 1D: one position, one velocity
  }
}

TEST(TrackerKalmanStructured, RejectsBadDataAndAllocatesNothing) {
  sk::KalmanFilter<4, 2> kf;
  kf.reset(Eigen::Matrix<double, 4, 1>::Zero(), Eigen::Matrix4d::Identity());
  const Eigen::Matrix4d q = Eigen::Matrix4d::Identity() * 1e-3;
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity();
  sextant::AllocationScope scope;
  for (int k = 0; k < 100; ++k) {
    kf.predict_constant_velocity(0.03, q);
    EXPECT_TRUE(kf.update_leading(Eigen::Vector2d(0.01 * k, 0.0), r, 16.0).accepted());
  }
  EXPECT_EQ(scope.count(), 0u);
  const auto before = kf.state();
  EXPECT_EQ(kf.update_leading(Eigen::Vector2d(std::nan(""), 0.0), r).status,
            sk::UpdateStatus::kInvalid);
  EXPECT_EQ(kf.update_leading(Eigen::Vector2d(0.0, 0.0), -10.0 * r).status,
            sk::UpdateStatus::kInvalid);
  EXPECT_EQ(kf.update_leading(Eigen::Vector2d(1e3, 0.0), r, 16.0).status, sk::UpdateStatus::kGated);
  EXPECT_EQ(kf.state(), before);
}
