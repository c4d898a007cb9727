// lisse._lisse.curves, part 2 (bind_curves.cpp calls bindCurveGeometry): the curve geometry algorithms (knots, degree, interpolation, arc
// length, closest points, boxes, flattening, adaptive sampling, intersection) and SVG path data.
// A curve crosses the boundary as (control_points, weights | None, knots | None, degree);
// knots None is the Bézier curve of that degree.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "arrays.hpp"
#include "interrupt.hpp"
#include "lisse/curves/curve.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/intersect.hpp"
#include "lisse/curves/knots.hpp"
#include "lisse/curves/svg.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;
using OptArray = std::optional<CArray<double>>;

void need(bool ok, const std::string& msg) {
  if (!ok) throw std::invalid_argument(msg);
}
// A literal message stays a pointer until it is needed (no string made per call).
void need(bool ok, const char* msg) {
  if (!ok) throw std::invalid_argument(msg);
}

curves::Curve curveOf(const CArray<double>& ctrl, const OptArray& w, const OptArray& knots, int degree) {
  need(ctrl.ndim() == 2 && ctrl.shape(0) > 0 && ctrl.shape(1) > 0,
       "control_points: expected a non-empty (n, d) array");
  need(ctrl.shape(0) < (size_t(1) << 31), "control_points: too many points");
  const int n = int(ctrl.shape(0)), d = int(ctrl.shape(1));
  if (w) need(w->ndim() == 1 && w->shape(0) == ctrl.shape(0), "weights: expected one per control point");
  const double* wp = w ? w->data() : nullptr;
  // (the messages made only on failure: this runs for every curve of every call)
  if (!knots) {
    if (degree != n - 1)
      throw std::invalid_argument("degree: a Bézier curve of " + std::to_string(n) + " points has degree " +
                                  std::to_string(n - 1));
    return curves::Curve::bezier(ctrl.data(), n, d, wp);
  }
  need(knots->ndim() == 1, "knots: expected a 1-D array");
  if (knots->shape(0) != size_t(n) + degree + 1)
    throw std::invalid_argument("knots: expected " + std::to_string(n + degree + 1) + " knots, got " +
                                std::to_string(knots->shape(0)));
  return curves::Curve::bspline(ctrl.data(), n, d, knots->data(), degree, wp);
}

nb::object array1(std::vector<double>&& v) {
  const size_t n = v.size();
  return owned(std::move(v), {n});
}
nb::object array2(std::vector<double>&& v, size_t cols) {
  const size_t n = cols ? v.size() / cols : 0;
  return owned(std::move(v), {n, cols});
}

/// (control_points, weights | None, knots) of a curve.
nb::tuple curveArrays(curves::Curve&& c) {
  const int d = c.dim;
  nb::object w = c.rational() ? array1(std::move(c.weights)) : nb::none();
  return nb::make_tuple(array2(std::move(c.points), d), w, array1(std::move(c.knots)));
}

curves::SvgPath svgOf(const CArray<int8_t>& kind, const CArray<double>& points,
                      const CArray<double>& weight, const CArray<double>& arc,
                      const CArray<uint8_t>& closing, const CArray<double>& source,
                      const CArray<int64_t>& offsets, const CArray<double>& starts,
                      const CArray<uint8_t>& closed) {
  const size_t S = kind.size(), P = closed.size();
  need(points.size() == 8 * S && weight.size() == S && arc.size() == 4 * S && closing.size() == S &&
           source.size() == 4 * S,
       "path: inconsistent segment arrays");
  need(offsets.size() == P + 1 && starts.size() == 2 * P, "path: inconsistent subpath arrays");
  for (size_t i = 0; i < S; ++i) need(kind.data()[i] >= 1 && kind.data()[i] <= 4, "path: bad segment kind");
  need(offsets.data()[0] == 0 && offsets.data()[P] == int64_t(S), "path: bad subpath offsets");
  for (size_t i = 0; i < P; ++i) need(offsets.data()[i] <= offsets.data()[i + 1], "path: bad subpath offsets");
  curves::SvgPath p;
  p.kind = toVector(kind);
  p.points = toVector(points);
  p.weight = toVector(weight);
  p.arc = toVector(arc);
  p.closing = toVector(closing);
  p.source = toVector(source);
  p.offsets = toVector(offsets);
  p.starts = toVector(starts);
  p.closed = toVector(closed);
  return p;
}

}  // namespace

void bindCurveGeometry(nb::module_& m) {
// The curve's three arrays go by position, its degree and everything after by keyword.
#define LISSE_CURVE_ARGS \
  "control_points"_a, "weights"_a.none(), "knots"_a.none(), nb::kw_only(), "degree"_a
  m.def("insert_knot",
        [](const CArray<double>& c, const OptArray& w, const OptArray& k, int p, double u, int times) {
          return curveArrays(curves::insertKnot(curveOf(c, w, k, p), u, times));
        },
        LISSE_CURVE_ARGS, "u"_a, "times"_a = 1, "Boehm insertion: (control_points, weights, knots).");
  m.def("refine_knots",
        [](const CArray<double>& c, const OptArray& w, const OptArray& k, int p, const CArray<double>& x) {
          return curveArrays(curves::refineKnots(curveOf(c, w, k, p), x.data(), x.size()));
        },
        LISSE_CURVE_ARGS, "new_knots"_a, "Knot refinement: (control_points, weights, knots).");
  m.def("to_bezier",
        [](const CArray<double>& c, const OptArray& w, const OptArray& k, int p) {
          const curves::Curve curve = curveOf(c, w, k, p);
          std::vector<curves::Curve> pieces = curves::toBezier(curve);
          std::vector<double> P, W, br = curve.breaks();
          for (const auto& pc : pieces) {
            P.insert(P.end(), pc.points.begin(), pc.points.end());
            W.insert(W.end(), pc.weights.begin(), pc.weights.end());
          }
          const size_t n = pieces.size(), r = size_t(p) + 1, d = curve.dim;
          nb::object wo = curve.rational() ? owned(std::move(W), {n, r}) : nb::none();
          return nb::make_tuple(owned(std::move(P), {n, r, d}), wo, array1(std::move(br)));
        },
        LISSE_CURVE_ARGS, "Bézier pieces: (points (P, degree+1, d), weights (P, degree+1) | None, breaks (P+1,)).");
  m.def("bezier_elevate",
        [](const CArray<double>& c, const OptArray& w, int times) {
          return curveArrays(curves::elevateBezier(curveOf(c, w, std::nullopt, int(c.shape(0)) - 1), times));
        },
        "control_points"_a, "weights"_a.none(), nb::kw_only(), "times"_a = 1);
  m.def("bezier_reduce",
        [](const CArray<double>& c, const OptArray& w) {
          return curveArrays(curves::reduceBezierDegree(curveOf(c, w, std::nullopt, int(c.shape(0)) - 1)));
        },
        "control_points"_a, "weights"_a.none());
  m.def("interpolate",
        [](const CArray<double>& q, int degree, const std::string& par) {
          need(q.ndim() == 2 && q.shape(1) > 0, "points: expected an (n, d) array");
          const auto pz = curves::parseParametrization(par);
          std::vector<double> u;
          curves::Curve c;
          {
            InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
            nb::gil_scoped_release g;
            c = curves::interpolatePoints(q.data(), q.shape(0), int(q.shape(1)), degree, pz, u);
          }
          const int p = c.degree;
          nb::tuple arrays = curveArrays(std::move(c));
          return nb::make_tuple(arrays[0], arrays[2], p, array1(std::move(u)));
        },
        "points"_a, nb::kw_only(), "degree"_a, "parametrization"_a,
        "Interpolating B-spline: (control_points, knots, degree, params).");
  m.def("length",
        [](const CArray<double>& c, const OptArray& w, const OptArray& k, int p, double tol) {
          const curves::Curve curve = curveOf(c, w, k, p);
          InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
          nb::gil_scoped_release g;
          return curves::arcLengthTable(curve, tol).length();
        },
        LISSE_CURVE_ARGS, "tolerance"_a);
  m.def("arc_length_parameter",
        [](const CArray<double>& c, const OptArray& w, const OptArray& k, int p, const CArray<double>& s,
           double tol) {
          const curves::Curve curve = curveOf(c, w, k, p);
          std::vector<double> t(s.size());
          {
            InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
            nb::gil_scoped_release g;
            const curves::ArcLengthTable table = curves::arcLengthTable(curve, tol);
            curves::arcLengthParameters(table, s.data(), s.size(), t.data());
          }
          return array1(std::move(t));
        },
        LISSE_CURVE_ARGS, "s"_a, "tolerance"_a);
  m.def("closest_point",
        [](const CArray<double>& c, const OptArray& w, const OptArray& k, int p, const CArray<double>& q,
           int samples, int seeds, int iterations) {
          const curves::Curve curve = curveOf(c, w, k, p);
          need(q.ndim() == 2 && q.shape(1) == size_t(curve.dim),
               "points: expected (K, " + std::to_string(curve.dim) + ") for a " + std::to_string(curve.dim) + "-D curve");
          curves::ClosestPoints r;
          {
            InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
            nb::gil_scoped_release g;
            r = curves::closestPoints(curve, q.data(), q.shape(0), samples, seeds, iterations);
          }
          nb::list uncertified;  // (usually empty: the queries whose certification hit its bounds)
          for (const size_t k : r.uncertified) uncertified.append(k);
          return nb::make_tuple(array1(std::move(r.t)), array2(std::move(r.point), curve.dim),
                                array1(std::move(r.distance)), array1(std::move(r.residual)), uncertified);
        },
        LISSE_CURVE_ARGS, "points"_a, "samples_per_piece"_a = 16, "seeds"_a = 3, "iterations"_a = 30);
  m.def("polyline_distance",
        [](const CArray<double>& q, const CArray<double>& P) {
          need(q.ndim() == 2 && P.ndim() == 2 && q.shape(1) == P.shape(1) && P.shape(0) > 0,
               "points, polyline: expected (K, d) and (M, d) arrays with M >= 1");
          std::vector<double> out(q.shape(0));
          {
            InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
            nb::gil_scoped_release g;
            curves::polylineDistance(q.data(), q.shape(0), P.data(), P.shape(0), int(P.shape(1)),
                                     out.data());
          }
          return array1(std::move(out));
        },
        "points"_a, "polyline"_a);
  m.def("bounding_box",
        [](const CArray<double>& c, const OptArray& w, const OptArray& k, int p) {
          const curves::Curve curve = curveOf(c, w, k, p);
          std::vector<double> lo(curve.dim), hi(curve.dim);
          curves::boundingBox(curve, lo.data(), hi.data());
          return nb::make_tuple(array1(std::move(lo)), array1(std::move(hi)));
        },
        LISSE_CURVE_ARGS);
  m.def("bezier_flatten",
        [](const CArray<double>& c, const OptArray& w, double tol, int maxDepth, size_t maxPoints) {
          const curves::Curve curve = curveOf(c, w, std::nullopt, int(c.shape(0)) - 1);
          curves::Polyline line;
          {
            InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
            nb::gil_scoped_release g;
            curves::flattenBezier(curve, tol, maxDepth, maxPoints, false, line);
          }
          return nb::make_tuple(array2(std::move(line.points), curve.dim), line.tolerance);
        },
        "control_points"_a, "weights"_a.none(), nb::kw_only(), "tolerance"_a, "max_depth"_a,
        "max_points"_a);
  m.def("sample_adaptive",
        [](nb::callable f, int dim, double a, double b, double tol, uint64_t seed, int initial,
           int maxDepth, int probes, size_t maxSamples) {
          nb::module_ np = nb::module_::import_("numpy");
          nb::object f64 = np.attr("float64");
          curves::CurveFunction fn = [&](const double* t, size_t n, double* out) {
            nb::object r = f(array1(std::vector<double>(t, t + n)));
            nb::object arr = np.attr("ascontiguousarray")(r, "dtype"_a = f64);
            const auto got = nb::cast<CArray<double>>(arr);
            const bool ok = (got.ndim() == 2 && got.shape(0) == n && got.shape(1) == size_t(dim)) ||
                            (dim == 1 && got.ndim() == 1 && got.shape(0) == n);
            need(ok, "f: expected an (N, " + std::to_string(dim) + ") array for N = " +
                         std::to_string(n) + " parameters");
            std::memcpy(out, got.data(), n * dim * sizeof(double));
          };
          curves::Samples s = curves::sampleAdaptive(fn, dim, a, b, tol, seed, initial, maxDepth,
                                                     probes, maxSamples);
          return nb::make_tuple(array1(std::move(s.t)), array2(std::move(s.points), dim), s.tolerance);
        },
        "f"_a, nb::kw_only(), "dim"_a, "a"_a, "b"_a, "tolerance"_a, "seed"_a, "initial"_a, "max_depth"_a,
        "probes"_a, "max_samples"_a);
  m.def("intersect",
        [](const CArray<double>& ca, const CArray<double>& cb, const OptArray& wa,
           const OptArray& ka, int pa, const OptArray& wb, const OptArray& kb, int pb, double tol,
           int maxDepth, size_t maxPairs) {
          const curves::Curve a = curveOf(ca, wa, ka, pa), b = curveOf(cb, wb, kb, pb);
          curves::Intersections r;
          {
            InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
            nb::gil_scoped_release g;
            r = curves::intersect(a, b, tol, maxDepth, maxPairs);
          }
          // One (K, 2 + d) array of rows (s, t, point) and the overlaps: fewer arrays to make.
          const size_t K = r.s.size(), cols = 2 + size_t(a.dim);
          std::vector<double> rows(K * cols);
          for (size_t i = 0; i < K; ++i) {
            rows[i * cols] = r.s[i];
            rows[i * cols + 1] = r.t[i];
            std::copy(r.points.begin() + i * a.dim, r.points.begin() + (i + 1) * a.dim, rows.begin() + i * cols + 2);
          }
          // No overlaps (the usual case): None, for which Python makes the empty array at
          // less cost than a second array crossing the boundary.
          if (r.overlaps.empty()) return nb::make_tuple(array2(std::move(rows), cols), nb::none());
          return nb::make_tuple(array2(std::move(rows), cols), array2(std::move(r.overlaps), 4));
        },
        "a_control_points"_a, "b_control_points"_a, nb::kw_only(), "a_weights"_a.none(),
        "a_knots"_a.none(), "a_degree"_a, "b_weights"_a.none(), "b_knots"_a.none(), "b_degree"_a,
        "tolerance"_a, "max_depth"_a, "max_pairs"_a);
#undef LISSE_CURVE_ARGS

  m.def("svg_parse",
        [](nb::bytes d) {
          curves::SvgPath p;
          {
            const std::string_view view(d.c_str(), d.size());
            InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
            nb::gil_scoped_release g;
            p = curves::parseSvgPath(view);
          }
          const size_t S = p.segments(), P = p.subpaths();
          nb::dict out;
          out["kind"] = owned(std::move(p.kind), {S});
          out["points"] = owned(std::move(p.points), {S, 4, 2});
          out["weight"] = owned(std::move(p.weight), {S});
          out["arc"] = owned(std::move(p.arc), {S, 4});
          out["closing"] = owned(std::move(p.closing), {S});
          out["source"] = owned(std::move(p.source), {S, 4});
          out["offsets"] = owned(std::move(p.offsets), {P + 1});
          out["starts"] = owned(std::move(p.starts), {P, 2});
          out["closed"] = owned(std::move(p.closed), {P});
          return out;
        },
        "d"_a, "SVG path data (UTF-8 bytes) -> dict of flat arrays (see lisse/curves/svg.hpp).");
  m.def("svg_write",
        [](const CArray<int8_t>& kind, const CArray<double>& points, const CArray<double>& weight,
           const CArray<double>& arc, const CArray<uint8_t>& closing, const CArray<double>& source,
           const CArray<int64_t>& offsets, const CArray<double>& starts, const CArray<uint8_t>& closed) {
          return curves::writeSvgPath(svgOf(kind, points, weight, arc, closing, source, offsets, starts, closed));
        },
        nb::kw_only(), "kind"_a, "points"_a, "weight"_a, "arc"_a, "closing"_a, "source"_a,
        "offsets"_a, "starts"_a, "closed"_a, "The flat arrays (svg_parse's dict, by keyword) -> SVG path data.");
  m.def("svg_flatten",
        [](const CArray<int8_t>& kind, const CArray<double>& points, const CArray<double>& weight,
           const CArray<double>& arc, const CArray<uint8_t>& closing, const CArray<double>& source,
           const CArray<int64_t>& offsets, const CArray<double>& starts, const CArray<uint8_t>& closed, double tol, size_t maxPoints) {
          const curves::SvgPath p = svgOf(kind, points, weight, arc, closing, source, offsets, starts, closed);
          std::vector<int64_t> off;
          double used = 0;
          std::vector<double> pts;
          {
            InterruptScope interruptible;  // Ctrl-C: KeyboardInterrupt
            nb::gil_scoped_release g;
            pts = curves::flattenSvgPath(p, tol, maxPoints, off, used);
          }
          const size_t n = off.size();
          return nb::make_tuple(array2(std::move(pts), 2), owned(std::move(off), {n}), used);
        },
        nb::kw_only(), "kind"_a, "points"_a, "weight"_a, "arc"_a, "closing"_a, "source"_a,
        "offsets"_a, "starts"_a, "closed"_a, "tolerance"_a, "max_points"_a);
  m.attr("MIN_RELATIVE_TOLERANCE") = curves::kMinRelativeTolerance;
  m.attr("DEFAULT_MAX_POINTS") = curves::kDefaultMaxPoints;
}

}  // namespace lisse::py
