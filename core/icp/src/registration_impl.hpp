#pragma once
// Definitions of Registration<D> (registration.hpp), included by registration_2d.cpp and
// registration_3d.cpp only: each explicitly instantiates one dimension, so the two heavy
// instantiations compile in parallel and neither TU pays for the other's Eigen solvers.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sextant/icp/closed_form_alignment.hpp"
#include "sextant/icp/registration.hpp"

namespace sextant::icp {

namespace registration_detail {

inline const IcpConfig& checked(const IcpConfig& c) {
  const std::string err = c.validate();
  if (!err.empty()) throw std::invalid_argument("IcpConfig: " + err);
  return c;
}

template <int D>
bool is_rigid(const Isometry<D>& t) {
  if (!t.matrix().allFinite()) return false;
  const Mat<D> r = t.linear();
  return (r.transpose() * r - Mat<D>::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         r.determinant() > 0.0;
}

}  // namespace registration_detail

using registration_detail::checked;
using registration_detail::is_rigid;

template <int D>
Registration<D>::Registration(const IcpConfig& config)
    : config_(checked(config)),
      voxel_(config.max_points),
      tree_(config.max_points, config.kd_leaf_size),
      raw_(config.max_points),
      target_(config.max_points),
      normals_(config.max_points),
      normal_state_(config.max_points, 0),
      source_(config.max_points),
      cache_(config.max_points),
      candidates_(config.max_points * config.cached_candidates, -1) {}

template <int D>
void Registration<D>::set_max_correspondence_distance(double distance) {
  if (std::isfinite(distance) && distance > 0.0) config_.max_correspondence_distance = distance;
}

template <int D>
void Registration<D>::set_kernel_scale(double scale) {
  if (std::isfinite(scale) && scale > 0.0) config_.kernel_scale = scale;
}

template <int D>
CloudStats Registration<D>::preprocess(std::span<const Vec<D>> in, std::vector<Vec<D>>& out,
                                       std::size_t& n_out) {
  CloudStats s;
  s.input = in.size();
  const double min2 = config_.min_range * config_.min_range;
  const double max2 = config_.max_range * config_.max_range;
  auto keep = [&](const Vec<D>& p, bool count) {
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > config_.max_abs_coordinate) {
      if (count) ++s.invalid;
      return false;
    }
    const double r2 = p.squaredNorm();
    if (r2 < min2 || (config_.max_range > 0.0 && r2 > max2)) {
      if (count) ++s.cropped;
      return false;
    }
    return true;
  };
  std::size_t valid = 0;
  for (const auto& p : in) valid += keep(p, true) ? 1 : 0;
  // Uniform stride decimation keeps the spatial coverage of an over-long cloud.
  const std::size_t cap = raw_.size();
  const std::size_t stride = valid > cap ? (valid + cap - 1) / cap : 1;
  std::size_t k = 0, m = 0;
  for (const auto& p : in) {
    if (!keep(p, false)) continue;
    if (k++ % stride == 0) raw_[m++] = p;
  }
  s.over_limit = valid - m;
  n_out = voxel_.apply(std::span<const Vec<D>>(raw_.data(), m), config_.voxel_size,
                       std::span<Vec<D>>(out.data(), out.size()));
  s.used = n_out;
  return s;
}

template <int D>
void Registration<D>::fit_normal(std::size_t i) {
  std::array<Neighbor, KdTree<D>::kMaxK> nb{};
  const std::size_t n =
      tree_.knn(target_[i], static_cast<std::size_t>(config_.normal_neighbors), nb);
  normal_state_[i] = 2;
  normals_[i] = Vec<D>::Zero();
  if (n < static_cast<std::size_t>(D)) return;
  Vec<D> mean = Vec<D>::Zero();
  for (std::size_t j = 0; j < n; ++j) mean += target_[static_cast<std::size_t>(nb[j].index)];
  mean /= static_cast<double>(n);
  Mat<D> cov = Mat<D>::Zero();
  for (std::size_t j = 0; j < n; ++j) {
    const Vec<D> d = target_[static_cast<std::size_t>(nb[j].index)] - mean;
    cov += d * d.transpose();
  }
  // Normal = eigenvector of the smallest eigenvalue of the neighbourhood scatter (PCA).
  // computeDirect: closed-form 2x2 / 3x3 (characteristic polynomial roots), far cheaper to run
  // and to compile than the iterative QR solver, and accurate enough for a normal direction.
  // The scatter is scaled to unit max entry first so the cubic stays well conditioned.
  const double scale = cov.cwiseAbs().maxCoeff();
  if (!(scale > 0.0) || !std::isfinite(scale)) return;
  Eigen::SelfAdjointEigenSolver<Mat<D>> es;
  es.computeDirect(cov / scale);
  const Vec<D> ev = es.eigenvalues();
  const bool spread = ev(D - 1) > 1e-20 / scale;
  const bool not_line = D == 2 || ev(1) > 1e-6 * ev(D - 1);  // 3D: plane, not a line
  if (es.info() != Eigen::Success || !spread || !not_line) return;
  normals_[i] = es.eigenvectors().col(0).normalized();
  normal_state_[i] = 1;
}

template <int D>
bool Registration<D>::target_normal(std::size_t i, Vec<D>& normal) {
  if (i >= n_target_) return false;
  if (normal_state_[i] == 0) fit_normal(i);
  normal = normals_[i];
  return normal_state_[i] == 1;
}

template <int D>
Neighbor Registration<D>::correspondence(std::size_t i, const Vec<D>& p) {
  // The exact search looks a little beyond the gate so that an unmatched point can stay
  // unmatched for a few steps without a new search.
  constexpr double kSearchMargin = 1.5;
  MatchCache& c = cache_[i];
  const std::size_t k = config_.cached_candidates;
  std::int32_t* cand = candidates_.data() + i * k;
  const double gate = config_.max_correspondence_distance;
  const double gate2 = gate * gate;
  Neighbor best;
  for (std::uint32_t m = 0; m < c.count; ++m) {
    const double d2 = (target_[static_cast<std::size_t>(cand[m])] - p).squaredNorm();
    if (d2 < best.distance2) best = Neighbor{cand[m], d2};
  }
  if (c.bound >= 0.0) {
    // Triangle inequality: every target point outside the candidates was at least `bound`
    // from c.at, so it is at least bound - moved from p. The best candidate is therefore the
    // exact nearest neighbour when it is closer than that, and nothing lies inside the gate
    // when neither it nor bound - moved does.
    const double reach = c.bound - (p - c.at).norm();
    if (reach > 0.0 && best.distance2 <= reach * reach)
      return best.distance2 < gate2 ? best : Neighbor{};
    if (reach >= gate && !(best.distance2 < gate2)) return Neighbor{};
  }
  const double radius = kSearchMargin * gate;
  std::array<Neighbor, KdTree<D>::kMaxK> nb{};
  const std::size_t n =
      tree_.knn(p, k, radius * radius, std::span<Neighbor>(nb.data(), k), best.index, -1);
  c.at = p;
  c.count = static_cast<std::uint32_t>(n);
  for (std::size_t m = 0; m < n; ++m) cand[m] = nb[m].index;
  // Everything outside the k found is at least as far as the k-th (or beyond the radius).
  c.bound = n == k ? std::sqrt(nb[k - 1].distance2) : radius;
  return n > 0 && nb[0].distance2 < gate2 ? nb[0] : Neighbor{};
}

template <int D>
RegistrationStatus Registration<D>::set_target(std::span<const Vec<D>> target) {
  n_target_ = 0;
  have_normals_ = false;
  target_stats_ = CloudStats{};
  target_stats_.input = target.size();
  if (target.empty()) return target_status_ = RegistrationStatus::kEmptyTarget;
  target_stats_ = preprocess(target, target_, n_target_);
  if (n_target_ < config_.min_correspondences) {
    n_target_ = 0;
    (void)tree_.build({});
    return target_status_ = RegistrationStatus::kTooFewTargetPoints;
  }
  (void)tree_.build(std::span<const Vec<D>>(target_.data(), n_target_));  // n <= capacity
  std::fill(normal_state_.begin(), normal_state_.begin() + static_cast<std::ptrdiff_t>(n_target_),
            0);
  have_normals_ = config_.method == IcpMethod::kPointToPlane || config_.detect_degeneracy;
  return target_status_ = RegistrationStatus::kOk;
}

template <int D>
void Registration<D>::evaluate(const Isometry<D>& t, RegistrationResult<D>& res) {
  const bool plane = config_.method == IcpMethod::kPointToPlane;
  DofMat<D> h = DofMat<D>::Zero();
  Mat<D> nnt = Mat<D>::Zero();
  double sum_w = 0.0, sum_wn = 0.0, sum_wr2 = 0.0, sum_d2 = 0.0;
  std::size_t m = 0, m_rows = 0;
  for (std::size_t i = 0; i < n_source_; ++i) {
    const Vec<D> p = t * source_[i];
    const Neighbor nb = correspondence(i, p);
    if (nb.index < 0) continue;
    const auto j = static_cast<std::size_t>(nb.index);
    const Vec<D> d = p - target_[j];
    ++m;
    sum_d2 += nb.distance2;
    Vec<D> n = Vec<D>::Zero();
    const bool nok = have_normals_ && target_normal(j, n);
    if (plane && !nok) continue;
    Eigen::Matrix<double, D, kDof<D>> jac;
    jac.template leftCols<D>().setIdentity();
    jac.template rightCols<kDof<D> - D>() = rotation_jacobian<D>(p);
    if (plane) {
      const double r = n.dot(d);
      const double w = robust_weight(config_.kernel, r, config_.kernel_scale);
      const DofVec<D> jr = (n.transpose() * jac).transpose();
      h += w * jr * jr.transpose();
      sum_wr2 += w * r * r;
      m_rows += 1;
    } else {
      const double w = robust_weight(config_.kernel, std::sqrt(nb.distance2), config_.kernel_scale);
      h += w * jac.transpose() * jac;
      sum_wr2 += w * nb.distance2;
      m_rows += D;
    }
    if (nok) {  // unweighted: the constraint measures geometry, not residual quality
      nnt += n * n.transpose();
      sum_wn += 1.0;
    }
    sum_w += 1.0;
  }
  res.correspondences = m;
  res.inlier_ratio = n_source_ > 0 ? static_cast<double>(m) / static_cast<double>(n_source_) : 0.0;
  res.rmse = m > 0 ? std::sqrt(sum_d2 / static_cast<double>(m)) : 0.0;
  if (sum_w <= 0.0) return;
  const Eigen::SelfAdjointEigenSolver<DofMat<D>> es(h);
  res.hessian_eigenvalues = es.eigenvalues();
  // sigma^2 = weighted residual sum / (rows - dof); H^-1 with eigenvalues floored so that an
  // unobservable direction gets a huge (not infinite) variance.
  const double sigma2 = sum_wr2 / static_cast<double>(std::max<std::size_t>(
                                      1, m_rows > kDof<D> ? m_rows - kDof<D> : 1));
  const double lmax = std::max(es.eigenvalues().maxCoeff(), 1e-300);
  DofVec<D> inv = DofVec<D>::Zero();
  for (int k = 0; k < kDof<D>; ++k) inv(k) = 1.0 / std::max(es.eigenvalues()(k), lmax * 1e-12);
  res.covariance = sigma2 * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  res.information = h / std::max(sigma2, 1e-8);
  if (sum_wn > 0.0) {
    Eigen::SelfAdjointEigenSolver<Mat<D>> en;
    en.computeDirect(nnt, Eigen::EigenvaluesOnly);  // closed form, as in fit_normal
    res.translation_constraint = std::max(0.0, en.eigenvalues()(0)) / sum_wn;
    res.degenerate = res.translation_constraint < config_.degeneracy_threshold;
  }
}

template <int D>
RegistrationResult<D> Registration<D>::align(std::span<const Vec<D>> source,
                                             const Isometry<D>& initial_guess) {
  RegistrationResult<D> res;
  res.transform = initial_guess;
  res.target = target_stats_;
  res.source.input = source.size();
  if (target_status_ != RegistrationStatus::kOk) {
    res.status = target_status_;
    return res;
  }
  if (source.empty()) {
    res.status = RegistrationStatus::kEmptySource;
    return res;
  }
  if (!is_rigid<D>(initial_guess)) {
    res.status = RegistrationStatus::kInvalidInitialGuess;
    return res;
  }
  res.source = preprocess(source, source_, n_source_);
  if (n_source_ < config_.min_correspondences) {
    res.status = RegistrationStatus::kTooFewSourcePoints;
    return res;
  }
  const bool plane = config_.method == IcpMethod::kPointToPlane;
  std::fill(cache_.begin(), cache_.begin() + static_cast<std::ptrdiff_t>(n_source_), MatchCache{});
  Isometry<D> t = initial_guess;
  res.status = RegistrationStatus::kOk;
  bool coarse =
      config_.coarse_stride > 1 && n_source_ / config_.coarse_stride >= config_.min_correspondences;
  for (int it = 0; it < config_.max_iterations; ++it) {
    const std::size_t stride = coarse ? config_.coarse_stride : 1;
    Isometry<D> step = Isometry<D>::Identity();
    std::size_t m = 0;
    if (!plane) {
      ClosedFormAlignment<D> acc;
      for (std::size_t i = 0; i < n_source_; i += stride) {
        const Vec<D> p = t * source_[i];
        const Neighbor nb = correspondence(i, p);
        if (nb.index < 0) continue;
        const double w =
            robust_weight(config_.kernel, std::sqrt(nb.distance2), config_.kernel_scale);
        acc.add(p, target_[static_cast<std::size_t>(nb.index)], w);
      }
      m = acc.count();
      if (m >= config_.min_correspondences && !acc.solve(step)) m = 0;
    } else {
      // Gauss-Newton on r = n . (p' - q), J = [n^T, n^T dR(w)p'/dw]: (sum w J^T J) delta = -sum w
      // J^T r.
      DofMat<D> h = DofMat<D>::Zero();
      DofVec<D> g = DofVec<D>::Zero();
      for (std::size_t i = 0; i < n_source_; i += stride) {
        const Vec<D> p = t * source_[i];
        const Neighbor nb = correspondence(i, p);
        if (nb.index < 0) continue;
        const auto j = static_cast<std::size_t>(nb.index);
        Vec<D> n;
        if (!target_normal(j, n)) continue;
        const double r = n.dot(p - target_[j]);
        DofVec<D> jr;
        jr.template head<D>() = n;
        jr.template tail<kDof<D> - D>() = (n.transpose() * rotation_jacobian<D>(p)).transpose();
        const double w = robust_weight(config_.kernel, r, config_.kernel_scale);
        h += w * jr * jr.transpose();
        g += w * jr * r;
        ++m;
      }
      if (m >= config_.min_correspondences) {
        // A direction the residual does not see (a corridor's axis) has a zero or round-off
        // pivot in H; a Levenberg damping of 1e-9 of the mean diagonal keeps the step there at
        // zero instead of a round-off-sized division, and changes a constrained step by < 1e-9.
        h.diagonal().array() += 1e-9 * h.trace() / kDof<D>;
        const DofVec<D> delta = -h.ldlt().solve(g);
        if (!delta.allFinite()) {
          res.status = RegistrationStatus::kNumericalFailure;
          break;
        }
        step = increment_to_isometry<D>(delta);
      }
    }
    if (m < config_.min_correspondences) {
      res.status = RegistrationStatus::kTooFewCorrespondences;
      res.iterations = it + 1;
      break;
    }
    t = orthonormalized<D>(Isometry<D>(step * t));
    res.iterations = it + 1;
    const double moved = step.translation().norm();
    const double turned = rotation_angle<D>(step.linear());
    if (coarse) {
      if (moved < config_.coarse_translation && turned < config_.coarse_rotation) coarse = false;
      continue;
    }
    if (moved < config_.translation_epsilon && turned < config_.rotation_epsilon) {
      res.converged = true;
      break;
    }
  }
  if (res.status == RegistrationStatus::kOk && !t.matrix().allFinite())
    res.status = RegistrationStatus::kNumericalFailure;
  if (res.status != RegistrationStatus::kOk) {
    res.transform = initial_guess;
    res.converged = false;
    return res;
  }
  res.transform = t;
  evaluate(t, res);
  return res;
}

}  // namespace sextant::icp
