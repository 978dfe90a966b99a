#pragma once
// A deliberately naive dense matrix (row-major std::vector, triple-loop products, Gauss-Jordan
// inverse with partial pivoting) used as an independent oracle by the Kalman tests. It replaces
// Eigen's dynamic-size products and PartialPivLU in the oracles: those instantiations made
// test_kalman_filter.cpp take ~2 min to compile under ASan, and an oracle sharing no code with
// the filter under test is the better oracle anyway.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace naive {

struct Mat {
  int rows = 0, cols = 0;
  std::vector<double> a;
  Mat() = default;
  Mat(int r, int c) : rows(r), cols(c), a(static_cast<std::size_t>(r) * c, 0.0) {}
  double& operator()(int i, int j) { return a[static_cast<std::size_t>(i) * cols + j]; }
  double operator()(int i, int j) const { return a[static_cast<std::size_t>(i) * cols + j]; }
  static Mat identity(int n) {
    Mat m(n, n);
    for (int i = 0; i < n; ++i) m(i, i) = 1.0;
    return m;
  }
};

// From anything with rows(), cols() and (i, j) (an Eigen matrix or vector).
template <class E>
Mat from(const E& e) {
  Mat m(static_cast<int>(e.rows()), static_cast<int>(e.cols()));
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j) m(i, j) = e(i, j);
  return m;
}

inline Mat operator*(const Mat& x, const Mat& y) {
  Mat m(x.rows, y.cols);
  for (int i = 0; i < x.rows; ++i)
    for (int j = 0; j < y.cols; ++j) {
      double s = 0.0;
      for (int k = 0; k < x.cols; ++k) s += x(i, k) * y(k, j);
      m(i, j) = s;
    }
  return m;
}
inline Mat operator+(Mat x, const Mat& y) {
  for (std::size_t i = 0; i < x.a.size(); ++i) x.a[i] += y.a[i];
  return x;
}
inline Mat operator-(Mat x, const Mat& y) {
  for (std::size_t i = 0; i < x.a.size(); ++i) x.a[i] -= y.a[i];
  return x;
}
inline Mat transpose(const Mat& x) {
  Mat m(x.cols, x.rows);
  for (int i = 0; i < x.rows; ++i)
    for (int j = 0; j < x.cols; ++j) m(j, i) = x(i, j);
  return m;
}
// Gauss-Jordan elimination with partial pivoting; square, non-singular input.
inline Mat inverse(Mat x) {
  const int n = x.rows;
  Mat inv = Mat::identity(n);
  for (int c = 0; c < n; ++c) {
    int piv = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(x(r, c)) > std::abs(x(piv, c))) piv = r;
    for (int j = 0; j < n; ++j) {
      std::swap(x(c, j), x(piv, j));
      std::swap(inv(c, j), inv(piv, j));
    }
    const double d = x(c, c);
    for (int j = 0; j < n; ++j) {
      x(c, j) /= d;
      inv(c, j) /= d;
    }
    for (int r = 0; r < n; ++r) {
      if (r == c) continue;
      const double f = x(r, c);
      if (f == 0.0) continue;
      for (int j = 0; j < n; ++j) {
        x(r, j) -= f * x(c, j);
        inv(r, j) -= f * inv(c, j);
      }
    }
  }
  return inv;
}
// Frobenius norm.
inline double norm(const Mat& x) {
  double s = 0.0;
  for (double v : x.a) s += v * v;
  return std::sqrt(s);
}
// Lower Cholesky factor of a symmetric positive definite matrix (Cholesky-Banachiewicz).
inline Mat cholesky(const Mat& x) {
  const int n = x.rows;
  Mat l(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      double s = x(i, j);
      for (int k = 0; k < j; ++k) s -= l(i, k) * l(j, k);
      l(i, j) = i == j ? std::sqrt(s) : s / l(j, j);
    }
  return l;
}
// x^T A^-1 x for a column vector x.
inline double quadratic_inverse(const Mat& x, const Mat& a) {
  return (transpose(x) * inverse(a) * x)(0, 0);
}

}  // namespace naive
