// KalmanFilter<N, M> (general predict/update, Joseph form) against a dense textbook filter written
// on the naive oracle matrix (naive_matrix.hpp: triple loops, Gauss-Jordan inverse), on seeded
// random stable systems of three sizes: states, covariances and NIS equal to 1e-9.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "naive_matrix.hpp"
#include "sextant/kalman/kalman_filter.hpp"

namespace sk = sextant::kalman;

namespace {

// Textbook dense filter: explicit inverse of S, Joseph form.
struct DenseKf {
  naive::Mat x, p;
  void predict(const naive::Mat& f, const naive::Mat& q) {
    x = f * x;
    p = f * p * naive::transpose(f) + q;
  }
  double update(const naive::Mat& z, const naive::Mat& h, const naive::Mat& r) {
    const naive::Mat s = h * p * naive::transpose(h) + r;
    const naive::Mat si = naive::inverse(s);
    const naive::Mat k = p * naive::transpose(h) * si;
    const naive::Mat y = z - h * x;
    x = x + k * y;
    const naive::Mat ikh = naive::Mat::identity(x.rows) - k * h;
    p = ikh * p * naive::transpose(ikh) + k * r * naive::transpose(k);
    return (naive::transpose(y) * si * y)(0, 0);
  }
};

template <int N>
Eigen::Matrix<double, N, N> random_spd(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> nd;
  Eigen::Matrix<double, N, N> a;
  for (int i = 0; i < N * N; ++i) a(i) = nd(rng);
  return scale * (a * a.transpose() / N + 0.1 * Eigen::Matrix<double, N, N>::Identity());
}

template <int N, int M>
void compare_with_dense(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  Eigen::Matrix<double, N, N> f;
  for (int i = 0; i < N * N; ++i) f(i) = 0.1 * nd(rng);  // near-identity, mildly (un)stable
  f += Eigen::Matrix<double, N, N>::Identity();
  // Keep the system stable (spectral radius <= 1) so P stays bounded and 1e-9 is a round-off
  // bound, not a statement about an exponentially growing unobservable mode. The induced
  // infinity norm bounds the spectral radius and, unlike an eigen-solver, costs nothing to compile.
  const double bound = f.cwiseAbs().rowwise().sum().maxCoeff();
  if (bound > 1.0) f /= bound;
  Eigen::Matrix<double, M, N> h;
  for (int i = 0; i < M * N; ++i) h(i) = nd(rng);
  const auto q = random_spd<N>(rng, 0.1);
  const auto r = random_spd<M>(rng, 0.5);
  sk::KalmanFilter<N, M> kf;
  Eigen::Matrix<double, N, 1> x0;
  for (int i = 0; i < N; ++i) x0(i) = nd(rng);
  const auto p0 = random_spd<N>(rng, 2.0);
  kf.reset(x0, p0);
  DenseKf ref{naive::from(x0), naive::from(p0)};
  for (int step = 0; step < 100; ++step) {
    kf.predict(f, q);
    ref.predict(naive::from(f), naive::from(q));
    Eigen::Matrix<double, M, 1> z;
    for (int i = 0; i < M; ++i) z(i) = 3.0 * nd(rng);
    const auto res = kf.update(z, h, r);
    const double nis = ref.update(naive::from(z), naive::from(h), naive::from(r));
    ASSERT_TRUE(res.accepted());
    const double xs = 1.0 + naive::norm(ref.x), ps = 1.0 + naive::norm(ref.p);
    ASSERT_LT(naive::norm(naive::from(kf.state()) - ref.x), 1e-9 * xs)
        << "seed " << seed << " step " << step;
    ASSERT_LT(naive::norm(naive::from(kf.covariance()) - ref.p), 1e-9 * ps)
        << "seed " << seed << " step " << step;
    ASSERT_NEAR(res.nis, nis, 1e-9 * (1 + nis));
  }
}

TEST(TrackerKalman, MatchesDenseTextbookFilter) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    compare_with_dense<4, 2>(seed);
    compare_with_dense<6, 3>(seed + 100);
    compare_with_dense<2, 1>(seed + 200);
  }
}

}  // namespace
