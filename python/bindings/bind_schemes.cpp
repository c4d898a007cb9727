// _lisse.schemes, lisse::schemes for Python: subdivide (-> Mesh), Plan (topology once, the
// per-level matrices, refine and the total matrix as CSR arrays), estimate_bytes,
// level_matrices; curve subdivision, curve limit points, the icosphere and its fit.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "lisse/schemes/curves.hpp"
#include "lisse/schemes/icosphere.hpp"
#include "interrupt.hpp"
#include "lisse/schemes/schemes.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;
namespace ls = lisse::schemes;

ls::Result run(const Mesh& mesh, const std::string& scheme, int levels, int sqrt3FirstStep,
              bool matrices = true, int64_t maxBytes = 0) {
  const ls::Scheme s = ls::schemeFromString(scheme);
  ls::SchemeOptions o;
  o.maxBytes = maxBytes;
  InterruptScope interruptible;
  o.sqrt3FirstStep = sqrt3FirstStep;
  o.buildMatrices = matrices;
  nb::gil_scoped_release release;
  return ls::subdivide(mesh, s, levels, o);
}

struct SchemePlan {
  ls::Result result;
  int32_t baseVertices = 0;
};

// (n, d) float64 rows -> CurveOptions-driven kernels; results (m, d).
nb::object rows(std::vector<double> v, size_t d) {
  const size_t n = v.size() / d;
  return owned(std::move(v), {n, d});
}

// degree, ratio, tension: None is the scheme's own (a value it does not take is refused)
ls::CurveOptions curveOptions(bool closed, std::vector<int64_t> corners, std::optional<int> degree,
                              std::optional<double> ratio, std::optional<double> tension) {
  ls::CurveOptions o;
  o.closed = closed, o.corners = std::move(corners), o.degree = degree;
  o.ratio = ratio, o.tension = tension;
  return o;
}

void needRows(const CArray<double>& p) {
  if (p.ndim() != 2 || p.shape(1) < 1)
    throw std::invalid_argument("points: expected shape (N, d) with N >= 2");
}

void bindCurveSchemes(nb::module_ m) {
  m.def(
      "subdivide_curve",
      [](const CArray<double>& p, const std::string& scheme, int levels, bool closed,
         std::vector<int64_t> corners, std::optional<int> degree, std::optional<double> ratio,
         std::optional<double> tension) {
        needRows(p);
        const ls::CurveScheme s = ls::curveSchemeFromString(scheme);
        const ls::CurveOptions o = curveOptions(closed, std::move(corners), degree, ratio, tension);
        std::vector<double> out;
        {
          nb::gil_scoped_release g;
          out = ls::subdivideCurve(p.data(), p.shape(0), int(p.shape(1)), s, levels, o);
        }
        return rows(std::move(out), p.shape(1));
      },
      "points"_a, nb::kw_only(), "scheme"_a, "levels"_a, "closed"_a = false, "corners"_a = std::vector<int64_t>{},
      "degree"_a = nb::none(), "ratio"_a = nb::none(), "tension"_a = nb::none(),
      "(N, d) float64 C-contiguous -> the refined (M, d) points.");
  m.def(
      "curve_limit_points",
      [](const CArray<double>& p, const std::string& scheme, bool closed,
         std::optional<int> degree, std::optional<double> ratio) {
        needRows(p);
        const ls::CurveScheme s = ls::curveSchemeFromString(scheme);
        const ls::CurveOptions o = curveOptions(closed, {}, degree, ratio, std::nullopt);
        return rows(ls::curveLimitPoints(p.data(), p.shape(0), int(p.shape(1)), s, o), p.shape(1));
      },
      "points"_a, nb::kw_only(), "scheme"_a, "closed"_a = false, "degree"_a = nb::none(),
      "ratio"_a = nb::none(),
      "Exact limit points of the B-spline curve schemes (see lisse.schemes.limit_points).");
  m.def(
      "icosphere",
      [](int level, double radius) {
        nb::gil_scoped_release g;
        return ls::icosphere(level, radius);
      },
      "level"_a, nb::kw_only(), "radius"_a = 1.0, "20 * 4**level triangles, vertices on the sphere.");
  m.def(
      "sphere_fit",
      [](const Mesh& mesh, double radius) {
        const ls::SphereFit f = ls::sphereFit(mesh, radius);
        nb::dict d;
        d["triangles"] = f.triangles;
        d["edge_min"] = f.edgeMin;
        d["edge_mean"] = f.edgeMean;
        d["edge_max"] = f.edgeMax;
        d["deviation"] = f.deviation;
        d["vertex_deviation"] = f.vertexDeviation;
        return d;
      },
      "mesh"_a, nb::kw_only(), "radius"_a,
      "dict(triangles, edge_min, edge_mean, edge_max, deviation, vertex_deviation).");
}

}  // namespace

void bindSchemes(nb::module_& root) {
  nb::module_ m =
      root.def_submodule("schemes", "Mesh and curve schemes, the icosphere (lisse::schemes)");
  m.def(
      "subdivide",
      [](const Mesh& mesh, const std::string& scheme, int levels, int sqrt3FirstStep,
         int64_t maxBytes) {
        return run(mesh, scheme, levels, sqrt3FirstStep, /*matrices=*/false, maxBytes).mesh;
      },
      "mesh"_a, nb::kw_only(), "scheme"_a, "levels"_a, "sqrt3_first_step"_a = 0,
      "max_bytes"_a = 0,
      "Subdivides with one of the schemes OpenSubdiv lacks: 'doo-sabin', 'sqrt3', 'four-eight',\n"
      "'butterfly', 'midpoint', 'loop-warren'. Returns the refined Mesh.");
  m.def(
      "estimate_bytes",
      [](const Mesh& mesh, const std::string& scheme, int levels, bool matrices) {
        return ls::estimateBytes(mesh, ls::schemeFromString(scheme), levels, matrices);
      },
      "mesh"_a, nb::kw_only(), "scheme"_a, "levels"_a, "matrices"_a = true);
  m.def(
      "level_matrices",
      [](const Mesh& mesh, const std::string& scheme, int levels, int sqrt3FirstStep) {
        ls::Result r = run(mesh, scheme, levels, sqrt3FirstStep);
        nb::list out;
        for (auto& s : r.levels) out.append(csr(std::move(s)));
        return out;
      },
      "mesh"_a, nb::kw_only(), "scheme"_a, "levels"_a, "sqrt3_first_step"_a = 0,
      "Per level (indptr, indices, data, shape) of the refinement matrix #V(l+1) by #V(l).");

  nb::class_<SchemePlan>(m, "Plan",
                         "Topology refined once for a scheme of lisse::schemes; refine() applies "
                         "the per-level matrices to any per-vertex data.")
      .def(
          "__init__",
          [](SchemePlan* self, const Mesh& mesh, const std::string& scheme, int levels,
             int sqrt3FirstStep, int64_t maxBytes) {
            new (self) SchemePlan{run(mesh, scheme, levels, sqrt3FirstStep, true, maxBytes),
                                  mesh.numVertices()};
          },
          "mesh"_a, nb::kw_only(), "scheme"_a, "levels"_a, "sqrt3_first_step"_a = 0,
          "max_bytes"_a = 0)
      .def_prop_ro("mesh", [](const SchemePlan& p) { return p.result.mesh; })
      .def_prop_ro("n_base_vertices", [](const SchemePlan& p) { return p.baseVertices; })
      .def_prop_ro("n_vertices", [](const SchemePlan& p) { return p.result.mesh.numVertices(); })
      .def_prop_ro("n_levels", [](const SchemePlan& p) { return p.result.levels.size(); })
      .def(
          "refine",
          [](const SchemePlan& p, CArray<double> values) {
            if (values.ndim() != 2 || values.shape(0) != static_cast<size_t>(p.baseVertices))
              throw std::invalid_argument("values: expected shape (" +
                                          std::to_string(p.baseVertices) + ", k)");
            const int width = static_cast<int>(values.shape(1));
            std::vector<double> v = toVector(values);
            {
              nb::gil_scoped_release release;
              for (const auto& s : p.result.levels) v = ls::apply(s, v, width);
            }
            const size_t rows = v.size() / std::max(width, 1);
            return owned(std::move(v), {rows, static_cast<size_t>(width)});
          },
          "values"_a.noconvert(), "(V0, k) float64 C-contiguous -> (VL, k).")
      .def("matrix", [](const SchemePlan& p) { return csr(p.result.total()); },
           "(indptr, indices, data, (VL, V0)): the whole refinement S_L ... S_1.")
      .def(
          "level_matrix",
          [](const SchemePlan& p, size_t level) {
            if (level >= p.result.levels.size())
              throw std::invalid_argument("level: expected 0.." +
                                          std::to_string(p.result.levels.size()) + " (exclusive)");
            return csr(p.result.levels[level]);
          },
          "level"_a, "(indptr, indices, data, shape) of level `level`'s matrix.");

  bindCurveSchemes(m);
}

}  // namespace lisse::py
