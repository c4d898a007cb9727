// Closest points: seeds from the local minima of a dense sampling, then safeguarded Newton.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "lisse/curves/geometry.hpp"
#include "parallel.hpp"

namespace lisse::curves {
namespace {

double squaredDistance(const double* a, const double* b, int d) {
  double s = 0.0;
  for (int c = 0; c < d; ++c) s += (a[c] - b[c]) * (a[c] - b[c]);
  return s;
}

}  // namespace

double closestParameterFrom(CurveEvaluator& e, const double* q, double t, int iterations) {
  const Curve& c = e.curve();
  const int d = c.dim;
  const double lo = c.lo(), hi = c.hi();
  std::vector<double> D(3 * static_cast<size_t>(d)), P(d);
  e.point(t, P.data());
  double best = squaredDistance(P.data(), q, d);
  for (int it = 0; it < iterations; ++it) {
    e.derivatives(t, 2, D.data());
    double f = 0.0, fp = 0.0;
    for (int k = 0; k < d; ++k) {
      const double r = D[k] - q[k];
      f += D[d + k] * r;
      fp += D[2 * d + k] * r + D[d + k] * D[d + k];
    }
    const double step = fp > 0 ? f / fp : (f > 0 ? 1e-3 : (f < 0 ? -1e-3 : 0.0)) * (hi - lo);
    double tn = std::clamp(t - step, lo, hi);
    e.point(tn, P.data());
    double dn = squaredDistance(P.data(), q, d);
    if (dn <= best) {
      t = tn;
      best = dn;
    } else {  // a step that increased the distance is shortened and retried next round
      t = std::clamp(t - step / 4, lo, hi);
      e.point(t, P.data());
      best = squaredDistance(P.data(), q, d);
    }
    if (std::abs(step) <= 1e-16 * (hi - lo) + 1e-300) break;
  }
  return t;
}

ClosestPoints closestPoints(const Curve& c, const double* q, size_t K, int samplesPerPiece,
                            int seeds, int iterations) {
  const int d = c.dim;
  for (size_t i = 0; i < K * d; ++i)
    if (!std::isfinite(q[i])) {
      std::ostringstream s;
      s << "points[" << i / d << "] is not finite";
      throw std::invalid_argument(s.str());
    }
  if (samplesPerPiece < 1 || samplesPerPiece > 1 << 20)
    throw std::invalid_argument("samples_per_piece must be in [1, 2^20]");
  if (seeds < 1) throw std::invalid_argument("seeds must be >= 1");
  if (iterations < 0 || iterations > 10000)
    throw std::invalid_argument("iterations must be in [0, 10000]");
  const std::vector<double> br = c.breaks();
  std::vector<double> ts;
  for (size_t i = 0; i + 1 < br.size(); ++i)
    for (int k = 0; k < samplesPerPiece; ++k)
      ts.push_back(br[i] + (br[i + 1] - br[i]) * k / samplesPerPiece);
  ts.push_back(br.back());
  const size_t S = ts.size();
  std::vector<double> ps(S * d);
  {
    CurveEvaluator e(c);
    for (size_t i = 0; i < S; ++i) e.point(ts[i], &ps[i * d]);
  }
  ClosestPoints out;
  out.t.resize(K);
  out.point.resize(K * d);
  out.distance.resize(K);
  out.residual.resize(K);
  const double lo = c.lo(), hi = c.hi();
  detail::parallelChunks(K, [&](size_t b, size_t e) {
    CurveEvaluator ev(c);
    std::vector<double> d2(S), D(2 * static_cast<size_t>(d));
    std::vector<std::pair<double, size_t>> minima;
    for (size_t k = b; k < e; ++k) {
      const double* x = q + k * d;
      for (size_t i = 0; i < S; ++i) d2[i] = squaredDistance(&ps[i * d], x, d);
      minima.clear();
      for (size_t i = 0; i < S; ++i)
        if ((i == 0 || d2[i] <= d2[i - 1]) && (i + 1 == S || d2[i] <= d2[i + 1]))
          minima.emplace_back(d2[i], i);
      const size_t m = std::min<size_t>(seeds, minima.size());
      std::partial_sort(minima.begin(), minima.begin() + m, minima.end());
      double bestT = ts[minima[0].second], best = INFINITY;
      for (size_t j = 0; j < m; ++j) {
        const double t = closestParameterFrom(ev, x, ts[minima[j].second], iterations);
        ev.point(t, D.data());
        const double dd = squaredDistance(D.data(), x, d);
        if (dd < best) {
          best = dd;
          bestT = t;
        }
      }
      ev.derivatives(bestT, 1, D.data());
      double dot = 0.0, n1 = 0.0, n2 = 0.0;
      for (int i = 0; i < d; ++i) {
        const double r = D[i] - x[i];
        out.point[k * d + i] = D[i];
        dot += D[d + i] * r;
        n1 += D[d + i] * D[d + i];
        n2 += r * r;
      }
      const double dist = std::sqrt(n2), denom = std::sqrt(n1) * dist;
      out.t[k] = bestT;
      out.distance[k] = dist;
      out.residual[k] = (bestT <= lo || bestT >= hi || !(denom > 0)) ? 0.0 : std::abs(dot) / denom;
    }
  });
  return out;
}

void polylineDistance(const double* q, size_t K, const double* P, size_t M, int d, double* out) {
  if (M == 0) throw std::invalid_argument("polyline: expected at least one point");
  detail::parallelChunks(K, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const double* x = q + k * d;
      double best = squaredDistance(x, P, d);
      for (size_t i = 0; i + 1 < M; ++i) {
        const double* a = P + i * d;
        const double* c = a + d;
        double L2 = 0.0, s = 0.0;
        for (int j = 0; j < d; ++j) {
          L2 += (c[j] - a[j]) * (c[j] - a[j]);
          s += (x[j] - a[j]) * (c[j] - a[j]);
        }
        s = L2 > 0 ? std::clamp(s / L2, 0.0, 1.0) : 0.0;
        double e2 = 0.0;
        for (int j = 0; j < d; ++j) {
          const double r = x[j] - a[j] - s * (c[j] - a[j]);
          e2 += r * r;
        }
        best = std::min(best, e2);
      }
      out[k] = std::sqrt(best);
    }
  });
}

}  // namespace lisse::curves
