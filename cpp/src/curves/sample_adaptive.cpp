// Adaptive sampling of a parametric function, level by level (one call of f per level).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "bezier_detail.hpp"
#include "lisse/curves/geometry.hpp"

namespace lisse::curves {
namespace {

/// splitmix64: a small, fast, well-mixed generator; the stream depends only on the seed.
struct SplitMix {
  uint64_t s;
  double uniform() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (z >> 11) * 0x1.0p-53;
  }
};

}  // namespace

Samples sampleAdaptive(const CurveFunction& f, int dim, double a0, double b0, double tolerance,
                       uint64_t seed, int initial, int maxDepth, int probes, size_t maxSamples) {
  if (!(tolerance > 0))
    throw std::invalid_argument("tolerance must be > 0, got " + std::to_string(tolerance));
  if (!(std::isfinite(a0) && std::isfinite(b0) && a0 < b0))
    throw std::invalid_argument("domain: expected finite (a, b) with a < b");
  if (dim < 1) throw std::invalid_argument("sample_adaptive: the function must return points");
  if (initial < 1 || static_cast<size_t>(initial) + 1 > maxSamples)
    throw std::invalid_argument("initial must be in [1, max_samples - 1]");
  if (probes < 1 || probes > 64) throw std::invalid_argument("probes must be in [1, 64]");
  if (maxDepth < 0 || maxDepth > 200) throw std::invalid_argument("max_depth must be in [0, 200]");
  const int d = dim;
  std::vector<double> edges(initial + 1), fe((initial + 1) * static_cast<size_t>(d));
  for (int i = 0; i <= initial; ++i) edges[i] = a0 + (b0 - a0) * i / initial;
  edges[initial] = b0;
  f(edges.data(), edges.size(), fe.data());
  double scale = 0.0;
  for (double x : fe) scale = std::max(scale, std::abs(x));
  if (!std::isfinite(scale)) throw std::invalid_argument("sample_adaptive: f returned a non-finite value");
  Samples out;
  out.tolerance = std::max(tolerance, kMinRelativeTolerance * scale);
  const double tol = out.tolerance;
  // Accepted samples (t, point), and the pending intervals with their end points.
  std::vector<double> accT = {a0}, accP(fe.begin(), fe.begin() + d);
  std::vector<double> A(edges.begin(), edges.end() - 1), B(edges.begin() + 1, edges.end());
  std::vector<double> FA(fe.begin(), fe.end() - d), FB(fe.begin() + d, fe.end());
  accT.push_back(b0);
  accP.insert(accP.end(), fe.end() - d, fe.end());
  SplitMix rng{seed};
  std::vector<double> ts, pts;
  for (int depth = 0; !A.empty(); ++depth) {
    if (depth >= maxDepth) {
      std::ostringstream s;
      s << "sample_adaptive: " << A.size() << " interval(s) (the first at t = " << A[0]
        << ") are still farther than tolerance " << tol << " from their chords after max_depth = "
        << maxDepth << " levels";
      throw std::length_error(s.str());
    }
    if (accT.size() + 2 * A.size() > maxSamples) {
      std::ostringstream s;
      s << "sample_adaptive: more than max_samples = " << maxSamples
        << " samples are needed for tolerance " << tol << "; raise the tolerance or max_samples";
      throw std::length_error(s.str());
    }
    const size_t n = A.size();
    ts.resize(n * probes);
    for (size_t i = 0; i < n; ++i)
      for (int j = 0; j < probes; ++j) {
        const double r = j == 0 ? 0.45 + 0.1 * rng.uniform() : 0.05 + 0.9 * rng.uniform();
        ts[i * probes + j] = A[i] + (B[i] - A[i]) * r;
      }
    pts.resize(ts.size() * d);
    f(ts.data(), ts.size(), pts.data());
    std::vector<double> nA, nB, nFA, nFB;
    for (size_t i = 0; i < n; ++i) {
      const double* fa = &FA[i * d];
      const double* fb = &FB[i * d];
      double worst = 0.0;
      for (int j = 0; j < probes; ++j) {
        const double e = detail::segmentDistance2(&pts[(i * probes + j) * d], fa, fb, d);
        if (!std::isfinite(e)) throw std::invalid_argument("sample_adaptive: f returned a non-finite value");
        worst = std::max(worst, e);
      }
      if (std::sqrt(worst) <= tol) {
        accT.push_back(B[i]);
        accP.insert(accP.end(), fb, fb + d);
        continue;
      }
      const double m = ts[i * probes];
      const double* fm = &pts[i * probes * d];
      nA.push_back(A[i]);
      nB.push_back(m);
      nFA.insert(nFA.end(), fa, fa + d);
      nFB.insert(nFB.end(), fm, fm + d);
      nA.push_back(m);
      nB.push_back(B[i]);
      nFA.insert(nFA.end(), fm, fm + d);
      nFB.insert(nFB.end(), fb, fb + d);
    }
    A.swap(nA);
    B.swap(nB);
    FA.swap(nFA);
    FB.swap(nFB);
  }
  // Sorted by t, duplicates (the initial edges are accepted twice) removed.
  std::vector<size_t> order(accT.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return accT[x] < accT[y]; });
  for (size_t i : order) {
    if (!out.t.empty() && out.t.back() == accT[i]) continue;
    out.t.push_back(accT[i]);
    out.points.insert(out.points.end(), accP.begin() + i * d, accP.begin() + (i + 1) * d);
  }
  return out;
}

}  // namespace lisse::curves
