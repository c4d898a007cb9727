#pragma once
/// B-splines and NURBS (curves and tensor-product surfaces) on one machinery: knot spans,
/// Cox-de Boor basis functions and their derivatives (Piegl & Tiller A2.1-A2.3), de Boor style
/// evaluation, rational derivatives by the Leibniz rule (A4.2, A4.4).
///
/// Knot vectors: nCtrl + degree + 1 non-decreasing values; the domain is
/// [knots[degree], knots[nCtrl]], which must be non-empty; no knot may repeat more than
/// degree + 1 times. Knots closer than kKnotTolerance * (domain length) count as equal when a
/// knot vector is classified (clamped / uniform); the kernels themselves compare exactly.
#include <cstddef>
#include <cstdint>

#include "lisse/curves/domain.hpp"

namespace lisse::curves {

/// The one documented tolerance for knot classification (relative to the domain length).
constexpr double kKnotTolerance = 1e-10;
/// Highest degree the B-spline kernels accept (their scratch lives on the stack).
constexpr int kMaxDegree = 48;
/// Highest derivative order of a rational curve or surface: the Leibniz quotient costs
/// O(order^2) per point (O(du^2 dv^2) on a surface). Polynomial ones have no bound: past the
/// degree their derivatives are zero, computed as those of order degree + 1.
constexpr int kMaxRationalOrder = kMaxDegree;

/// Throws std::invalid_argument naming `name` (e.g. "knots") when the count is not
/// nCtrl + degree + 1, a value is not finite, the values decrease, a knot repeats more than
/// degree + 1 times or the domain is empty, the knot range overflows, or two knots differ by
/// less than 1e-305 times the range or by a denormal amount (< 2.2e-308: 1 / gap overflows and
/// the basis would be NaN); also for degree < 0 or > kMaxDegree, nCtrl < degree+1.
void validateKnots(const double* knots, int nKnots, int nCtrl, int degree, const char* name);

/// Span index k in [degree, nCtrl-1] with knots[k] <= u < knots[k+1] (the last non-empty span
/// for u at or beyond the right end, the first for u before the left end). `hint` is tried
/// first (sorted batches then cost O(1) per parameter).
int findSpan(const double* knots, int nCtrl, int degree, double u, int hint);

/// The degree+1 non-zero basis functions at u in span k: N[0..degree] (A2.2).
void basisFunctions(const double* knots, int degree, int span, double u, double* N);

/// Basis functions and derivatives up to `order`: ders (order+1) by (degree+1), row k the k-th
/// derivatives; rows beyond the degree are zero (A2.3).
void basisDerivatives(const double* knots, int degree, int span, double u, int order, double* ders);

/// Basis values (or `order`-th derivatives) at N parameters: values N by (degree+1), spans N
/// (values[i][j] belongs to basis function spans[i] - degree + j).
void bsplineBasis(const double* knots, int nKnots, int degree, const double* t, size_t N,
                  int order, Outside o, double* values, int32_t* spans);

/// Curve: ctrl nCtrl by d; weights nCtrl (> 0) or nullptr; knots nCtrl+degree+1; t N;
/// out N by d: the `order`-th derivative (0 = position). Parallel for large N.
void bsplineEvaluate(const double* ctrl, int nCtrl, int d, const double* weights,
                     const double* knots, int degree, const double* t, size_t N, int order,
                     Outside o, double* out);

/// Surface: ctrl nu by nv by d (v fastest); weights nu by nv or nullptr; knotsU nu+pu+1,
/// knotsV nv+pv+1; u, v: N each; out N by d, the mixed partial d^(du+dv) S / du^du dv^dv.
void bsplineSurfaceEvaluate(const double* ctrl, int nu, int nv, int d, const double* weights,
                            const double* knotsU, int pu, const double* knotsV, int pv,
                            const double* u, const double* v, size_t N, int du, int dv, Outside o,
                            double* out);

}  // namespace lisse::curves
