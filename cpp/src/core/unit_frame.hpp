// Exact rescaling of coordinates far from unit size (private to the library).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace lisse::core {

/// The exponent e for which coordinates of largest magnitude `largest` lie, divided by 2^e, in
/// [2^-window, 2^window]; 0 when they already do (or `largest` is 0 or not finite). Dividing by
/// a power of two is exact and commutes with the kernels' sums, products and quotients while no
/// value over- or underflows, so a result computed in that frame and multiplied back is the one
/// an unbounded exponent would give: squared lengths and cross products no longer overflow (a
/// cube of side 1e80 had NaN normals) or vanish in the denormals.
inline int frameExponent(double largest, int window) {
  if (!(largest > 0) || !std::isfinite(largest)) return 0;
  const int e = std::ilogb(largest);
  return e > window || e < -window ? e : 0;
}

inline double largestMagnitude(const double* x, size_t n) {
  double m = 0;
  for (size_t i = 0; i < n; ++i) m = std::max(m, std::abs(x[i]));
  return m;
}

/// x *= 2^e, element by element.
template <class Vector>
void scaleByPowerOfTwo(Vector& x, int e) {
  if (e != 0)
    for (auto& v : x) v = std::ldexp(v, e);
}

/// A copy of mesh m with its points divided by 2^e.
template <class MeshT>
MeshT scaledMesh(const MeshT& m, int e) {
  std::vector<double> p = m.points();
  scaleByPowerOfTwo(p, -e);
  MeshT scaled(m);
  scaled.setPoints(std::move(p));
  return scaled;
}

/// The frame exponent of mesh m's points (see frameExponent).
template <class MeshT>
int meshFrame(const MeshT& m, int window) {
  return frameExponent(largestMagnitude(m.points().data(), m.points().size()), window);
}

/// Mesh m's points multiplied by 2^e (in place).
template <class MeshT>
void scaleMeshPoints(MeshT& m, int e) {
  std::vector<double> p = m.points();
  scaleByPowerOfTwo(p, e);
  m.setPoints(std::move(p));
}

/// fn(m); or, when m's points lie outside [2^-window, 2^window], fn of m scaled into it, its
/// result given back(result, e) to multiply by 2^e what scales with the points.
template <class MeshT, class Fn, class Back>
auto inFrame(const MeshT& m, int window, Fn&& fn, Back&& back) {
  const int e = meshFrame(m, window);
  if (e == 0) return fn(m);
  auto r = fn(scaledMesh(m, e));
  back(r, e);
  return r;
}

/// The refinement's window: its rules are convex combinations, exact to scale but for sums of
/// points near double's largest (1e308) and products in the denormals.
constexpr int kRefinementWindow = 960;

/// The limit kernels' window: squared lengths, cross products and the derivatives of deep
/// refinement levels (up to 4^40 times the points) stay far inside double's range.
constexpr int kLimitWindow = 64;

}  // namespace lisse::core
