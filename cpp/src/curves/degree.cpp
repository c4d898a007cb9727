// Bézier degree elevation and least-squares reduction, in homogeneous coordinates.
#include <cmath>
#include <stdexcept>

#include "lisse/curves/knots.hpp"

namespace lisse::curves {
namespace {

std::vector<double> unitKnots(int p) {
  std::vector<double> U(2 * static_cast<size_t>(p + 1), 0.0);
  std::fill(U.begin() + p + 1, U.end(), 1.0);
  return U;
}

void needBezier(const Curve& c, const char* what) {
  if (!c.isBezier()) throw std::invalid_argument(std::string(what) + ": expected a Bézier curve");
}

/// Least squares min |A x - B| for A m by n (m >= n, full rank), B m by k, by Householder QR.
/// A and B are overwritten; returns x, n by k.
std::vector<double> leastSquares(std::vector<double>& A, int m, int n, std::vector<double>& B,
                                 int k) {
  for (int j = 0; j < n; ++j) {
    double norm = 0.0;
    for (int i = j; i < m; ++i) norm += A[i * n + j] * A[i * n + j];
    norm = std::sqrt(norm);
    if (norm == 0.0) continue;
    const double alpha = A[j * n + j] > 0 ? -norm : norm;
    std::vector<double> v(m - j);
    for (int i = j; i < m; ++i) v[i - j] = A[i * n + j];
    v[0] -= alpha;
    double vv = 0.0;
    for (double x : v) vv += x * x;
    if (vv == 0.0) continue;
    auto reflect = [&](std::vector<double>& M, int cols, int c0) {
      for (int c = c0; c < cols; ++c) {
        double dot = 0.0;
        for (int i = j; i < m; ++i) dot += v[i - j] * M[i * cols + c];
        const double f = 2 * dot / vv;
        for (int i = j; i < m; ++i) M[i * cols + c] -= f * v[i - j];
      }
    };
    reflect(A, n, j);
    reflect(B, k, 0);
  }
  std::vector<double> x(static_cast<size_t>(n) * k);
  for (int c = 0; c < k; ++c)
    for (int i = n - 1; i >= 0; --i) {
      double s = B[i * k + c];
      for (int j = i + 1; j < n; ++j) s -= A[i * n + j] * x[j * k + c];
      x[i * k + c] = s / A[i * n + i];
    }
  return x;
}

}  // namespace

Curve elevateBezier(const Curve& c, int times) {
  needBezier(c, "elevate");
  if (times < 0) throw std::invalid_argument("elevate: times must be >= 0");
  if (times > kMaxDegree - c.degree)  // not degree + times: it wraps for times near 2^31
    throw std::invalid_argument("elevate: the degree would exceed " + std::to_string(kMaxDegree));
  const int dh = c.homogeneousDim();
  std::vector<double> h = c.homogeneous();
  for (int r = 0; r < times; ++r) {
    const int n = static_cast<int>(h.size() / dh) - 1;  // current degree
    std::vector<double> e(static_cast<size_t>(n + 2) * dh);
    for (int k = 0; k < dh; ++k) {
      e[k] = h[k];
      e[(n + 1) * dh + k] = h[n * dh + k];
    }
    for (int i = 1; i <= n; ++i) {
      const double a = double(i) / (n + 1);
      for (int k = 0; k < dh; ++k) e[i * dh + k] = a * h[(i - 1) * dh + k] + (1 - a) * h[i * dh + k];
    }
    h.swap(e);
  }
  const int p = static_cast<int>(h.size() / dh) - 1;
  return Curve::fromHomogeneous(h, dh, unitKnots(p), p, c.rational());
}

Curve reduceBezierDegree(const Curve& c) {
  needBezier(c, "reduce_degree");
  const int n = c.degree, dh = c.homogeneousDim();
  if (n < 1) throw std::invalid_argument("reduce_degree: degree 0 cannot be reduced");
  const std::vector<double> h = c.homogeneous();
  std::vector<double> q(static_cast<size_t>(n) * dh);
  if (n == 1) {
    for (int k = 0; k < dh; ++k) q[k] = (h[k] + h[dh + k]) / 2;
  } else {
    // Elevation E maps the n points of degree n-1 to the n+1 of degree n: row i mixes
    // q[i-1] (weight i/n) and q[i] (weight 1 - i/n). Ends fixed; interior in least squares.
    const int m = n - 1, unknowns = n - 2;
    for (int k = 0; k < dh; ++k) {
      q[k] = h[k];
      q[(n - 1) * dh + k] = h[n * dh + k];
    }
    if (unknowns > 0) {
      std::vector<double> A(static_cast<size_t>(m) * unknowns, 0.0), B(static_cast<size_t>(m) * dh);
      for (int r = 0; r < m; ++r) {
        const int i = r + 1;  // row of E
        const double left = double(i) / n, right = 1 - double(i) / n;
        for (int k = 0; k < dh; ++k) B[r * dh + k] = h[i * dh + k];
        // q[i-1] with weight left, q[i] with weight right.
        if (i - 1 == 0)
          for (int k = 0; k < dh; ++k) B[r * dh + k] -= left * q[k];
        else
          A[r * unknowns + (i - 2)] += left;
        if (i == n - 1)
          for (int k = 0; k < dh; ++k) B[r * dh + k] -= right * q[(n - 1) * dh + k];
        else
          A[r * unknowns + (i - 1)] += right;
      }
      const std::vector<double> x = leastSquares(A, m, unknowns, B, dh);
      for (int i = 0; i < unknowns; ++i)
        for (int k = 0; k < dh; ++k) q[(i + 1) * dh + k] = x[i * dh + k];
    }
  }
  return Curve::fromHomogeneous(q, dh, unitKnots(n - 1), n - 1, c.rational());
}

}  // namespace lisse::curves
