// Arc length by adaptive 16-point Gauss-Legendre, and its inverse through the Legendre
// interpolant of the speed on each accepted piece (the quadrature integrates that interpolant
// exactly, so partial lengths and the total agree).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "lisse/core/interrupt.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/normalise.hpp"
#include "parallel.hpp"
#include "piece_evaluator.hpp"

namespace lisse::curves {
namespace {

constexpr int kNodes = 16;

struct GaussLegendre {
  double x[kNodes], w[kNodes];
  double toLegendre[kNodes][kNodes];  // [j][k]: (2j+1)/2 w_k P_j(x_k)
  GaussLegendre() {
    const double pi = std::acos(-1.0);
    for (int i = 0; i < kNodes; ++i) {
      double z = std::cos(pi * (i + 0.75) / (kNodes + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int j = 1; j < kNodes; ++j) {
          const double p2 = ((2 * j + 1) * z * p1 - j * p0) / (j + 1);
          p0 = p1;
          p1 = p2;
        }
        dp = kNodes * (z * p1 - p0) / (z * z - 1);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      x[i] = -z;
      w[i] = 2 / ((1 - z * z) * dp * dp);
    }
    for (int k = 0; k < kNodes; ++k) {
      double p0 = 1.0, p1 = x[k];
      for (int j = 0; j < kNodes; ++j) {
        const double pj = j == 0 ? 1.0 : p1;
        toLegendre[j][k] = (2 * j + 1) / 2.0 * w[k] * pj;
        if (j >= 1) {
          const double p2 = ((2 * j + 1) * x[k] * p1 - j * p0) / (j + 1);
          p0 = p1;
          p1 = p2;
        }
      }
    }
  }
};

const GaussLegendre& gl() {
  static const GaussLegendre g;
  return g;
}

struct Piece {
  double a, b, length;
  double speed[kNodes];
};

Piece integrate(detail::PieceEvaluator& e, int dim, double a, double b, std::vector<double>& d) {
  const GaussLegendre& g = gl();
  Piece p{a, b, 0.0, {}};
  const double h = (b - a) / 2, m = (a + b) / 2;
  for (int k = 0; k < kNodes; ++k) {
    e.derivatives(m + h * g.x[k], 1, d.data());
    double s = 0.0;
    for (int c = 0; c < dim; ++c) s += d[dim + c] * d[dim + c];
    p.speed[k] = std::sqrt(s);
    p.length += g.w[k] * p.speed[k];
  }
  p.length *= h;
  return p;
}

/// S(x) / h and the speed interpolant at x in [-1, 1] from the Legendre coefficients c.
void legendreIntegral(const double* c, double x, double& integral, double& value) {
  double p0 = 1.0, p1 = x;  // P_{j-1}, P_j with j = 1
  integral = c[0] * (x + 1);
  value = c[0];
  for (int j = 1; j < kNodes; ++j) {
    const double p2 = ((2 * j + 1) * x * p1 - j * p0) / (j + 1);
    integral += c[j] * (p2 - p0) / (2 * j + 1);
    value += c[j] * p1;
    p0 = p1;
    p1 = p2;
  }
}

}  // namespace

ArcLengthTable arcLengthTable(const Curve& original, double tolerance, size_t maxPieces) {
  if (!(tolerance > 0))
    throw std::invalid_argument("tolerance must be > 0, got " + std::to_string(tolerance));
  tolerance = std::max(tolerance, kMinRelativeTolerance);
  // Measured in the curve's own frame (normalise.hpp): coincident control points then have a
  // speed of exactly 0, and coordinates near 1e300 or in denormals neither overflow nor vanish.
  const Normalisation frame = normalisationOf({&original});
  const Curve c = normalised(original, frame);
  // The speed from the Bézier pieces' hodographs (no B-spline basis per node: that was most
  // of the time), each piece's nodes evaluated in that piece (no search).
  detail::PieceEvaluator e(c);
  std::vector<double> d(2 * static_cast<size_t>(c.dim));
  const std::vector<double> br = c.breaks();
  std::vector<Piece> todo;
  double total = 0.0;
  for (size_t i = 0; i + 1 < br.size(); ++i) {
    if ((i & 1023) == 0) core::pollInterrupt();
    e.expectPiece(i);
    todo.push_back(integrate(e, c.dim, br[i], br[i + 1], d));
    total += todo.back().length;
  }
  const double allowed = tolerance * std::max(total, 1e-300);
  std::reverse(todo.begin(), todo.end());  // a stack, leftmost piece on top
  std::vector<Piece> done;
  while (!todo.empty()) {
    if ((done.size() & 1023) == 0) core::pollInterrupt();
    const Piece p = todo.back();
    todo.pop_back();
    const double mid = (p.a + p.b) / 2;
    if (!(mid > p.a && mid < p.b)) {  // as fine as double parameters go
      done.push_back(p);
      continue;
    }
    const Piece l = integrate(e, c.dim, p.a, mid, d), r = integrate(e, c.dim, mid, p.b, d);
    if (std::abs(l.length + r.length - p.length) <= allowed) {
      done.push_back(l);
      done.push_back(r);
    } else {
      todo.push_back(r);
      todo.push_back(l);
    }
    if (done.size() + todo.size() > maxPieces) {
      std::ostringstream s;
      s << "length: the arc length needs more than max_pieces = " << maxPieces
        << " quadrature pieces for tolerance " << tolerance << "; raise the tolerance";
      throw std::length_error(s.str());
    }
  }
  const GaussLegendre& g = gl();
  const double scale = frame.scale;  // lengths and speeds back to the caller's units
  if (!std::isfinite(total * scale))
    throw std::overflow_error("length: the arc length exceeds the largest double");
  ArcLengthTable t;
  t.edges.push_back(br.front());
  t.cumulative.push_back(0.0);
  t.legendre.resize(done.size() * kNodes);
  double acc = 0.0;
  for (size_t i = 0; i < done.size(); ++i) {
    acc += done[i].length;
    t.edges.push_back(done[i].b);
    t.cumulative.push_back(acc * scale);
    for (int j = 0; j < kNodes; ++j) {
      double cj = 0.0;
      for (int k = 0; k < kNodes; ++k) cj += g.toLegendre[j][k] * done[i].speed[k];
      t.legendre[i * kNodes + j] = cj * scale;
    }
  }
  return t;
}

double ArcLengthTable::lengthAt(double t) const {
  t = std::clamp(t, edges.front(), edges.back());
  size_t j = std::upper_bound(edges.begin(), edges.end(), t) - edges.begin();
  j = std::min(std::max<size_t>(j, 1), edges.size() - 1) - 1;
  const double a = edges[j], b = edges[j + 1], h = (b - a) / 2;
  double integral, value;
  legendreIntegral(&legendre[j * kNodes], (t - a) / h - 1, integral, value);
  return cumulative[j] + h * integral;
}

double ArcLengthTable::parameterAt(double s) const {
  const size_t pieces = edges.size() - 1;
  size_t j = std::upper_bound(cumulative.begin(), cumulative.end(), s) - cumulative.begin();
  j = std::min(std::max<size_t>(j, 1), pieces) - 1;
  const double a = edges[j], b = edges[j + 1], h = (b - a) / 2;
  const double target = s - cumulative[j], len = cumulative[j + 1] - cumulative[j];
  if (!(len > 0)) return a;
  const double* c = &legendre[j * kNodes];
  // Newton on x in [-1, 1] with a bisection bracket.
  double lo = -1, hi = 1, x = std::clamp(2 * target / len - 1, -1.0, 1.0);
  for (int it = 0; it < 50; ++it) {
    double integral, value;
    legendreIntegral(c, x, integral, value);
    const double f = h * integral - target;
    if (f > 0) hi = x; else lo = x;
    if (std::abs(f) <= 2e-16 * len) break;
    double next = value > 0 ? x - f / (h * value) : (lo + hi) / 2;
    if (!(next > lo && next < hi)) next = (lo + hi) / 2;
    const bool settled = std::abs(next - x) <= 1e-15;
    x = next;
    if (settled) break;
  }
  return std::clamp(a + h * (x + 1), a, b);
}

void arcLengthParameters(const ArcLengthTable& table, const double* s, size_t N, double* out) {
  const double L = table.length();
  for (size_t i = 0; i < N; ++i)
    if (!(s[i] >= -1e-12 * L && s[i] <= L * (1 + 1e-12))) {
      std::ostringstream m;
      m.precision(17);
      m << "s[" << i << "] = " << s[i] << " is outside [0, length = " << L << "]";
      throw std::invalid_argument(m.str());
    }
  detail::parallelChunks(N, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) out[i] = table.parameterAt(std::clamp(s[i], 0.0, L));
  });
}

}  // namespace lisse::curves
