#include "lisse/curves/bspline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bspline_detail.hpp"
#include "parallel.hpp"

namespace lisse::curves {
namespace detail {

void checkWeights(const double* w, size_t n) {
  if (!w) return;
  for (size_t i = 0; i < n; ++i)
    if (!(w[i] > 0) || !std::isfinite(w[i])) {
      std::ostringstream s;
      s << "weights[" << i << "] = " << w[i] << " must be finite and > 0";
      throw std::invalid_argument(s.str());
    }
}

void checkRationalOrder(int order, const char* name) {
  if (order > kMaxRationalOrder)
    throw std::invalid_argument(std::string(name) + " = " + std::to_string(order) +
                                ": derivatives of a rational curve or surface are computed up to "
                                "order " + std::to_string(kMaxRationalOrder));
}

std::vector<double> binomialRow(int n) {
  std::vector<double> b(n + 1);
  b[0] = 1.0;
  for (int i = 1; i <= n; ++i) b[i] = b[i - 1] * (n - i + 1) / i;
  return b;
}

}  // namespace detail

namespace {

/// Throws std::invalid_argument with what `write` puts into a stream (17 digits). The stream is
/// made on the error path only: validateKnots runs for every curve made, and a stream costs
/// more than the checks.
template <class Write>
[[noreturn]] void refuse(Write write) {
  std::ostringstream s;
  s.precision(17);
  write(s);
  throw std::invalid_argument(s.str());
}

}  // namespace

void validateKnots(const double* U, int nKnots, int nCtrl, int p, const char* name) {
  if (p < 0 || p > kMaxDegree)
    refuse([&](std::ostream& s) { s << "degree = " << p << " must be in [0, " << kMaxDegree << "]"; });
  if (nCtrl < p + 1)
    refuse([&](std::ostream& s) {
      s << "control_points: a degree-" << p << " B-spline needs at least " << p + 1
        << " control points, got " << nCtrl;
    });
  if (nKnots != nCtrl + p + 1)
    refuse([&](std::ostream& s) {
      s << name << ": expected " << nCtrl + p + 1 << " knots (control points " << nCtrl
        << " + degree " << p << " + 1), got " << nKnots;
    });
  int run = 1;
  for (int i = 0; i < nKnots; ++i) {
    if (!std::isfinite(U[i]))
      refuse([&](std::ostream& s) { s << name << "[" << i << "] = " << U[i] << " is not finite"; });
    if (i > 0) {
      if (U[i] < U[i - 1])
        refuse([&](std::ostream& s) {
          s << name << " must be non-decreasing: " << name << "[" << i << "] = " << U[i] << " < "
            << name << "[" << i - 1 << "] = " << U[i - 1];
        });
      run = U[i] == U[i - 1] ? run + 1 : 1;
      if (run > p + 1)
        refuse([&](std::ostream& s) {
          s << name << ": the knot " << U[i] << " repeats " << run
            << " times (at most degree + 1 = " << p + 1 << ")";
        });
    }
  }
  if (!(U[p] < U[nCtrl]))
    refuse([&](std::ostream& s) {
      s << name << ": the domain [" << name << "[" << p << "], " << name << "[" << nCtrl
        << "]] = [" << U[p] << ", " << U[nCtrl] << "] is empty";
    });
  // The basis divides by knot gaps and multiplies by the knot range: a range beyond doubles
  // or a gap below range * 1e-305 (a denormal one) makes inf * 0 = NaN of finite data.
  const double range = U[nKnots - 1] - U[0];
  if (!std::isfinite(range))
    refuse([&](std::ostream& s) {
      s << name << ": the knots span [" << U[0] << ", " << U[nKnots - 1]
        << "], whose length overflows a double";
    });
  for (int i = 1; i < nKnots; ++i) {
    const double gap = U[i] - U[i - 1];
    // a gap below DBL_MIN (a denormal one): 1 / gap overflows and the basis came back NaN
    if (gap > 0 && !(range / gap <= 1e305 && gap >= std::numeric_limits<double>::min()))
      refuse([&](std::ostream& s) {
        s << name << "[" << i - 1 << "] = " << U[i - 1] << " and " << name << "[" << i
          << "] = " << U[i] << " differ by " << gap << ", below 1e-305 times the knot range "
          << range << " or below 2.2e-308: too little for double precision (make them equal)";
      });
  }
}

int findSpan(const double* U, int nCtrl, int p, double u, int hint) {
  const int n = nCtrl - 1;
  if (hint >= p && hint <= n && U[hint] <= u && u < U[hint + 1]) return hint;
  if (u >= U[n + 1]) {
    int k = n;
    while (k > p && U[k] >= U[n + 1]) --k;
    return k;
  }
  if (u < U[p]) {
    int k = p;
    while (k < n && U[k + 1] <= U[p]) ++k;
    return k;
  }
  int lo = p, hi = n + 1;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (u < U[mid])
      hi = mid;
    else
      lo = mid;
  }
  return lo;
}

void basisFunctions(const double* U, int p, int span, double u, double* N) {
  detail::basisA22<0>(U, p, span, u, N);
}

void basisDerivatives(const double* U, int p, int span, double u, int order, double* ders) {
  constexpr int M = kMaxDegree + 1;
  double ndu[M][M], a[2][M], left[M], right[M];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = u - U[span + 1 - j];
    right[j] = U[span + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  const int w = p + 1;
  for (int k = 0; k <= order; ++k)
    for (int j = 0; j <= p; ++j) ders[k * w + j] = 0.0;
  for (int j = 0; j <= p; ++j) ders[j] = ndu[j][p];
  const int top = std::min(order, p);
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= top; ++k) {
      double dsum = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        dsum = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        dsum += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        dsum += a[s2][k] * ndu[r][pk];
      }
      ders[k * w + r] = dsum;
      std::swap(s1, s2);
    }
  }
  double f = p;
  for (int k = 1; k <= top; ++k) {
    for (int j = 0; j <= p; ++j) ders[k * w + j] *= f;
    f *= (p - k);
  }
}

void bsplineBasis(const double* U, int nKnots, int p, const double* t, size_t N, int order,
                  Outside o, double* values, int32_t* spans) {
  const int nCtrl = nKnots - p - 1;
  validateKnots(U, nKnots, nCtrl, p, "knots");
  if (order < 0) throw std::invalid_argument("order must be >= 0");
  order = std::min(order, p + 1);  // zero beyond the degree: not 2^31 rows of scratch
  const double lo = U[p], hi = U[nCtrl];
  checkParameters(t, N, lo, hi, o, "t");
  detail::parallelChunks(N, [&](size_t b, size_t e) {
    std::vector<double> ders(static_cast<size_t>(order + 1) * (p + 1));
    int hint = p;
    for (size_t k = b; k < e; ++k) {
      const double u = applyOutside(t[k], lo, hi, o);
      hint = findSpan(U, nCtrl, p, u, hint);
      spans[k] = hint;
      basisDerivatives(U, p, hint, u, order, ders.data());
      std::copy(ders.begin() + static_cast<size_t>(order) * (p + 1), ders.end(),
                values + k * (p + 1));
    }
  });
}

namespace {

template <int P, int DH, bool R>
void evalFixed(const double* Pw, int nCtrl, const double* U, const double* t, size_t N, Outside o,
               double* out) {
  constexpr int d = R ? DH - 1 : DH;
  const double lo = U[P], hi = U[nCtrl];
  const detail::SpanFinder spanOf(U, nCtrl, P);
  detail::parallelChunks(N, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const double u = applyOutside(t[k], lo, hi, o);
      const int span = spanOf(u);
      double Nb[P + 1];
      detail::basisFixed<P>(U, span, u, Nb);
      const double* q = Pw + static_cast<size_t>(span - P) * DH;
      double acc[DH];
      for (int c = 0; c < DH; ++c) acc[c] = Nb[0] * q[c];
      for (int j = 1; j <= P; ++j)
        for (int c = 0; c < DH; ++c) acc[c] += Nb[j] * q[j * DH + c];
      double* res = out + k * d;
      if constexpr (R) {  // divided: 1 / w overflows for weights below 1e-308
        for (int c = 0; c < d; ++c) res[c] = acc[c] / acc[d];
      } else {
        for (int c = 0; c < d; ++c) res[c] = acc[c];
      }
    }
  });
}

template <int P>
bool dispatch(const double* Pw, int nCtrl, int dh, bool r, const double* U, const double* t,
              size_t N, Outside o, double* out) {
  switch (r ? 2 * dh + 1 : 2 * dh) {
    case 2: evalFixed<P, 1, false>(Pw, nCtrl, U, t, N, o, out); return true;
    case 4: evalFixed<P, 2, false>(Pw, nCtrl, U, t, N, o, out); return true;
    case 6: evalFixed<P, 3, false>(Pw, nCtrl, U, t, N, o, out); return true;
    case 8: evalFixed<P, 4, false>(Pw, nCtrl, U, t, N, o, out); return true;
    case 7: evalFixed<P, 3, true>(Pw, nCtrl, U, t, N, o, out); return true;
    case 9: evalFixed<P, 4, true>(Pw, nCtrl, U, t, N, o, out); return true;
    default: return false;
  }
}

}  // namespace

void bsplineEvaluate(const double* ctrl, int nCtrl, int d, const double* weights, const double* U,
                     int p, const double* t, size_t N, int order, Outside o, double* out) {
  validateKnots(U, nCtrl + p + 1, nCtrl, p, "knots");
  if (d < 1) throw std::invalid_argument("control_points: need at least one coordinate");
  if (order < 0) throw std::invalid_argument("order must be >= 0");
  if (weights) detail::checkRationalOrder(order, "order");
  else order = std::min(order, p + 1);  // zero beyond the degree
  detail::checkWeights(weights, nCtrl);
  const double lo = U[p], hi = U[nCtrl];
  checkParameters(t, N, lo, hi, o, "t");
  int dh = 0;
  const std::vector<double> Pw = detail::homogeneousPoints(ctrl, nCtrl, d, weights, dh);
  const bool r = weights != nullptr;
  if (order == 0) {
    if (p == 1 && dispatch<1>(Pw.data(), nCtrl, dh, r, U, t, N, o, out)) return;
    if (p == 2 && dispatch<2>(Pw.data(), nCtrl, dh, r, U, t, N, o, out)) return;
    if (p == 3 && dispatch<3>(Pw.data(), nCtrl, dh, r, U, t, N, o, out)) return;
    if (p == 4 && dispatch<4>(Pw.data(), nCtrl, dh, r, U, t, N, o, out)) return;
    if (p == 5 && dispatch<5>(Pw.data(), nCtrl, dh, r, U, t, N, o, out)) return;
  }
  // Generic: homogeneous derivatives of orders 0..K (K = order when rational, else only `order`
  // is needed), then the Leibniz-rule quotient for NURBS (A4.2).
  const std::vector<double> binom = detail::binomialRow(order);
  detail::parallelChunks(N, [&](size_t b, size_t e) {
    const int w = p + 1;
    std::vector<double> ders(static_cast<size_t>(order + 1) * w);
    std::vector<double> A(static_cast<size_t>(order + 1) * dh), C(static_cast<size_t>(order + 1) * d);
    std::vector<std::vector<double>> binoms;
    for (int k = 0; k <= order; ++k) binoms.push_back(detail::binomialRow(k));
    int span = p;
    for (size_t k = b; k < e; ++k) {
      const double u = applyOutside(t[k], lo, hi, o);
      span = findSpan(U, nCtrl, p, u, span);
      if (order == 0)
        basisFunctions(U, p, span, u, ders.data());
      else
        basisDerivatives(U, p, span, u, order, ders.data());
      const double* q = Pw.data() + static_cast<size_t>(span - p) * dh;
      const int k0 = r ? 0 : order;
      for (int kk = k0; kk <= order; ++kk) {
        double* a = &A[kk * dh];
        for (int c = 0; c < dh; ++c) a[c] = 0.0;
        for (int j = 0; j <= p; ++j) {
          const double Nj = ders[kk * w + j];
          for (int c = 0; c < dh; ++c) a[c] += Nj * q[j * dh + c];
        }
      }
      double* res = out + k * d;
      if (!r) {
        for (int c = 0; c < d; ++c) res[c] = A[order * dh + c];
        continue;
      }
      const double w0 = A[d];
      for (int kk = 0; kk <= order; ++kk) {
        for (int c = 0; c < d; ++c) {
          double v = A[kk * dh + c];
          for (int i = 1; i <= kk; ++i) v -= binoms[kk][i] * A[i * dh + d] * C[(kk - i) * d + c];
          C[kk * d + c] = v / w0;
        }
      }
      for (int c = 0; c < d; ++c) res[c] = C[order * d + c];
    }
  });
}

}  // namespace lisse::curves
