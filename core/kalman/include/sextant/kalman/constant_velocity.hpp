#pragma once
// 2D constant-velocity model with continuous white-noise acceleration (Bar-Shalom, Li &
// Kirubarajan 2001, section 6.2.2). State [px, py, vx, vy] (units of the measurements, per
// second for the velocities); measurement [px, py].
//   F(dt) = [I dt*I; 0 I]
//   Q(dt) = q * [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I]    q: acceleration PSD [unit^2 / s^3]
#include <Eigen/Core>

namespace sextant::kalman {

using CvState = Eigen::Matrix<double, 4, 1>;
using CvMatrix = Eigen::Matrix<double, 4, 4>;
using CvObs = Eigen::Matrix<double, 2, 4>;

[[nodiscard]] inline CvMatrix cv_transition(double dt) noexcept {
  CvMatrix f = CvMatrix::Identity();
  f(0, 2) = dt;
  f(1, 3) = dt;
  return f;
}

[[nodiscard]] inline CvMatrix cv_process_noise(double dt, double q) noexcept {
  const double a = q * dt * dt * dt / 3.0, b = q * dt * dt / 2.0, c = q * dt;
  CvMatrix m = CvMatrix::Zero();
  m(0, 0) = m(1, 1) = a;
  m(0, 2) = m(2, 0) = m(1, 3) = m(3, 1) = b;
  m(2, 2) = m(3, 3) = c;
  return m;
}

[[nodiscard]] inline CvObs cv_observation() noexcept {
  CvObs h = CvObs::Zero();
  h(0, 0) = 1.0;
  h(1, 1) = 1.0;
  return h;
}

}  // namespace sextant::kalman
