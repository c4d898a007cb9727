#pragma once
// What the curve methods share once their cells are known: locating the sign changes on the
// crossing edges and joining the directed segments into chains (private to the implicit layer).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "lisse/implicit/enumerate.hpp"

namespace lisse::implicit::detail {

/// Where along an edge from value fa to value fb (of opposite signs) the linear interpolant
/// vanishes: fa / (fa - fb), on halves where fa - fb overflows (values near 1e308). An
/// infinite value (an expression that overflows, sqrt(x^2 + ...) beyond 1e154) puts the crossing
/// at the other, finite end, two at the middle: inf / inf made NaN vertices (a sphere of radius
/// 1e200 was 8 triangles of NaN points, a circle of radius 1e200 a polyline of NaN points).
inline double crossingFraction(double fa, double fb) {
  const bool ia = std::isinf(fa), ib = std::isinf(fb);
  if (ia || ib) return ia && ib ? 0.5 : (ia ? 1.0 : 0.0);
  const double d = fa - fb;
  return std::isfinite(d) ? fa / d : (0.5 * fa) / (0.5 * fa - 0.5 * fb);
}

/// The sign code of a corner value under "undefined = no surface" (enumerate.hpp): 1 if
/// negative, 0 if >= 0, 2 if NaN. An edge crosses iff its ends' codes differ by exactly 1
/// (code a ^ code b == 1): both defined, of opposite signs.
inline uint8_t signCode(double v) { return static_cast<uint8_t>((v < 0) | ((v != v) << 1)); }
/// Whether a cell's corner values hold a NaN: such a cell emits nothing (enumerate.hpp).
template <size_t N>
inline bool hasNaN(const double (&v)[N]) {
  bool any = false;
  for (double q : v) any |= std::isnan(q);
  return any;
}
/// Whether a cell with these corner codes (OR-ed) emits nothing because f is undefined there.
inline bool undefinedCorner(uint8_t orOfCodes) { return orOfCodes & 2; }

/// The zero of f on each of V edges pa -> pb (V by 2 each) with values fa, fb of opposite signs
/// (finite or infinite, never NaN): the midpoint, the linear interpolation, or bisection until
/// |f| <= tolerance or the bracket is one ulp (at most 80 halvings); a NaN midpoint ends the
/// bisection with the linear interpolation of the last bracket (whose ends are defined, of
/// opposite signs). Writes V by 2 points; counts the evaluations.
void locateCrossings(const Tape& tape, Locate locate, double tolerance, std::vector<double> pa,
                     std::vector<double> pb, std::vector<double> fa, std::vector<double> fb,
                     double* out, int64_t* pointEvals);

/// Chains of directed segments a -> b between vertex ids 0..V-1 (each vertex at most one
/// outgoing and one incoming segment) into res.chainOffsets / chainVertices / closed: open
/// chains from their first vertex, then the closed loops (repeating their first vertex).
void chainSegments(const std::vector<std::pair<int32_t, int32_t>>& segs, size_t V,
                   CurveResult& res);

}  // namespace lisse::implicit::detail
