#pragma once
// Seeded samples from a known 3D mixture, shared by the GMM tests.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>

namespace tracker_test {

struct KnownMixture {
  std::array<double, 3> w{0.5, 0.3, 0.2};
  std::array<Eigen::Vector3d, 3> mu{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 2, -3),
                                    Eigen::Vector3d(-6, 8, 4)};
  std::array<Eigen::Matrix3d, 3> cov;
  KnownMixture() {
    cov[0] << 2.0, 0.5, 0.1, 0.5, 1.0, 0.2, 0.1, 0.2, 0.5;
    cov[1] << 1.0, -0.3, 0.0, -0.3, 2.0, 0.4, 0.0, 0.4, 1.5;
    cov[2] << 0.6, 0.0, 0.0, 0.0, 0.8, 0.1, 0.0, 0.1, 1.2;
  }
};

// n samples: component drawn by weight, then mu + L z with Sigma = L L^T.
inline Eigen::Matrix<double, 3, Eigen::Dynamic> sample_mixture(const KnownMixture& m, int n,
                                                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::discrete_distribution<int> comp({m.w[0], m.w[1], m.w[2]});
  std::normal_distribution<double> nd;
  std::array<Eigen::Matrix3d, 3> l;
  for (int k = 0; k < 3; ++k) l[k] = m.cov[k].llt().matrixL();
  Eigen::Matrix<double, 3, Eigen::Dynamic> x(3, n);
  for (int i = 0; i < n; ++i) {
    const int k = comp(rng);
    x.col(i) = m.mu[k] + l[k] * Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
  }
  return x;
}

}  // namespace tracker_test
