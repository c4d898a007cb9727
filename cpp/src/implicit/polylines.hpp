#pragma once
// What the curve methods share once their cells are known: locating the sign changes on the
// crossing edges and joining the directed segments into chains (private to the implicit layer).
#include <cstdint>
#include <utility>
#include <vector>

#include "lisse/implicit/enumerate.hpp"

namespace lisse::implicit::detail {

/// The zero of f on each of V edges pa -> pb (V by 2 each) with values fa, fb of opposite signs:
/// the midpoint, the linear interpolation, or bisection until |f| <= tolerance or the bracket
/// is one ulp (at most 80 halvings). Writes V by 2 points; counts the evaluations.
void locateCrossings(const Tape& tape, Locate locate, double tolerance, std::vector<double> pa,
                     std::vector<double> pb, std::vector<double> fa, std::vector<double> fb,
                     double* out, int64_t* pointEvals);

/// Chains of directed segments a -> b between vertex ids 0..V-1 (each vertex at most one
/// outgoing and one incoming segment) into res.chainOffsets / chainVertices / closed: open
/// chains from their first vertex, then the closed loops (repeating their first vertex).
void chainSegments(const std::vector<std::pair<int32_t, int32_t>>& segs, size_t V,
                   CurveResult& res);

}  // namespace lisse::implicit::detail
