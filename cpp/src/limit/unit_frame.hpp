// The limit's entry points run in core's unit frame (core/unit_frame.hpp): a cage far from unit
// size is evaluated scaled by a power of two and its results multiplied back. Positions and
// derivatives scale with the cage; unit normals do not, so they are made in the frame, before
// the tangents are multiplied back (those of a cage near 1e308 then exceed double's range).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "core/unit_frame.hpp"
#include "lisse/limit/limit.hpp"
#include "lisse/limit/tessellate.hpp"

namespace lisse::limit::detail {

inline void scaleBack(Evaluation& r, int e) {
  for (Buffer* b : {&r.positions, &r.du, &r.dv, &r.duu, &r.duv, &r.dvv}) core::scaleByPowerOfTwo(*b, e);
}
inline void scaleBack(LimitPoints& r, int e) {
  for (std::vector<double>* b : {&r.positions, &r.du, &r.dv}) core::scaleByPowerOfTwo(*b, e);
}
inline void scaleBack(Tessellation& r, int e) { core::scaleMeshPoints(r.mesh, e); }

/// A tangent t (3 doubles) divided by the power of two that brings its largest entry to [1, 2)
/// (exact: the direction keeps every bit). 0 and non-finite ones are left.
inline void unitScaled(const double* t, double* out) {
  const double m = std::max({std::abs(t[0]), std::abs(t[1]), std::abs(t[2])});
  const int e = m > 0 && std::isfinite(m) ? std::ilogb(m) : 0;
  for (int c = 0; c < 3; ++c) out[c] = std::ldexp(t[c], -e);
}

/// a x b made unit into n (0 where it is 0); returns false when its length over- or underflows.
inline bool unitCross(const double* a, const double* b, double* n) {
  const double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  const double l = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  for (int k = 0; k < 3; ++k) n[k] = l > 0 ? c[k] / l : 0.0;
  return l > 1e-150 && l < 1e150;
}

/// du x dv made unit, row by row (0 where it is 0); empty without tangents. Where the cross
/// product of the tangents as they are would over- or underflow (tangents near 1e160 gave NaN
/// normals, near 1e-160 zero ones), of the tangents each scaled by a power of two first (the
/// same bits otherwise: the scaling is exact; ilogb and ldexp cost 3x the whole row).
template <class Vector>
Vector unitNormals(const Vector& du, const Vector& dv) {
  Vector n(du.size());
  for (size_t i = 0; i + 3 <= du.size(); i += 3) {
    if (unitCross(&du[i], &dv[i], &n[i])) continue;
    double a[3], b[3];
    unitScaled(&du[i], a), unitScaled(&dv[i], b);
    unitCross(a, b, &n[i]);
  }
  return n;
}

inline void addNormals(Evaluation& r) { r.normals = unitNormals(r.du, r.dv); }
inline void addNormals(LimitPoints& r) { r.normals = unitNormals(r.du, r.dv); }
inline void addNormals(Tessellation&) {}  // (its own normals, made in the frame)

/// fn(cage), in the unit frame; the normals of its tangents made there.
template <class Fn>
auto inUnitFrame(const Mesh& cage, Fn&& fn) {
  return core::inFrame(
      cage, core::kLimitWindow,
      [&](const Mesh& c) {
        auto r = fn(c);
        addNormals(r);
        return r;
      },
      [](auto& r, int e) { scaleBack(r, e); });
}

}  // namespace lisse::limit::detail
