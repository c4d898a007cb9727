// lisse._lisse.curves: the batched curve and surface kernels. The Python layer (lisse.curves,
// lisse.surfaces) validates shapes and dtypes once and calls these with C-contiguous float64.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "arrays.hpp"
#include "lisse/curves/bezier.hpp"
#include "lisse/curves/bspline.hpp"
#include "lisse/curves/domain.hpp"
#include "lisse/curves/polynomial.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;
using OptArray = std::optional<CArray<double>>;

// An uninitialised output buffer that becomes a numpy array without a copy.
struct Out {
  std::unique_ptr<double[]> data;
  size_t rows, cols;
  Out(size_t r, size_t c) : data(new double[r * c > 0 ? r * c : 1]), rows(r), cols(c) {}
  nb::object release() {
    double* p = data.release();
    nb::capsule owner(p, [](void* q) noexcept { delete[] static_cast<double*>(q); });
    size_t shape[2] = {rows, cols};
    return nb::cast(nb::ndarray<nb::numpy, double>(p, 2, shape, owner), nb::rv_policy::take_ownership);
  }
};

void need(bool ok, const std::string& msg) {
  if (!ok) throw std::invalid_argument(msg);
}

const double* weightsOf(const OptArray& w, size_t count) {
  if (!w) return nullptr;
  need(w->ndim() == 1 && w->shape(0) == count,
       "weights: expected shape (" + std::to_string(count) + ",), one per control point");
  return w->data();
}

void need2d(const CArray<double>& a, const char* name) {
  need(a.ndim() == 2 && a.shape(0) > 0 && a.shape(1) > 0,
       std::string(name) + ": expected a non-empty (n, d) array");
}

curves::BezierMethod bezierMethod(const std::string& m) {
  if (m == "bernstein") return curves::BezierMethod::Bernstein;
  if (m == "de-casteljau") return curves::BezierMethod::DeCasteljau;
  throw std::invalid_argument("method: expected 'bernstein' or 'de-casteljau', got '" + m + "'");
}

curves::PolyMethod polyMethod(const std::string& m) {
  if (m == "horner") return curves::PolyMethod::Horner;
  if (m == "naive") return curves::PolyMethod::Naive;
  if (m == "incremental") return curves::PolyMethod::Incremental;
  throw std::invalid_argument("method: expected 'horner', 'naive' or 'incremental', got '" + m + "'");
}

}  // namespace

void bindCurveGeometry(nb::module_& m);  // bind_curves_geometry.cpp
void bindCurveObjects(nb::module_& m);   // bind_curves_objects.cpp

void bindCurves(nb::module_& root) {
  nb::module_ m = root.def_submodule("curves", "Batched curve and surface kernels (lisse.curves)");

  m.def("poly_evaluate",
        [](const CArray<double>& coeffs, const CArray<double>& t, const std::string& method) {
          need2d(coeffs, "coeffs");
          const auto meth = polyMethod(method);
          const int n = int(coeffs.shape(0)) - 1, d = int(coeffs.shape(1));
          Out out(t.size(), d);
          {
            nb::gil_scoped_release g;
            curves::polyEvaluate(coeffs.data(), n, d, t.data(), t.size(), meth, out.data.get());
          }
          return out.release();
        },
        "coeffs"_a, "t"_a, nb::kw_only(), "method"_a = "horner",
        "Power-basis polynomial: coeffs (n+1, d), t (N,) -> (N, d).");

  m.def("bezier_evaluate",
        [](const CArray<double>& ctrl, const OptArray& w, const CArray<double>& t,
           const std::string& method, const std::string& outside) {
          need2d(ctrl, "control_points");
          const auto meth = bezierMethod(method);
          const auto o = curves::parseOutside(outside);
          const int n = int(ctrl.shape(0)) - 1, d = int(ctrl.shape(1));
          const double* wp = weightsOf(w, ctrl.shape(0));
          Out out(t.size(), d);
          {
            nb::gil_scoped_release g;
            curves::bezierEvaluate(ctrl.data(), n, d, wp, t.data(), t.size(), meth, o,
                                   out.data.get());
          }
          return out.release();
        },
        "control_points"_a, "weights"_a.none(), "t"_a, nb::kw_only(), "method"_a = "bernstein",
        "outside"_a = "error", "Bezier curve: control_points (n+1, d), t (N,) -> (N, d).");

  m.def("bezier_split",
        [](const CArray<double>& ctrl, double t) {
          need2d(ctrl, "control_points");
          const int n = int(ctrl.shape(0)) - 1, d = int(ctrl.shape(1));
          Out left(n + 1, d), right(n + 1, d);
          curves::bezierSplit(ctrl.data(), n, d, t, left.data.get(), right.data.get());
          return nb::make_tuple(left.release(), right.release());
        },
        "control_points"_a, nb::kw_only(), "t"_a,
        "De Casteljau split at t: (left, right), each (n+1, d) (pass homogeneous points for "
        "rational curves).");

  m.def("bezier_triangle_evaluate",
        [](const CArray<double>& ctrl, int degree, const OptArray& w, const CArray<double>& st,
           const std::string& outside) {
          need2d(ctrl, "control_points");
          need(degree >= 0 && ctrl.shape(0) == size_t(degree + 1) * (degree + 2) / 2,
               "control_points: a degree-" + std::to_string(degree) + " triangle needs " +
                   std::to_string((degree + 1) * (degree + 2) / 2) + " points, got " +
                   std::to_string(ctrl.shape(0)));
          need(st.ndim() == 2 && st.shape(1) == 2, "st: expected an (N, 2) array of (s, t)");
          const auto o = curves::parseOutside(outside);
          const int d = int(ctrl.shape(1));
          const double* wp = weightsOf(w, ctrl.shape(0));
          Out out(st.shape(0), d);
          {
            nb::gil_scoped_release g;
            curves::bezierTriangleEvaluate(ctrl.data(), degree, d, wp, st.data(), st.shape(0), o,
                                           out.data.get());
          }
          return out.release();
        },
        "control_points"_a, nb::kw_only(), "degree"_a, "weights"_a.none(), "st"_a,
        "outside"_a = "error",
        "Bezier triangle: control_points (M, d), st (N, 2) -> (N, d).");

  m.def("validate_knots",
        [](const CArray<double>& knots, int nCtrl, int degree, const std::string& name) {
          need(knots.ndim() == 1, name + ": expected a 1-D array");
          curves::validateKnots(knots.data(), int(knots.size()), nCtrl, degree, name.c_str());
        },
        "knots"_a, nb::kw_only(), "n_control"_a, "degree"_a, "name"_a = "knots",
        "Raises ValueError when the knot vector is not valid for n_control points of degree.");

  m.def("bspline_basis",
        [](const CArray<double>& knots, int degree, const CArray<double>& t, int order,
           const std::string& outside) {
          need(knots.ndim() == 1, "knots: expected a 1-D array");
          const auto o = curves::parseOutside(outside);
          Out values(t.size(), size_t(std::max(degree, 0)) + 1);
          std::vector<int32_t> spans(t.size());
          {
            nb::gil_scoped_release g;
            curves::bsplineBasis(knots.data(), int(knots.size()), degree, t.data(), t.size(), order,
                                 o, values.data.get(), spans.data());
          }
          return nb::make_tuple(values.release(), owned(std::move(spans), {t.size()}));
        },
        "knots"_a, nb::kw_only(), "degree"_a, "t"_a, "order"_a = 0, "outside"_a = "error",
        "Non-zero basis functions (or their order-th derivatives): (values (N, degree+1), spans "
        "(N,)).");

  m.def("bspline_evaluate",
        [](const CArray<double>& ctrl, const OptArray& w, const CArray<double>& knots, int degree,
           const CArray<double>& t, int order, const std::string& outside) {
          need2d(ctrl, "control_points");
          need(knots.ndim() == 1, "knots: expected a 1-D array");
          const auto o = curves::parseOutside(outside);
          const int n = int(ctrl.shape(0)), d = int(ctrl.shape(1));
          curves::validateKnots(knots.data(), int(knots.size()), n, degree, "knots");
          const double* wp = weightsOf(w, ctrl.shape(0));
          Out out(t.size(), d);
          {
            nb::gil_scoped_release g;
            curves::bsplineEvaluate(ctrl.data(), n, d, wp, knots.data(), degree, t.data(), t.size(),
                                    order, o, out.data.get());
          }
          return out.release();
        },
        "control_points"_a, "weights"_a.none(), "knots"_a, nb::kw_only(), "degree"_a, "t"_a,
        "order"_a = 0,
        "outside"_a = "error",
        "B-spline / NURBS curve: control_points (n, d), knots (n+degree+1,), t (N,) -> (N, d), "
        "the order-th derivative.");

  m.def("bspline_surface_evaluate",
        [](const CArray<double>& ctrl, const OptArray& w, const CArray<double>& ku, int pu,
           const CArray<double>& kv, int pv, const CArray<double>& u, const CArray<double>& v,
           int du, int dv, const std::string& outside) {
          need(ctrl.ndim() == 3 && ctrl.shape(0) > 0 && ctrl.shape(1) > 0 && ctrl.shape(2) > 0,
               "control_points: expected a non-empty (nu, nv, d) array");
          need(ku.ndim() == 1 && kv.ndim() == 1, "knots_u, knots_v: expected 1-D arrays");
          need(u.size() == v.size(), "u and v must have the same length");
          const auto o = curves::parseOutside(outside);
          const int nu = int(ctrl.shape(0)), nv = int(ctrl.shape(1)), d = int(ctrl.shape(2));
          curves::validateKnots(ku.data(), int(ku.size()), nu, pu, "knots_u");
          curves::validateKnots(kv.data(), int(kv.size()), nv, pv, "knots_v");
          const double* wp = nullptr;
          if (w) {
            need(w->ndim() == 2 && w->shape(0) == size_t(nu) && w->shape(1) == size_t(nv),
                 "weights: expected shape (nu, nv) = (" + std::to_string(nu) + ", " +
                     std::to_string(nv) + ")");
            wp = w->data();
          }
          Out out(u.size(), d);
          {
            nb::gil_scoped_release g;
            curves::bsplineSurfaceEvaluate(ctrl.data(), nu, nv, d, wp, ku.data(), pu, kv.data(), pv,
                                           u.data(), v.data(), u.size(), du, dv, o, out.data.get());
          }
          return out.release();
        },
        "control_points"_a, "weights"_a.none(), "knots_u"_a, nb::kw_only(), "degree_u"_a, "knots_v"_a,
        "degree_v"_a, "u"_a, "v"_a, "du"_a = 0, "dv"_a = 0, "outside"_a = "error",
        "Tensor-product B-spline / NURBS surface: control_points (nu, nv, d), u and v (N,) -> "
        "(N, d), the (du, dv) partial derivative.");

  m.attr("KNOT_TOLERANCE") = curves::kKnotTolerance;
  m.attr("MAX_DEGREE") = curves::kMaxDegree;
  bindCurveGeometry(m);
  bindCurveObjects(m);
}

}  // namespace lisse::py
