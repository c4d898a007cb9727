// _lisse.limit: the limit surface -- limit points, evaluation at (face, u, v), tessellation,
// closest points and face-varying data, from our own kernels or through OpenSubdiv (Far / Bfr).
// Option words are resolved in lisse/limit.py (from lisse/subdivision.py).
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include "arrays.hpp"
#include "interrupt.hpp"
#include "progress.hpp"
#include "subdiv_options.hpp"
#include "lisse/limit/closest_point.hpp"
#include "lisse/limit/limit.hpp"
#include "lisse/limit/tessellate.hpp"
#include "lisse/subdiv/face_varying.hpp"
#include "lisse/mesh/mesh.hpp"

namespace lisse::py {
namespace {

using namespace nb::literals;
using subdiv::Options;

Options limitOptions(const std::string& scheme, const std::string& boundary,
                     const std::string& creaseMethod, const std::string& triangleRule,
                     int fvar = 5) {
  Options o = subdivOptions(scheme, boundary, creaseMethod, triangleRule);
  o.fvarLinear = fvarMode(fvar);
  return o;
}

nb::object rows3(std::vector<double>&& v) {
  const size_t n = v.size() / 3;
  return owned(std::move(v), {n, 3});
}

// owned() for the evaluation buffers (their allocator leaves them uninitialised until written).
nb::object rows3(limit::Buffer&& v) {
  const size_t shape[2] = {v.size() / 3, 3};
  auto* heap = new limit::Buffer(std::move(v));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<limit::Buffer*>(p); });
  return nb::cast(nb::ndarray<nb::numpy, double>(heap->data(), 2, shape, owner),
                  nb::rv_policy::take_ownership);
}

limit::Backend parseBackend(const std::string& word) {
  if (word == "lisse") return limit::Backend::Lisse;
  if (word == "opensubdiv") return limit::Backend::OpenSubdiv;
  throw std::invalid_argument("backend: expected 'lisse' or 'opensubdiv', got '" + word + "'");
}

}  // namespace

void bindLimit(nb::module_& root) {
  nb::module_ m = root.def_submodule("limit", "The limit surface (lisse/limit/)");
  m.attr("MAX_CERTIFIED_VALENCE") = limit::kMaxCertifiedValence;
  m.def(
      "limit_points",
      [](const Mesh& cage, const std::string& scheme, int level, const std::string& boundary,
         const std::string& creaseMethod, const std::string& triangleRule,
         const std::string& backend) {
        const Options o = limitOptions(scheme, boundary, creaseMethod, triangleRule);
        limit::LimitPoints r;
        {
          nb::gil_scoped_release release;
          r = backend == "opensubdiv" ? limit::limitPointsOpenSubdiv(cage, o, level)
                                      : limit::limitPoints(cage, o, level);
        }
        return nb::make_tuple(rows3(std::move(r.positions)), rows3(std::move(r.du)),
                              rows3(std::move(r.dv)), rows3(std::move(r.normals)));
      },
      "mesh"_a, nb::kw_only(), "scheme"_a, "level"_a, "boundary"_a, "crease_method"_a,
      "triangle_rule"_a, "backend"_a);
  m.def(
      "evaluate",
      [](const Mesh& cage, CArray<int32_t> faces, CArray<double> uv, const std::string& scheme,
         const std::string& boundary, const std::string& creaseMethod,
         const std::string& triangleRule, int derivatives, const std::string& backend,
         int approxSmooth, int approxSharp) {
        const Options o = limitOptions(scheme, boundary, creaseMethod, triangleRule);
        const int64_t n = static_cast<int64_t>(faces.size());
        if (static_cast<int64_t>(uv.size()) != 2 * n)
          throw std::invalid_argument("uv: expected shape (" + std::to_string(n) + ", 2)");
        limit::Evaluation r;
        {
          nb::gil_scoped_release release;
          r = backend == "opensubdiv"
                  ? limit::evaluateOpenSubdiv(cage, o, faces.data(), uv.data(), n, derivatives,
                                              approxSmooth, approxSharp)
                  : limit::evaluate(cage, o, faces.data(), uv.data(), n, derivatives);
        }
        return nb::make_tuple(rows3(std::move(r.positions)), rows3(std::move(r.du)),
                              rows3(std::move(r.dv)), rows3(std::move(r.duu)),
                              rows3(std::move(r.duv)), rows3(std::move(r.dvv)),
                              rows3(std::move(r.normals)));
      },
      "mesh"_a, "faces"_a.noconvert(), "uv"_a.noconvert(), nb::kw_only(), "scheme"_a,
      "boundary"_a, "crease_method"_a, "triangle_rule"_a, "derivatives"_a, "backend"_a,
      "approx_smooth"_a = 10, "approx_sharp"_a = 10);
  // Far's face-varying refinement: the arguments of _lisse.subdiv.refine_face_varying (ours).
  m.def(
      "refine_face_varying_opensubdiv",
      [](const Mesh& cage, CArray<double> values, CArray<int32_t> indices,
         const std::string& scheme, int level, const std::string& boundary,
         const std::string& creaseMethod, const std::string& triangleRule, int mode) {
        return refineFaceVaryingArrays(
            [](auto&&... a) { return limit::refineFaceVaryingOpenSubdiv(a...); }, cage, values,
            indices, subdivOptions(scheme, boundary, creaseMethod, triangleRule), level, mode);
      },
      "mesh"_a, nb::kw_only(), "values"_a.noconvert(), "indices"_a.noconvert(), "scheme"_a,
      "level"_a, "boundary"_a, "crease_method"_a, "triangle_rule"_a, "mode"_a);
  m.def(
      "evaluate_face_varying",
      [](const Mesh& cage, CArray<int32_t> faces, CArray<double> uv, CArray<double> values,
         CArray<int32_t> indices, const std::string& scheme, const std::string& boundary,
         const std::string& creaseMethod, const std::string& triangleRule, int mode,
         const std::string& backend) {
        const Options o = limitOptions(scheme, boundary, creaseMethod, triangleRule, mode);
        const limit::Backend b = parseBackend(backend);
        const int width = values.ndim() == 2 ? static_cast<int>(values.shape(1)) : 1;
        const int64_t n = static_cast<int64_t>(faces.size());
        if (static_cast<int64_t>(uv.size()) != 2 * n)
          throw std::invalid_argument("uv: expected shape (" + std::to_string(n) + ", 2)");
        std::vector<double> vals = toVector(values);
        std::vector<int32_t> idx = toVector(indices);
        std::vector<double> r;
        {
          nb::gil_scoped_release release;
          r = b == limit::Backend::OpenSubdiv
                  ? limit::evaluateFaceVaryingOpenSubdiv(cage, o, vals, width, idx, faces.data(),
                                                         uv.data(), n)
                  : limit::evaluateFaceVarying(cage, o, vals, width, idx, faces.data(),
                                               uv.data(), n);
        }
        return owned(std::move(r), {static_cast<size_t>(n), static_cast<size_t>(width)});
      },
      "mesh"_a, "faces"_a.noconvert(), "uv"_a.noconvert(), nb::kw_only(),
      "values"_a.noconvert(), "indices"_a.noconvert(), "scheme"_a, "boundary"_a,
      "crease_method"_a, "triangle_rule"_a, "mode"_a, "backend"_a);
  m.def(
      "tessellate",
      [](const Mesh& cage, CArray<int32_t> rates, const std::string& scheme,
         const std::string& boundary, const std::string& creaseMethod,
         const std::string& triangleRule, const std::string& backend, nb::handle callback) {
        const Options o = limitOptions(scheme, boundary, creaseMethod, triangleRule);
        if (static_cast<int64_t>(rates.size()) != cage.numFaces())
          throw std::invalid_argument("rate: expected one per face (" +
                                      std::to_string(cage.numFaces()) + ")");
        const limit::Backend b = parseBackend(backend);
        limit::Tessellation t;
        {
          InterruptScope interruptible;
          ProgressBinding progress(callback);
          nb::gil_scoped_release release;
          t = limit::tessellate(cage, o, rates.data(), 0, b);
          progress.finish();
        }
        return nb::make_tuple(std::move(t.mesh), rows3(std::move(t.normals)));
      },
      "mesh"_a, "rates"_a.noconvert(), nb::kw_only(), "scheme"_a, "boundary"_a,
      "crease_method"_a, "triangle_rule"_a, "backend"_a, "progress"_a = nb::none());
  m.def(
      "closest_point",
      [](const Mesh& cage, CArray<double> points, const std::string& scheme,
         const std::string& boundary, const std::string& creaseMethod,
         const std::string& triangleRule, int rate, int iterations, int candidates,
         const std::string& backend, nb::handle callback) {
        const Options o = limitOptions(scheme, boundary, creaseMethod, triangleRule);
        const int64_t n = static_cast<int64_t>(points.size() / 3);
        limit::ClosestPointOptions s;
        s.rate = rate, s.iterations = iterations, s.candidates = candidates;
        s.backend = parseBackend(backend);
        limit::ClosestPoints r;
        {
          InterruptScope interruptible;
          ProgressBinding progress(callback);
          nb::gil_scoped_release release;
          r = limit::closestPoints(cage, o, points.data(), n, s);
          progress.finish();
        }
        const size_t N = static_cast<size_t>(n);
        return nb::make_tuple(owned(std::move(r.faces), {N}), owned(std::move(r.uv), {N, 2}),
                              owned(std::move(r.positions), {N, 3}),
                              owned(std::move(r.distances), {N}));
      },
      "mesh"_a, "points"_a.noconvert(), nb::kw_only(), "scheme"_a, "boundary"_a,
      "crease_method"_a, "triangle_rule"_a, "rate"_a, "iterations"_a, "candidates"_a,
      "backend"_a, "progress"_a = nb::none());
}

}  // namespace lisse::py
