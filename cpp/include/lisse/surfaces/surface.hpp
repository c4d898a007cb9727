#pragma once
/// lisse::surfaces: parametric surfaces as the tessellators see them. A Surface is a batched
/// evaluator over a rectangular parameter domain (u, v) in [u0, u1] x [v0, v1], with flags for
/// closed directions (a seam to weld, e.g. the v = 0 / v = 1 meridian of a surface of revolution).
/// Three kinds are provided: B-spline / NURBS surfaces and Bézier triangles (evaluated by the
/// lisse::curves kernels) and CallbackSurface (any batched function, e.g. a Python one).
///
/// The tessellators evaluate on a dyadic lattice: u = u0 + (u1 - u0) i / Ru, v likewise with j
/// and Rv (i in [0, Ru], j in [0, Rv]; i == Ru gives u1 exactly). Surface::lattice() hands them
/// a LatticeEvaluator for one lattice; the B-spline one caches its basis functions per lattice
/// line, so a point costs (pu+1)(pv+1) multiply-adds per coordinate.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace lisse::surfaces {

/// The parameter rectangle and its closed directions.
struct Domain {
  double u0 = 0.0, u1 = 1.0, v0 = 0.0, v1 = 1.0;
  bool closedU = false;  ///< S(u0, v) == S(u1, v): the two sides are welded into one seam
  bool closedV = false;  ///< S(u, v0) == S(u, v1)
};

/// Evaluates a surface at the points of one lattice (see the file comment).
class LatticeEvaluator {
 public:
  virtual ~LatticeEvaluator() = default;
  /// ij: n by 2 lattice coordinates (i, j), 0 <= i <= Ru, 0 <= j <= Rv; out: n by dimension.
  virtual void evaluate(const int64_t* ij, size_t n, double* out) = 0;
};

class Surface {
 public:
  explicit Surface(Domain domain, int dimension);
  virtual ~Surface() = default;

  const Domain& domain() const { return domain_; }
  /// Coordinates per point (2 or 3 for the tessellators, which pad 2-D points with z = 0).
  int dimension() const { return dimension_; }

  /// uv: n by 2 parameters inside the domain; out: n by dimension(). Called from one thread at a
  /// time by the tessellators, in batches (a kernel may be parallel inside).
  virtual void evaluate(const double* uv, size_t n, double* out) const = 0;

  /// An evaluator for the lattice Ru x Rv over this domain (Ru, Rv >= 1). The default converts
  /// the lattice points to (u, v) and calls evaluate().
  virtual std::unique_ptr<LatticeEvaluator> lattice(int64_t Ru, int64_t Rv) const;

  /// The lattice point's parameters, exact at both ends (i == 0 -> u0, i == R -> u1).
  static double latticeParameter(double lo, double hi, int64_t i, int64_t R);

 private:
  Domain domain_;
  int dimension_;
};

/// A surface given by a batched function (uv: n by 2, out: n by dimension). Errors the function
/// throws propagate out of the tessellator that called it; a non-finite value it returns is a
/// std::invalid_argument naming the (u, v) where it came from.
class CallbackSurface : public Surface {
 public:
  using Function = std::function<void(const double* uv, size_t n, double* out)>;
  CallbackSurface(Domain domain, int dimension, Function f);
  void evaluate(const double* uv, size_t n, double* out) const override;

 private:
  Function f_;
};

/// A tensor-product B-spline or NURBS surface (lisse::curves::bsplineSurfaceEvaluate): the
/// arrays are copied and validated (std::invalid_argument naming knots_u, knots_v, weights).
/// ctrl: nu by nv by d (v fastest); weights: nu by nv or empty; knotsU: nu + pu + 1;
/// knotsV: nv + pv + 1. The domain is [knotsU[pu], knotsU[nu]] x [knotsV[pv], knotsV[nv]].
class BSplineSurface : public Surface {
 public:
  BSplineSurface(std::vector<double> ctrl, int nu, int nv, int d, std::vector<double> weights,
                 std::vector<double> knotsU, int pu, std::vector<double> knotsV, int pv,
                 bool closedU = false, bool closedV = false);
  void evaluate(const double* uv, size_t n, double* out) const override;
  std::unique_ptr<LatticeEvaluator> lattice(int64_t Ru, int64_t Rv) const override;

 private:
  friend class BSplineLattice;
  std::vector<double> ctrl_, weights_, knotsU_, knotsV_;
  std::vector<double> homogeneous_;  // nu by nv by (d+1 when rational, else d): (w P, w)
  int nu_, nv_, pu_, pv_;
};

/// A Bézier triangle of degree n (lisse::curves::bezierTriangleEvaluate): ctrl
/// (n+1)(n+2)/2 by d in the `bezier` package's order, weights one per node or empty. Its
/// parameters (s, t) lie in the triangle s, t >= 0, s + t <= 1; the domain rectangle is the unit
/// square (tessellateTriangle only evaluates inside the triangle).
class BezierTriangleSurface : public Surface {
 public:
  BezierTriangleSurface(std::vector<double> ctrl, int degree, int d, std::vector<double> weights);
  void evaluate(const double* st, size_t n, double* out) const override;

 private:
  std::vector<double> ctrl_, weights_;
  int degree_;
};

/// Which sides of the domain collapse to one point (poles): [u = u0, u = u1, v = v0, v = v1].
/// A side is a pole when 9 points along it spread by at most 1e-12 times the scale (the largest
/// extent of the four corners and of those points, at least 1). One batch of 40 evaluations.
std::vector<bool> poleSides(const Surface& s);

}  // namespace lisse::surfaces
