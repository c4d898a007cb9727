// Closest points: seeds from the local minima of a dense sampling, then safeguarded Newton.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "bezier_detail.hpp"
#include "lisse/curves/bspline.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/knots.hpp"
#include "parallel.hpp"

namespace lisse::curves {
namespace {

double squaredDistance(const double* a, const double* b, int d) {
  double s = 0.0;
  for (int c = 0; c < d; ++c) s += (a[c] - b[c]) * (a[c] - b[c]);
  return s;
}

/// The curve as its Bézier pieces with their first and second hodographs (homogeneous), for
/// point + two derivatives at a parameter in O(degree^2) without the B-spline basis machinery.
class PieceEvaluator {
 public:
  explicit PieceEvaluator(const Curve& c)
      : n_(c.degree), d_(c.dim), dh_(c.homogeneousDim()), rational_(c.rational()), breaks_(c.breaks()) {
    for (const Curve& piece : toBezier(c)) {
      const std::vector<double> h = piece.homogeneous();
      h0_.insert(h0_.end(), h.begin(), h.end());
      for (int i = 0; i < n_; ++i)
        for (int k = 0; k < dh_; ++k) h1_.push_back(n_ * (h[(i + 1) * dh_ + k] - h[i * dh_ + k]));
      for (int i = 0; i + 1 < n_; ++i)
        for (int k = 0; k < dh_; ++k)
          h2_.push_back(n_ * (n_ - 1) * (h[(i + 2) * dh_ + k] - 2 * h[(i + 1) * dh_ + k] + h[i * dh_ + k]));
    }
    acc_.resize(3 * static_cast<size_t>(dh_));
  }
  /// out: (order+1) by dim, order <= 2.
  void derivatives(double t, int order, double* out) {
    // The homogeneous dimension known at compile time for the usual curves (3-D, 3-D rational
    // or 2-D rational, 2-D): the loops over it unroll.
    if (dh_ == 3) return derivativesOf<3>(t, order, out);
    if (dh_ == 4) return derivativesOf<4>(t, order, out);
    if (dh_ == 2) return derivativesOf<2>(t, order, out);
    derivativesOf<0>(t, order, out);
  }
  void point(double t, double* out) { derivatives(t, 0, out); }

 private:
  template <int kDh>
  void derivativesOf(double t, int order, double* out) {
    const int dh = kDh > 0 ? kDh : dh_;
    // The piece: most calls (Newton steps) stay in the previous one.
    const size_t pieces = breaks_.size() - 1;
    size_t j = piece_;
    if (!(breaks_[j] <= t && (t < breaks_[j + 1] || j + 1 == pieces))) {
      j = std::upper_bound(breaks_.begin(), breaks_.end(), t) - breaks_.begin();
      j = std::min(std::max<size_t>(j, 1), pieces) - 1;
      piece_ = j;
    }
    const double a = breaks_[j], len = breaks_[j + 1] - a, u = (t - a) / len;
    // Bernstein bases of degrees n-2, n-1, n by the triangle recursion (on the stack: this runs
    // several times per query).
    double B[3][kMaxDegree + 1];  // degrees n, n-1, n-2
    double* w = B[0];
    w[0] = 1.0;
    for (int m = 1; m <= n_; ++m) {
      double saved = 0.0;
      for (int i = 0; i < m; ++i) {
        const double temp = w[i];
        w[i] = saved + (1 - u) * temp;
        saved = u * temp;
      }
      w[m] = saved;
      if (m == n_ - 2) std::copy(w, w + m + 1, B[2]);
      if (m == n_ - 1) std::copy(w, w + m + 1, B[1]);
    }
    if (n_ == 2) B[2][0] = 1.0;  // degree-0 bases the recursion above does not reach
    if (n_ == 1) B[1][0] = 1.0;
    double* A[3] = {&acc_[0], &acc_[dh], &acc_[2 * dh]};
    for (int c = 0; c < 3 * dh; ++c) acc_[c] = 0.0;
    const double* rows[3] = {&h0_[j * (n_ + 1) * dh], h1_.empty() ? nullptr : &h1_[j * n_ * dh],
                             h2_.empty() ? nullptr : &h2_[j * (n_ - 1) * dh]};
    const double scale[3] = {1.0, 1.0 / len, 1.0 / (len * len)};
    for (int k = 0; k <= 2; ++k) {
      const int terms = n_ + 1 - k;
      if (k > order && !rational_) break;
      if (terms <= 0 || !rows[k]) continue;
      for (int i = 0; i < terms; ++i)
        for (int c = 0; c < dh; ++c) A[k][c] += B[k][i] * rows[k][i * dh + c];
      for (int c = 0; c < dh; ++c) A[k][c] *= scale[k];
    }
    const int d = d_;
    if (!rational_) {
      for (int k = 0; k <= order; ++k)
        for (int c = 0; c < d; ++c) out[k * d + c] = A[k][c];
      return;
    }
    const double w0 = A[0][d], w1 = A[1][d], w2 = A[2][d];
    for (int c = 0; c < d; ++c) {
      const double c0 = A[0][c] / w0, c1 = (A[1][c] - w1 * c0) / w0;
      out[c] = c0;
      if (order >= 1) out[d + c] = c1;
      if (order >= 2) out[2 * d + c] = (A[2][c] - 2 * w1 * c1 - w2 * c0) / w0;
    }
  }
  int n_, d_, dh_;
  bool rational_;
  size_t piece_ = 0;
  std::vector<double> breaks_, h0_, h1_, h2_, acc_;
};

/// Safeguarded Newton on C'(t).(C(t) - q) = 0 from t (E: CurveEvaluator or PieceEvaluator).
/// kDim > 0: the dimension, known at compile time (it is d). distance2, when given, receives
/// the squared distance from q to the curve at the returned parameter.
template <int kDim = 0, class E>
double footFrom(E& e, int dimension, double lo, double hi, const double* q, double t,
                int iterations, double* distance2 = nullptr) {
  const int d = kDim > 0 ? kDim : dimension;
  const double range = hi - lo;
  // Scratch on the stack for the usual dimensions (this runs once per query and seed).
  constexpr int kStack = 4;
  double stackD[3 * kStack], stackDn[3 * kStack];
  std::vector<double> heapD, heapDn;
  double *D = stackD, *Dn = stackDn;
  if (d > kStack) {
    heapD.resize(3 * static_cast<size_t>(d)), heapDn.resize(3 * static_cast<size_t>(d));
    D = heapD.data(), Dn = heapDn.data();
  }
  e.derivatives(t, 2, D);
  double best = squaredDistance(D, q, d);
  for (int it = 0; it < iterations; ++it) {
    double f = 0.0, fp = 0.0;
    for (int k = 0; k < d; ++k) {
      const double r = D[k] - q[k];
      f += D[d + k] * r;
      fp += D[2 * d + k] * r + D[d + k] * D[d + k];
    }
    const double step = fp > 0 ? f / fp : (f > 0 ? 1e-3 : (f < 0 ? -1e-3 : 0.0)) * range;
    const double tn = std::clamp(t - step, lo, hi);
    if (tn == t) break;
    e.derivatives(tn, 2, Dn);
    const double dn = squaredDistance(Dn, q, d);
    // Newton converges quadratically: a step below 1e-12 of the domain lands on the foot point
    // to rounding, and is taken even if the distance (flat there: it changes by the square of
    // the step) rounds the other way.
    const bool settled = std::abs(tn - t) <= 1e-12 * range;
    if (dn <= best || settled) {
      t = tn;
      best = dn;
      std::swap(D, Dn);
      if (settled) break;
    } else {  // a step that increased the distance is shortened and retried
      t = std::clamp(t - step / 4, lo, hi);
      e.derivatives(t, 2, D);
      best = squaredDistance(D, q, d);
    }
  }
  if (distance2) *distance2 = best;  // best is always the distance at t
  return t;
}

/// The homogeneous Bézier points h (n+1 by dh) restricted to [u0, u1] of [0, 1] (two de
/// Casteljau splits), written over h.
void restrict(double* h, int n, int dh, double u0, double u1) {
  auto split = [&](double u, bool keepLeft) {
    // after the triangle, h[i] is the left part's point i when keepLeft (the top of column i),
    // else the right part's point i (the bottom of column n - i)
    thread_local std::vector<double> left;
    left.resize(static_cast<size_t>(n + 1) * dh);
    for (int c = 0; c < dh; ++c) left[c] = h[c];
    for (int m = 1; m <= n; ++m) {
      for (int i = 0; i + m <= n; ++i)
        for (int c = 0; c < dh; ++c) h[i * dh + c] = (1 - u) * h[i * dh + c] + u * h[(i + 1) * dh + c];
      for (int c = 0; c < dh; ++c) left[m * dh + c] = h[c];
    }
    // h[i] now holds the right part's point i (the last entries of each level)
    if (keepLeft) std::copy(left.begin(), left.end(), h);
  };
  if (u1 < 1) split(u1, true);
  if (u0 > 0) split(u0 / u1, false);
}

}  // namespace

double closestParameterFrom(CurveEvaluator& e, const double* q, double t, int iterations) {
  const Curve& c = e.curve();
  return footFrom(e, c.dim, c.lo(), c.hi(), q, t, iterations);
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
  // Samples: piece i holds samples i*S .. i*S + S (its end shared with the next piece).
  const std::vector<double> br = c.breaks();
  const size_t pieces = br.size() - 1, S = samplesPerPiece, count = pieces * S + 1;
  std::vector<double> ts(count), ps(count * d);
  for (size_t i = 0; i < pieces; ++i)
    for (size_t k = 0; k < S; ++k) ts[i * S + k] = br[i] + (br[i + 1] - br[i]) * double(k) / S;
  ts[count - 1] = br.back();
  {
    CurveEvaluator e(c);
    for (size_t i = 0; i < count; ++i) e.point(ts[i], &ps[i * d]);
  }
  // Each piece's samples in up to four runs, each run's box the box of the Bézier control points
  // of the curve between its end samples (the convex hull property, which holds for positive
  // weights too): no point of the run is nearer than its box. A piece's bound is its runs'
  // smallest. Stored per coordinate (lo of every run, then hi), so that a query measures all
  // the boxes in one vectorised pass.
  const size_t runs = std::min<size_t>(4, S), R = pieces * runs;
  std::vector<size_t> runStart(runs + 1);
  for (size_t m = 0; m <= runs; ++m) runStart[m] = m * S / runs;
  std::vector<double> runLo(R * d), runHi(R * d);  // coordinate k of run r at k * R + r
  {
    const int n = c.degree, dh = c.homogeneousDim();
    const std::vector<Curve> bz = toBezier(c);
    std::vector<double> h;
    for (size_t i = 0; i < pieces; ++i) {
      const std::vector<double> h0 = bz[i].homogeneous();
      for (size_t m = 0; m < runs; ++m) {
        h = h0;
        restrict(h.data(), n, dh, double(runStart[m]) / S, double(runStart[m + 1]) / S);
        const size_t r = i * runs + m;
        for (int k = 0; k < d; ++k) runLo[k * R + r] = INFINITY, runHi[k * R + r] = -INFINITY;
        for (int j = 0; j <= n; ++j)
          for (int k = 0; k < d; ++k) {
            const double x = dh > d ? h[j * dh + k] / h[j * dh + d] : h[j * dh + k];
            runLo[k * R + r] = std::min(runLo[k * R + r], x);
            runHi[k * R + r] = std::max(runHi[k * R + r], x);
          }
      }
    }
  }
  ClosestPoints out;
  out.t.resize(K);
  out.point.resize(K * d);
  out.distance.resize(K);
  out.residual.resize(K);
  const double lo = c.lo(), hi = c.hi();
  // The query loop with the dimension known at compile time for planar and spatial curves (its
  // distance loops then unroll), any other dimension at run time.
  auto queries = [&](auto dimension) {
    constexpr int kDim = decltype(dimension)::value;
    const int d = kDim > 0 ? kDim : c.dim;
    detail::parallelChunks(K, [&](size_t b, size_t e) {
      PieceEvaluator ev(c);
      std::vector<double> d2(count), lb(pieces), runD2(R), D(2 * static_cast<size_t>(d));
      std::vector<size_t> stamp(count, 0);  // d2[i] is this query's when stamp[i] == k + 1
      std::vector<std::pair<double, size_t>> minima;
      for (size_t k = b; k < e; ++k) {
        const double* x = q + k * d;
        // The squared distances to all run boxes, coordinate by coordinate (branch-free).
        std::fill(runD2.begin(), runD2.end(), 0.0);
        for (int j = 0; j < d; ++j) {
          const double xj = x[j], *L = &runLo[j * R], *H = &runHi[j * R];
          for (size_t r = 0; r < R; ++r) {
            const double g = std::max(std::max(L[r] - xj, xj - H[r]), 0.0);
            runD2[r] += g * g;
          }
        }
        for (size_t i = 0; i < pieces; ++i) {
          double m = runD2[i * runs];
          for (size_t l = 1; l < runs; ++l) m = std::min(m, runD2[i * runs + l]);
          lb[i] = m;
        }
        // The piece of the lowest bound first, then the others in order, each skipped when it
        // cannot hold a sample nearer than the nearest so far (one pass, no ordering: a point
        // inside many pieces' boxes, as in a tangled curve, would pop most of a heap).
        const size_t lowest = static_cast<size_t>(std::min_element(lb.begin(), lb.end()) - lb.begin());
        minima.clear();
        double nearest = INFINITY;
        for (size_t step = 0; step < pieces; ++step) {
          const size_t next = step == 0 ? lowest : step <= lowest ? step - 1 : step;
          if (lb[next] > nearest) continue;
          const size_t first = next * S;
          auto dist2 = [&](size_t i) {
            if (stamp[i] != k + 1) d2[i] = squaredDistance(&ps[i * d], x, d), stamp[i] = k + 1;
            return d2[i];
          };
          // the runs that may hold a sample nearer than the nearest so far
          uint8_t scan[4] = {};
          for (size_t m = 0; m < runs; ++m) {
            if (runD2[next * runs + m] > nearest) continue;
            scan[m] = 1;
            for (size_t i = first + runStart[m]; i <= first + runStart[m + 1]; ++i) nearest = std::min(nearest, dist2(i));
          }
          // their local minima along the piece (neighbours in skipped runs measured as needed)
          for (size_t m = 0; m < runs; ++m) {
            if (!scan[m]) continue;
            for (size_t i = first + runStart[m] + (m > 0 && scan[m - 1]); i <= first + runStart[m + 1]; ++i)
              if ((i == first || dist2(i) <= dist2(i - 1)) && (i == first + S || dist2(i) <= dist2(i + 1)))
                minima.emplace_back(dist2(i), i);
          }
        }
        std::sort(minima.begin(), minima.end());
        minima.erase(std::unique(minima.begin(), minima.end()), minima.end());
        double bestT = ts[minima[0].second], best = INFINITY;
        int refined = 0;
        for (const auto& [sampleD2, i] : minima) {
          if (refined == seeds) break;
          // A local minimum between the neighbouring samples is at most about a chord away from
          // this sample: skip it when even that cannot beat the best foot point found.
          double reach = 0.0;
          if (i > 0) reach = std::max(reach, squaredDistance(&ps[i * d], &ps[(i - 1) * d], d));
          if (i + 1 < count) reach = std::max(reach, squaredDistance(&ps[i * d], &ps[(i + 1) * d], d));
          if (refined > 0 && std::sqrt(sampleD2) - 1.5 * std::sqrt(reach) > std::sqrt(best)) continue;
          ++refined;
          double dd;
          const double t = footFrom<kDim>(ev, d, lo, hi, x, ts[i], iterations, &dd);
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
  };
  if (d == 3)
    queries(std::integral_constant<int, 3>{});
  else if (d == 2)
    queries(std::integral_constant<int, 2>{});
  else
    queries(std::integral_constant<int, 0>{});
  return out;
}

void polylineDistance(const double* q, size_t K, const double* P, size_t M, int d, double* out) {
  if (M == 0) throw std::invalid_argument("polyline: expected at least one point");
  detail::parallelChunks(K, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const double* x = q + k * d;
      double best = squaredDistance(x, P, d);
      for (size_t i = 0; i + 1 < M; ++i) best = std::min(best, detail::segmentDistance2(x, P + i * d, P + (i + 1) * d, d));
      out[k] = std::sqrt(best);
    }
  });
}

}  // namespace lisse::curves
