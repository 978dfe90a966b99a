#pragma once
// Linear Kalman filter on fixed-size Eigen types: N states, M measurements. No heap allocation.
//   predict:  x <- F x,  P <- F P F^T + Q
//   innovate: y = z - H x,  S = H P H^T + R,  NIS = y^T S^{-1} y
//             (S^{-1}: closed-form inverse for M <= 3 after Sylvester's positive-definiteness test,
//             Cholesky otherwise)
//   update:   K = P H^T S^{-1},  x <- x + K y,
//             P <- (I - K H) P (I - K H)^T + K R K^T   (Joseph form: stays symmetric PSD for any
//             gain; Bar-Shalom, Li & Kirubarajan 2001, eq. 5.2.3-18)
// Gating: a measurement whose NIS exceeds the gate (a chi2(M) quantile) is rejected and leaves
// the state untouched. Bad data (non-finite z, S not positive definite) is rejected, not thrown.
//
// Structured fast paths (same equations, fewer flops; tests/tracker_kalman checks them against the
// general ones on seeded sequences):
//   predict_constant_velocity(dt, Q): F = [I dt*I; 0 I] (N even: N/2 positions, then velocities).
//     With P = [A B; B^T C]: F P F^T = [A + dt (B + B^T) + dt^2 C, B + dt C; (B + dt C)^T, C].
//   update_leading(z, R, gate): H = [I_M 0] (z measures the first M states). Then H P H^T is
//     P's leading M x M block, P H^T its first M columns, and the Joseph form
//     (I - K H) P (I - K H)^T + K R K^T is evaluated as A = P - K P_{1:M,:},
//     P <- A - A_{:,1:M} K^T + K R K^T  (no N x N x N products).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <limits>

namespace sextant::kalman {

enum class UpdateStatus { kAccepted, kGated, kInvalid };

template <int M>
struct UpdateResult {
  UpdateStatus status = UpdateStatus::kInvalid;
  double nis = std::numeric_limits<double>::quiet_NaN();  // y^T S^-1 y (NaN when invalid)
  Eigen::Matrix<double, M, 1> innovation = Eigen::Matrix<double, M, 1>::Zero();
  [[nodiscard]] bool accepted() const noexcept { return status == UpdateStatus::kAccepted; }
};

template <int N, int M>
class KalmanFilter {
  static_assert(N > 0 && M > 0, "fixed positive dimensions");

 public:
  using StateVector = Eigen::Matrix<double, N, 1>;
  using StateMatrix = Eigen::Matrix<double, N, N>;
  using MeasVector = Eigen::Matrix<double, M, 1>;
  using MeasMatrix = Eigen::Matrix<double, M, M>;
  using ObsMatrix = Eigen::Matrix<double, M, N>;
  using GainMatrix = Eigen::Matrix<double, N, M>;

  void reset(const StateVector& x, const StateMatrix& p) noexcept {
    x_ = x;
    p_ = p;
  }
  [[nodiscard]] const StateVector& state() const noexcept { return x_; }
  [[nodiscard]] const StateMatrix& covariance() const noexcept { return p_; }

  void predict(const StateMatrix& f, const StateMatrix& q) noexcept {
    x_ = f * x_;
    p_ = f * p_ * f.transpose() + q;
    p_ = 0.5 * (p_ + p_.transpose()).eval();  // remove round-off asymmetry
  }

  // predict() with F = [I dt*I; 0 I] (see the header comment); q is the process noise Q(dt).
  void predict_constant_velocity(double dt, const StateMatrix& q) noexcept {
    static_assert(N % 2 == 0, "constant-velocity state: positions then velocities");
    constexpr int D = N / 2;
    x_.template head<D>() += dt * x_.template tail<D>();
    const Eigen::Matrix<double, D, D> b = p_.template topRightCorner<D, D>();
    const Eigen::Matrix<double, D, D> c = p_.template bottomRightCorner<D, D>();
    const Eigen::Matrix<double, D, D> bc = b + dt * c;  // top-right block of F P F^T
    p_.template topLeftCorner<D, D>() += dt * (b + b.transpose()) + (dt * dt) * c;
    p_.template topRightCorner<D, D>() = bc;
    p_.template bottomLeftCorner<D, D>() = bc.transpose();
    p_ += q;
    // As predict(): remove round-off asymmetry. Without it the asymmetric part of P is never
    // reset and grows under the Joseph update once P has cross-axis terms (IMM mixing creates
    // them): measured indefinite after ~440 steps of tests/tracker_kalman's IMM simulation.
    p_ = 0.5 * (p_ + p_.transpose()).eval();
  }

  // update() with H = [I_M 0] (see the header comment): Joseph form, gated, same results.
  UpdateResult<M> update_leading(const MeasVector& z, const MeasMatrix& r,
                                 double gate = std::numeric_limits<double>::infinity()) noexcept {
    static_assert(M <= N, "measures a leading block of the state");
    UpdateResult<M> res;
    if (!z.allFinite()) return res;
    MeasMatrix s_inv;
    if (!invert_spd(p_.template topLeftCorner<M, M>() + r, s_inv)) return res;
    res.innovation = z - x_.template head<M>();
    res.nis = res.innovation.dot(s_inv * res.innovation);
    if (!(res.nis <= gate)) {
      res.status = std::isfinite(res.nis) ? UpdateStatus::kGated : UpdateStatus::kInvalid;
      return res;
    }
    const GainMatrix k = p_.template leftCols<M>() * s_inv;
    x_.noalias() += k * res.innovation;
    StateMatrix a = p_;
    a.noalias() -= k * p_.template topRows<M>();  // (I - K H) P
    p_ = a;
    p_.noalias() -= a.template leftCols<M>() * k.transpose();  // ... (I - K H)^T
    p_.noalias() += k * (r * k.transpose());                   // + K R K^T
    res.status = UpdateStatus::kAccepted;
    return res;
  }

  // Innovation and NIS of z against the current prediction, without updating.
  [[nodiscard]] UpdateResult<M> innovate(const MeasVector& z, const ObsMatrix& h,
                                         const MeasMatrix& r) const noexcept {
    UpdateResult<M> res;
    if (!z.allFinite()) return res;
    MeasMatrix s_inv;
    if (!invert_spd(h * p_ * h.transpose() + r, s_inv)) return res;
    res.innovation = z - h * x_;
    res.nis = res.innovation.dot(s_inv * res.innovation);
    res.status = UpdateStatus::kGated;  // caller decides; update() sets kAccepted
    return res;
  }

  // inv = S^-1 if S is symmetric positive definite (false otherwise).
  [[nodiscard]] static bool invert_spd(const MeasMatrix& s, MeasMatrix& inv) noexcept {
    if constexpr (M <= 3) {
      // Sylvester: all leading principal minors > 0
      if (!(s(0, 0) > 0.0)) return false;
      if constexpr (M >= 2) {
        if (!(s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0) > 0.0)) return false;
      }
      if constexpr (M == 3) {
        if (!(s.determinant() > 0.0)) return false;
      }
      inv = s.inverse();
      return inv.allFinite();
    } else {
      Eigen::LLT<MeasMatrix> llt(s);
      if (llt.info() != Eigen::Success) return false;
      inv = llt.solve(MeasMatrix::Identity());
      return true;
    }
  }

  // Joseph-form update, gated: applied only when NIS <= gate (pass +inf to disable gating).
  UpdateResult<M> update(const MeasVector& z, const ObsMatrix& h, const MeasMatrix& r,
                         double gate = std::numeric_limits<double>::infinity()) noexcept {
    UpdateResult<M> res;
    if (!z.allFinite()) return res;
    const Eigen::Matrix<double, N, M> pht = p_ * h.transpose();
    MeasMatrix s_inv;
    if (!invert_spd(h * pht + r, s_inv)) return res;
    res.innovation = z - h * x_;
    res.nis = res.innovation.dot(s_inv * res.innovation);
    if (!(res.nis <= gate)) {
      res.status = std::isfinite(res.nis) ? UpdateStatus::kGated : UpdateStatus::kInvalid;
      return res;
    }
    const GainMatrix k = pht * s_inv;
    x_ += k * res.innovation;
    // Joseph form, evaluated as A (I - K H)^T + K R K^T with A = (I - K H) P
    const StateMatrix ikh = StateMatrix::Identity() - k * h;
    const StateMatrix a = ikh * p_;
    p_.noalias() = a * ikh.transpose();
    p_.noalias() += k * (r * k.transpose());
    res.status = UpdateStatus::kAccepted;
    return res;
  }

 private:
  StateVector x_ = StateVector::Zero();
  StateMatrix p_ = StateMatrix::Identity();
};

}  // namespace sextant::kalman
