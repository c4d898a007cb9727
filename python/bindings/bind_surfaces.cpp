// lisse._lisse.surfaces: lisse::surfaces for Python. Surfaces are built from arrays (B-spline /
// NURBS, Bézier triangles) or from a Python function f(u, v) -> (n, d); the tessellators
// return (Mesh, uv). Long work releases the GIL; a Python function re-acquires it per batch.
#include <nanobind/stl/function.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>

#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "arrays.hpp"
#include "lisse/surfaces/surface.hpp"
#include "lisse/surfaces/tessellate.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;
namespace ls = lisse::surfaces;
using OptArray = std::optional<CArray<double>>;

std::vector<double> weightsOf(const OptArray& w, size_t count, const char* shape) {
  if (!w) return {};
  if (w->size() != count)
    throw std::invalid_argument(std::string("weights: expected shape ") + shape);
  return toVector(*w);
}

nb::tuple result(ls::Tessellation t) {
  const size_t n = t.uv.size() / 2;
  return nb::make_tuple(std::move(t.mesh), owned(std::move(t.uv), {n, 2}));
}

// f(u, v) -> (n, dimension) array, called with the GIL held; its errors propagate.
ls::CallbackSurface::Function pythonFunction(nb::callable f, int dimension) {
  return [f = std::move(f), dimension](const double* uv, size_t n, double* out) {
    nb::gil_scoped_acquire gil;
    std::vector<double> u(n), v(n);
    for (size_t k = 0; k < n; ++k) u[k] = uv[2 * k], v[k] = uv[2 * k + 1];
    nb::object r = f(owned(std::move(u), {n}), owned(std::move(v), {n}));
    nb::object a = nb::module_::import_("numpy").attr("ascontiguousarray")(r, "float64");
    const auto arr = nb::cast<CArray<double>>(a);
    if (arr.size() != n * static_cast<size_t>(dimension) || (arr.ndim() == 2 && arr.shape(0) != n))
      throw std::invalid_argument("surface.evaluate(u, v): expected an (" + std::to_string(n) +
                                  ", " + std::to_string(dimension) + ") array");
    std::memcpy(out, arr.data(), n * dimension * sizeof(double));
  };
}

ls::Domain domainOf(std::pair<double, double> u, std::pair<double, double> v, bool cu, bool cv) {
  return ls::Domain{u.first, u.second, v.first, v.second, cu, cv};
}

}  // namespace

void bindSurfaces(nb::module_& root) {
  nb::module_ m = root.def_submodule("surfaces", "Parametric surfaces and their tessellation "
                                                 "(lisse::surfaces; lisse.surfaces wraps it)");

  nb::class_<ls::Surface>(m, "Surface", "A parametric surface as the tessellators see it.")
      .def_prop_ro("dimension", &ls::Surface::dimension)
      .def_prop_ro("domain_u", [](const ls::Surface& s) {
        return std::make_pair(s.domain().u0, s.domain().u1);
      })
      .def_prop_ro("domain_v", [](const ls::Surface& s) {
        return std::make_pair(s.domain().v0, s.domain().v1);
      })
      .def_prop_ro("closed_u", [](const ls::Surface& s) { return s.domain().closedU; })
      .def_prop_ro("closed_v", [](const ls::Surface& s) { return s.domain().closedV; })
      .def("pole_sides", [](const ls::Surface& s) {
        const std::vector<bool> p = ls::poleSides(s);
        return nb::make_tuple(bool(p[0]), bool(p[1]), bool(p[2]), bool(p[3]));
      }, "Which sides (u = u0, u = u1, v = v0, v = v1) collapse to one point.");

  nb::class_<ls::BSplineSurface, ls::Surface>(m, "BSplineSurface")
      .def(
          "__init__",
          [](ls::BSplineSurface* self, const CArray<double>& ctrl, const OptArray& weights,
             const CArray<double>& knotsU, int degreeU, const CArray<double>& knotsV,
             int degreeV, bool closedU, bool closedV) {
            if (ctrl.ndim() != 3)
              throw std::invalid_argument("control_points: expected a (nu, nv, d) array");
            const int nu = int(ctrl.shape(0)), nv = int(ctrl.shape(1)), d = int(ctrl.shape(2));
            new (self) ls::BSplineSurface(toVector(ctrl), nu, nv, d,
                                          weightsOf(weights, size_t(nu) * nv, "(nu, nv)"),
                                          toVector(knotsU), degreeU, toVector(knotsV), degreeV,
                                          closedU, closedV);
          },
          "control_points"_a, "weights"_a.none(), "knots_u"_a, nb::kw_only(), "degree_u"_a,
          "knots_v"_a,
          "degree_v"_a, "closed_u"_a = false, "closed_v"_a = false);

  nb::class_<ls::BezierTriangleSurface, ls::Surface>(m, "BezierTriangleSurface")
      .def(
          "__init__",
          [](ls::BezierTriangleSurface* self, const CArray<double>& ctrl, int degree,
             const OptArray& weights) {
            if (ctrl.ndim() != 2)
              throw std::invalid_argument("control_points: expected an (m, d) array");
            new (self) ls::BezierTriangleSurface(toVector(ctrl), degree, int(ctrl.shape(1)),
                                                 weightsOf(weights, ctrl.shape(0), "(m,)"));
          },
          "control_points"_a, nb::kw_only(), "degree"_a, "weights"_a.none());

  nb::class_<ls::CallbackSurface, ls::Surface>(m, "CallbackSurface")
      .def(
          "__init__",
          [](ls::CallbackSurface* self, nb::callable f, std::pair<double, double> domainU,
             std::pair<double, double> domainV, bool closedU, bool closedV, int dimension) {
            new (self) ls::CallbackSurface(domainOf(domainU, domainV, closedU, closedV),
                                           dimension, pythonFunction(std::move(f), dimension));
          },
          "function"_a, nb::kw_only(), "domain_u"_a, "domain_v"_a, "closed_u"_a = false, "closed_v"_a = false,
          "dimension"_a = 3, "function(u, v) -> (n, dimension) array of points.");

  m.def(
      "tessellate",
      [](const ls::Surface& s, int64_t nu, int64_t nv, bool triangles) {
        ls::Tessellation t = [&] {
          nb::gil_scoped_release g;
          return ls::tessellateUniform(s, nu, nv, triangles);
        }();
        return result(std::move(t));
      },
      "surface"_a, nb::kw_only(), "nu"_a, "nv"_a, "triangles"_a = false, "Uniform grid -> (Mesh, uv (V, 2)).");
  m.def(
      "tessellate_quadtree",
      [](const ls::Surface& s, double tolerance, int maxDepth, int minDepth, bool conforming,
         int64_t maxCells) {
        ls::QuadtreeOptions o;
        o.tolerance = tolerance, o.maxDepth = maxDepth, o.minDepth = minDepth;
        o.conforming = conforming, o.maxCells = maxCells;
        ls::Tessellation t = [&] {
          nb::gil_scoped_release g;
          return ls::tessellateQuadtree(s, o);
        }();
        return result(std::move(t));
      },
      "surface"_a, nb::kw_only(), "tolerance"_a, "max_depth"_a = 8, "min_depth"_a = 1, "conforming"_a = true,
      "max_cells"_a = ls::kDefaultMaxCells, "Adaptive quadtree -> (Mesh, uv (V, 2)).");
  m.def(
      "tessellate_48",
      [](const ls::Surface& s, double tolerance, int maxDepth, int minDepth, int64_t maxCells) {
        ls::FourEightOptions o;
        o.tolerance = tolerance, o.maxDepth = maxDepth, o.minDepth = minDepth;
        o.maxCells = maxCells;
        ls::Tessellation t = [&] {
          nb::gil_scoped_release g;
          return ls::tessellateFourEight(s, o);
        }();
        return result(std::move(t));
      },
      "surface"_a, nb::kw_only(), "tolerance"_a, "max_depth"_a = 16, "min_depth"_a = 2,
      "max_cells"_a = ls::kDefaultMaxCells, "Adaptive 4-8 mesh -> (Mesh, uv (V, 2)).");
  m.def(
      "tessellate_triangle",
      [](const ls::Surface& s, int64_t n) {
        ls::Tessellation t = [&] {
          nb::gil_scoped_release g;
          return ls::tessellateTriangle(s, n);
        }();
        return result(std::move(t));
      },
      "surface"_a, nb::kw_only(), "n"_a, "Uniform triangular grid of n^2 triangles -> (Mesh, st (V, 2)).");
  m.def(
      "parametric_deviation",
      [](const ls::Surface& s, const Mesh& mesh, const CArray<double>& uv, int samples) {
        if (uv.ndim() != 2 || uv.shape(1) != 2 ||
            uv.shape(0) != static_cast<size_t>(mesh.numVertices()))
          throw std::invalid_argument("uv: expected shape (" + std::to_string(mesh.numVertices()) +
                                      ", 2), one row per mesh vertex");
        nb::gil_scoped_release g;
        return ls::parametricDeviation(s, mesh, uv.data(), samples);
      },
      "surface"_a, "mesh"_a, "uv"_a, nb::kw_only(), "samples"_a = 4,
      "Max |S(sum b_i uv_i) - sum b_i P_i| over barycentric samples of every fan triangle.");
}

}  // namespace lisse::py
